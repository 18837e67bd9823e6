# A short spinning sequence that test_sim_bags writes as a bag in both
# layouts and each chunk compression (sim_bags.h): the simulator's shortest
# motion (5 s), 16 rings at 8 deg azimuth steps (720 rays a sweep) so that
# each bag costs well under a second to write and read, yet fills more than
# one 768 KiB chunk (about 1 MB uncompressed). The open square scene casts
# the rays in half the campus scene's time (the Livox one under ASan: 2.4 s
# instead of 6 s).
# On an epoch clock, as a recording has its stamps.
name: sim_bag_short_spinning
duration: 5.5
time_origin: 1700000000
scene_file: ../../configs/sim/scenes/square.yaml
motion:
  style: robot
  speed: 1.5
  max_accel: 0.8
  max_lateral_accel: 1.0
  still_start: 0.25
  still_end: 0.0
  path: {kind: blob, aspect: 1.6, exponent: 2, wobble: 0.05}
lidar:
  model: spinning
  frame_rate: 10
  spinning: {rings: 16, min_elevation_deg: -15, max_elevation_deg: 15, points_per_revolution: 45}
  mount: {p: [0.1, 0.0, 0.3]}
imu:
  preset: robot
  rate: 200
  axes: FLU
calibration:
  time_delay: 0.0
