// Serialization of the messages balins decodes, for the bag writer: their
// types (name, md5, definition text as ROS stores it in a connection record)
// and encoders writing the ROS1 wire format. The definitions are written
// without the comments of the .msg files; the md5 sums do not depend on
// comments (genpy strips them), so they are those of message_types.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/bag/bag_types.h"
#include "tools/bag/bag_writer.h"
#include "tools/bag/message_types.h"

namespace balins::bag {

MessageType imuMessageType();          // sensor_msgs/Imu
MessageType pointCloud2MessageType();  // sensor_msgs/PointCloud2
// livox_ros_driver/CustomMsg or livox_ros_driver2/CustomMsg (package names
// one of the two; the fields and the md5 are the same).
MessageType livoxCustomMsgType(const std::string& package);

// sensor_msgs/Imu without orientation (orientation_covariance[0] = -1, as
// REP-145 asks of an IMU that does not estimate one) and with unknown
// (zero) rate and acceleration covariances.
std::vector<std::uint8_t> encodeImu(const RosHeader& header, const Eigen::Vector3d& angular_velocity,
                                    const Eigen::Vector3d& linear_acceleration);

// One sensor_msgs/PointField of a PointCloud2 (count 1).
struct PointFieldSpec {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  // point_time_layout.h: kInt8 .. kFloat64
};

// An unorganized (height 1), little-endian PointCloud2 of `width` points of
// point_step bytes each; data.size() must be width * point_step.
std::vector<std::uint8_t> encodePointCloud2(const RosHeader& header, const std::vector<PointFieldSpec>& fields,
                                            std::uint32_t point_step, std::uint32_t width,
                                            const std::vector<std::uint8_t>& data, bool is_dense = true);

struct LivoxPoint {
  std::uint32_t offset_time = 0;  // ns after timebase
  float x = 0.0f, y = 0.0f, z = 0.0f;
  std::uint8_t reflectivity = 0, tag = 0, line = 0;
};
std::vector<std::uint8_t> encodeLivoxCustomMsg(const RosHeader& header, std::uint64_t timebase_ns,
                                               std::uint8_t lidar_id, const std::vector<LivoxPoint>& points);

// The ROS time nearest to t + offset seconds (>= 0), with offset added
// after the whole seconds of t are split off, so that a small offset keeps
// its nanoseconds on an epoch clock (a double near 1.7e9 s resolves only
// 0.24 us). Throws BagError outside what a uint32 of seconds holds.
Time rosTime(double t, double offset = 0.0);

}  // namespace balins::bag
