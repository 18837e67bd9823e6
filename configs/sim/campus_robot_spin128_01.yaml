# Campus loop of campus_robot_01 (same scene, path and IMU noise for the same
# seed) with a 128-ring spinning LiDAR on top of the robot: OS1-128-like,
# 128 rings evenly spaced over -22.5..+22.5 deg, 10 Hz, 512 columns
# (the sensor's 512x10 mode), 90 m reach at 10 %, 3 cm range noise.
#   balins simulate --config configs/sim/campus_robot_spin128_01.yaml --seed 1 --out out/campus_robot_spin128_01
name: campus_robot_spin128_01
duration: 180
scene_file: scenes/campus.yaml
motion: {style: robot, speed: 1.2, still_start: 5, still_end: 2, path: {kind: rounded_rectangle, aspect: 1.5, exponent: 4, wobble: 0.08}}
lidar:
  model: spinning
  frame_rate: 10
  spinning: {rings: 128, min_elevation_deg: -22.5, max_elevation_deg: 22.5, points_per_revolution: 512}
  min_range: 0.5
  max_range: 120.0
  range_at_10pct: 90.0
  range_noise_std: 0.03
  mount: {p: [0.0, 0.0, 0.45]}   # on a mast 45 cm above the IMU, axes aligned
imu: {preset: robot, rate: 200, axes: FLU}
calibration: {time_delay: 0.0}
