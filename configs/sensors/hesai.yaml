# Hesai ROS drivers publishing sensor_msgs/PointCloud2: `timestamp` float64,
# absolute s (so what header.stamp marks does not matter), `ring` uint16.
# Set imu.topic to the rig's IMU (REP-145, m/s^2).
lidar:
  topic: /hesai/pandar
  message: pointcloud2
  model: spinning
  frame_rate: 10
  scan_lines: 32
  point_time: {field: timestamp, type: float64, unit: s, reference: absolute}
  ring_field: ring
imu:
  topic: /imu/data
  accel_unit: m/s^2
  axes: FLU
