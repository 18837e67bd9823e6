# A short Livox sequence that test_sim_bags writes as a bag in each chunk
# compression (sim_bags.h): the simulator's shortest motion (5 s), with
# few points (dropout 0.9: about 600 a frame) so that each bag costs
# well under a second to write and read, yet fills more than one 768 KiB
# chunk (about 1 MB uncompressed). The open square scene casts the rays in
# half the campus scene's time (under ASan: 2.4 s instead of 6 s).
# On an epoch clock, as a recording has its stamps.
name: sim_bag_short_livox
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
  model: livox_mid70
  dropout: 0.9
  mount: {p: [0.15, 0.0, 0.25], q_wxyz: [0.99904822, 0.0, 0.04361939, 0.0]}
imu:
  preset: robot
  rate: 200
  axes: FLU
calibration:
  time_delay: 0.005
