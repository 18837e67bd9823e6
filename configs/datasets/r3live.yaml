# R3LIVE data set (handheld; Livox AVIA 10 Hz, 6 beams, built-in BMI088 IMU
# at 200 Hz). Noise: the published FF-LINS config values
# (docs/design.md, "Reference values"): arw 0.5 deg/sqrt(h), vrw 1.0 m/s/sqrt(h),
# gyro bias 50 deg/h, accel bias 100 mGal.
# The built-in IMU reports acceleration in g and uses FLU axes; the sensor
# setup configs/sensors/r3live.yaml says so (and names the topics):
#   balins run SEQ.bag --sensors configs/sensors/r3live.yaml \
#       --config configs/datasets/r3live.yaml --out results/SEQ
# (balins finds roll and pitch from gravity, so FLU needs no conversion).
# The paper treats the extrinsic as unknown: the guess below is identity
# rotation and the AVIA's nominal IMU-to-LiDAR offset, refined online.
model: ba_lins
imu:
  arw_deg_sqrt_h: 0.5
  vrw_m_s_sqrt_h: 1.0
  gyro_bias_std_deg_h: 50
  accel_bias_std_mgal: 100
  correlation_time_h: 1
  gravity: 9.80665
lidar:
  min_range: 1.0
  max_range: 250.0
  livox_tag_filter: true
  scan_lines: 6
# Stillness thresholds: FF-LINS's 0.1 m/s^2 accel std is below this IMU's own
# noise (vrw 1.0 m/s/sqrt(h) = 1.667e-2 m/s^2/sqrt(Hz); per sample at 200 Hz
# sqrt(100 Hz) x that = 0.17 m/s^2), so a still handheld device never looks
# still: 3 sigma = 0.5 m/s^2, gyro 0.02 rad/s (hand tremor).
initialization:
  accel_std_max: 0.5
  gyro_std_max: 0.02
keyframe:
  max_interval: 0.475
  max_translation: 0.4
  max_rotation_deg: 10
calibration:
  extrinsic: {p: [0.04165, 0.02326, -0.0284], q_wxyz: [1, 0, 0, 0]}
  time_delay: 0.0
