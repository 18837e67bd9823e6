# Handheld walk of campus_handheld_01 (same scene, path, vibration and IMU noise
# for the same seed) with the 128-ring spinning LiDAR of campus_robot_spin128_01
# and its built-in IMU (BMI088-class noise, m/s^2 as ouster-ros publishes it).
# The LiDAR frame is turned 180 deg about z against the IMU, as in the OS1
# (its lidar frame's x points to the connector side), 3 cm above it.
#   balins simulate --config configs/sim/campus_handheld_spin128_01.yaml --seed 1 --out out/campus_handheld_spin128_01
name: campus_handheld_spin128_01
duration: 180
scene_file: scenes/campus.yaml
motion: {style: handheld, speed: 1.2, still_start: 5, still_end: 2, path: {kind: rounded_rectangle, aspect: 1.3, exponent: 4, wobble: 0.1, seed_offset: 3}}
lidar:
  model: spinning
  frame_rate: 10
  spinning: {rings: 128, min_elevation_deg: -22.5, max_elevation_deg: 22.5, points_per_revolution: 512}
  min_range: 0.5
  max_range: 120.0
  range_at_10pct: 90.0
  range_noise_std: 0.03
  mount: {p: [0.006, -0.012, 0.029], q_wxyz: [0, 0, 0, 1]}
imu: {preset: r3live, rate: 200, axes: FLU, vibration: {accel_rms: 0.1, gyro_rms: 0.02}}
calibration: {time_delay: 0.0}
