# Campus loop of campus_robot_01 (same scene, path and IMU noise for the same
# seed) with a 32-ring spinning LiDAR on top of the robot instead of the Mid-70:
# HDL-32E-like, 32 rings evenly spaced over -30.67..+10.67 deg, 10 Hz,
# 0.2 deg azimuth steps (1800 columns), 100 m reach, 2 cm range noise.
#   balins simulate --config configs/sim/campus_robot_spin32_01.yaml --seed 1 --out out/campus_robot_spin32_01
name: campus_robot_spin32_01
duration: 180
scene_file: scenes/campus.yaml
motion: {style: robot, speed: 1.2, still_start: 5, still_end: 2, path: {kind: rounded_rectangle, aspect: 1.5, exponent: 4, wobble: 0.08}}
lidar:
  model: spinning
  frame_rate: 10
  spinning: {rings: 32, min_elevation_deg: -30.67, max_elevation_deg: 10.67, points_per_revolution: 1800}
  min_range: 1.0
  max_range: 100.0
  range_at_10pct: 70.0
  range_noise_std: 0.02
  mount: {p: [0.0, 0.0, 0.45]}   # on a mast 45 cm above the IMU, axes aligned
imu: {preset: robot, rate: 200, axes: FLU}
calibration: {time_delay: 0.0}
