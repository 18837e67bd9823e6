# ouster-ros publishing sensor_msgs/PointCloud2: `t` uint32, ns relative to
# header.stamp (the scan's first column), `ring` the beam; the sensor's IMU
# (sensor_msgs/Imu, m/s^2, REP-145).
lidar:
  topic: /ouster/points
  message: pointcloud2
  model: spinning
  frame_rate: 10
  scan_lines: 64
  stamp: start
  point_time: {field: t, type: uint32, unit: ns, reference: relative}
  ring_field: ring
imu:
  topic: /ouster/imu
  accel_unit: m/s^2
  axes: FLU
