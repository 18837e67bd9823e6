# livox_ros_driver2 publishing sensor_msgs/PointCloud2 (xfer_format 0): fields
# x, y, z, intensity, tag, line and `timestamp`, a float64 holding the
# absolute point time in ns. The built-in IMU publishes acceleration in g.
lidar:
  topic: /livox/lidar
  message: pointcloud2
  model: livox_mid360
  frame_rate: 10
  scan_lines: 4
  stamp: start
  point_time: {field: timestamp, type: float64, unit: ns, reference: absolute}
  ring_field: line
imu:
  topic: /livox/imu
  accel_unit: g
  axes: FLU
