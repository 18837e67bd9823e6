# The R3LIVE data set (paper's handheld sequences): Livox AVIA through
# livox_ros_driver CustomMsg, its built-in BMI088 IMU in g, FF-LINS's noise
# figures (docs/design.md, "Reference values") and the AVIA's nominal
# IMU-to-LiDAR offset as the extrinsic guess (identity rotation; estimated
# online). The estimator tuning is configs/datasets/r3live.yaml:
#   balins run SEQ.bag --sensors configs/sensors/r3live.yaml --config configs/datasets/r3live.yaml --out results/SEQ
lidar:
  topic: /livox/lidar
  message: livox_custom_msg
  model: livox_avia
  frame_rate: 10
  scan_lines: 6
imu:
  topic: /livox/imu
  accel_unit: g
  axes: FLU
  noise: {preset: r3live}
extrinsic: {p_b_r: [0.04165, 0.02326, -0.0284], R_b_r: {q_wxyz: [1, 0, 0, 0]}}
time_delay: 0.0
