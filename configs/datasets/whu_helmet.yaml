# WHU-Helmet data set (head-mounted; Livox AVIA 10 Hz, MEMS IMU at 600 Hz).
# Noise: the published FF-LINS config values (docs/design.md, "Reference
# values"): arw 2.0
# deg/sqrt(h), vrw 0.2 m/s/sqrt(h), gyro bias 500 deg/h, accel bias 100 mGal.
# Keyframe translation 0.25 m: FF-LINS's value for the head-mounted data.
# The extrinsic is unknown (paper): identity guess, estimated online; put
# the data set's calibration here if you have it.
#   balins run SEQ.bag --sensors configs/sensors/whu_helmet.yaml \
#       --config configs/datasets/whu_helmet.yaml --out results/SEQ
model: ba_lins
imu:
  arw_deg_sqrt_h: 2.0
  vrw_m_s_sqrt_h: 0.2
  gyro_bias_std_deg_h: 500
  accel_bias_std_mgal: 100
  correlation_time_h: 1
  gravity: 9.80665
  max_gap: 0.02          # 12 samples at 600 Hz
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
  max_translation: 0.25
  max_rotation_deg: 10
calibration:
  extrinsic: {p: [0, 0, 0], q_wxyz: [1, 0, 0, 0]}
  time_delay: 0.0
