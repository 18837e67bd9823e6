# livox_ros_driver (driver 1) publishing sensor_msgs/PointCloud2 (xfer_format 0):
# fields x, y, z, intensity, tag, line and no per-point time, so the points
# cannot be deskewed (the run warns; prefer CustomMsg, xfer_format 1).
# header.stamp is the time of the sweep's first packet.
lidar:
  topic: /livox/lidar
  message: pointcloud2
  model: livox_avia
  frame_rate: 10
  scan_lines: 6
  stamp: start
  point_time: {field: none}
  ring_field: line
imu:
  topic: /livox/imu
  accel_unit: g
  axes: FLU
