# livox_ros_driver2 (driver 2: MID-360, HAP) publishing
# livox_ros_driver2/CustomMsg (xfer_format 1): offset_time in ns from timebase.
# The built-in IMU publishes acceleration in g.
lidar:
  topic: /livox/lidar
  message: livox_custom_msg
  model: livox_mid360
  frame_rate: 10
  scan_lines: 4
imu:
  topic: /livox/imu
  accel_unit: g
  axes: FLU
