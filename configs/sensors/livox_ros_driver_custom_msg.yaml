# livox_ros_driver (driver 1: AVIA, Horizon, Mid-40/70, Tele-15) publishing
# livox_ros_driver/CustomMsg (xfer_format 1): per-point offset_time in ns from
# timebase, which is read directly. The built-in IMU publishes acceleration in
# g. Add extrinsic and imu.noise for your rig (a run without them warns).
#   balins run SEQ.bag --sensors configs/sensors/livox_ros_driver_custom_msg.yaml --out results/SEQ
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
