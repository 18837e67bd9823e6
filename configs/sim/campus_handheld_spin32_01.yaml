# Handheld walk of campus_handheld_01 (same scene, path, vibration and IMU noise
# for the same seed) with the 32-ring spinning LiDAR of campus_robot_spin32_01
# on a handheld pole instead of the AVIA, and a BMI088 beside it (m/s^2:
# an external IMU driver, REP-145).
#   balins simulate --config configs/sim/campus_handheld_spin32_01.yaml --seed 1 --out out/campus_handheld_spin32_01
name: campus_handheld_spin32_01
duration: 180
scene_file: scenes/campus.yaml
motion: {style: handheld, speed: 1.2, still_start: 5, still_end: 2, path: {kind: rounded_rectangle, aspect: 1.3, exponent: 4, wobble: 0.1, seed_offset: 3}}
lidar:
  model: spinning
  frame_rate: 10
  spinning: {rings: 32, min_elevation_deg: -30.67, max_elevation_deg: 10.67, points_per_revolution: 1800}
  min_range: 1.0
  max_range: 100.0
  range_at_10pct: 70.0
  range_noise_std: 0.02
  mount: {p: [0.02, 0.0, 0.12]}   # 12 cm above the IMU board, axes aligned
imu: {preset: r3live, rate: 200, axes: FLU, vibration: {accel_rms: 0.1, gyro_rms: 0.02}}
calibration: {time_delay: 0.0}
