# velodyne_pointcloud publishing sensor_msgs/PointCloud2: `time` float32, s
# relative to header.stamp (negative times, as some versions write with an
# end-of-sweep stamp, are read as they are), `ring` uint16. Velodynes have no
# IMU: set imu.topic to the rig's IMU (REP-145, m/s^2).
lidar:
  topic: /velodyne_points
  message: pointcloud2
  model: spinning
  frame_rate: 10
  scan_lines: 16
  stamp: start
  point_time: {field: time, type: float32, unit: s, reference: relative}
  ring_field: ring
imu:
  topic: /imu/data
  accel_unit: m/s^2
  axes: FLU
