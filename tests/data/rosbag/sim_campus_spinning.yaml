# The simulated sequence behind sim_campus_spinning.bag (tests/data/README.md):
#   balins simulate --config tests/data/rosbag/sim_campus_spinning.yaml --seed 1 --out DIR
# A wheeled robot with a 16-beam spinning LiDAR at 1 deg azimuth steps (a
# sparse Velodyne VLP-16: 5760 rays per sweep, so that 9 s of data stay near
# 1 MB) and an ADIS16465 on the campus scene: 3 s still for the static
# initialization, then 6 s of driving at up to 1.5 m/s.
name: sim_campus_spinning
duration: 7.5
time_origin: 1700000000   # s: stamps on an epoch clock, as a recording has them
scene_file: ../../../configs/sim/scenes/campus.yaml
motion:
  style: robot
  speed: 1.5
  max_accel: 0.8
  max_lateral_accel: 1.0
  still_start: 2.0
  still_end: 0.0
  path: {kind: blob, aspect: 1.6, exponent: 2, wobble: 0.05}
lidar:
  model: spinning
  frame_rate: 10
  spinning: {rings: 16, min_elevation_deg: -15, max_elevation_deg: 15, points_per_revolution: 90}
  mount: {p: [0.1, 0.0, 0.3]}   # T_v_r: 30 cm above the IMU, 10 cm ahead, axes aligned
imu:
  preset: robot
  rate: 200
  axes: FLU
calibration:
  time_delay: 0.0   # one clock for the LiDAR and the IMU
