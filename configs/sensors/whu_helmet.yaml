# The WHU-Helmet data set (paper's head-mounted sequences): Livox AVIA through
# livox_ros_driver CustomMsg and a MEMS IMU at 600 Hz with FF-LINS's noise
# figures. The topics and the IMU's unit are those of your copy of the data
# (check with `balins bag info SEQ.bag`; a wrong unit stops the run within the
# still period, naming the unit the data looks like). The extrinsic is
# unknown in the paper: identity guess, estimated online.
#   balins run SEQ.bag --sensors configs/sensors/whu_helmet.yaml --config configs/datasets/whu_helmet.yaml --out results/SEQ
lidar:
  topic: /livox/lidar
  message: livox_custom_msg
  model: livox_avia
  frame_rate: 10
  scan_lines: 6
imu:
  topic: /imu/data
  accel_unit: m/s^2
  axes: FLU
  noise: {preset: whu_helmet}
extrinsic: {p_b_r: [0, 0, 0], R_b_r: {q_wxyz: [1, 0, 0, 0]}}
time_delay: 0.0
