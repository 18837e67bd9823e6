#include "tools/bag/message_writers.h"

#include <cmath>

#include "tools/bag/bag_error.h"
#include "tools/bag/byte_writer.h"

namespace balins::bag {

namespace {

const std::string kSeparator = std::string(80, '=') + "\n";
const std::string kHeaderDefinition = "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";
const std::string kVector3Definition = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
const std::string kQuaternionDefinition =
    "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";

void writeHeader(ByteWriter& out, const RosHeader& h) {
  out.u32(h.seq);
  out.time(h.stamp);
  out.string(h.frame_id);
}

}  // namespace

MessageType imuMessageType() {
  return {"sensor_msgs/Imu", kImuMd5,
          "Header header\n"
          "geometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
          "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
          "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n" +
              kSeparator + kHeaderDefinition + kSeparator + kQuaternionDefinition + kSeparator + kVector3Definition};
}

MessageType pointCloud2MessageType() {
  return {"sensor_msgs/PointCloud2", kPointCloud2Md5,
          "Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
          "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n" +
              kSeparator + kHeaderDefinition + kSeparator +
              "MSG: sensor_msgs/PointField\n"
              "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\n"
              "uint8 FLOAT32=7\nuint8 FLOAT64=8\n"
              "string name\nuint32 offset\nuint8 datatype\nuint32 count\n"};
}

MessageType livoxCustomMsgType(const std::string& package) {
  if (package != "livox_ros_driver" && package != "livox_ros_driver2") {
    throw BagError("livoxCustomMsgType: package '" + package + "', expected livox_ros_driver or livox_ros_driver2");
  }
  return {package + "/CustomMsg", kLivoxCustomMsgMd5,
          "Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\nCustomPoint[] points\n" +
              kSeparator + kHeaderDefinition + kSeparator + "MSG: " + package +
              "/CustomPoint\nuint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\n"
              "uint8 line\n"};
}

std::vector<std::uint8_t> encodeImu(const RosHeader& header, const Eigen::Vector3d& angular_velocity,
                                    const Eigen::Vector3d& linear_acceleration) {
  ByteWriter out;
  writeHeader(out, header);
  const auto vector3 = [&](const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) out.f64(v[i]);
  };
  const auto covariance = [&](double first) {
    out.f64(first);
    for (int i = 1; i < 9; ++i) out.f64(0.0);
  };
  for (double q : {0.0, 0.0, 0.0, 1.0}) out.f64(q);  // orientation x y z w: identity, flagged unknown below
  covariance(-1.0);
  vector3(angular_velocity);
  covariance(0.0);
  vector3(linear_acceleration);
  covariance(0.0);
  return std::move(out.bytes());
}

std::vector<std::uint8_t> encodePointCloud2(const RosHeader& header, const std::vector<PointFieldSpec>& fields,
                                            std::uint32_t point_step, std::uint32_t width,
                                            const std::vector<std::uint8_t>& data, bool is_dense) {
  if (data.size() != static_cast<std::size_t>(point_step) * width) {
    throw BagError("encodePointCloud2: " + std::to_string(data.size()) + " data bytes for " + std::to_string(width) +
                   " points of " + std::to_string(point_step) + " bytes");
  }
  ByteWriter out;
  writeHeader(out, header);
  out.u32(1);  // height
  out.u32(width);
  out.u32(static_cast<std::uint32_t>(fields.size()));
  for (const PointFieldSpec& f : fields) {
    out.string(f.name);
    out.u32(f.offset);
    out.u8(f.datatype);
    out.u32(1);  // count
  }
  out.u8(0);  // is_bigendian
  out.u32(point_step);
  out.u32(point_step * width);  // row_step
  out.u32(static_cast<std::uint32_t>(data.size()));
  out.raw(data.data(), data.size());
  out.u8(is_dense ? 1 : 0);
  return std::move(out.bytes());
}

std::vector<std::uint8_t> encodeLivoxCustomMsg(const RosHeader& header, std::uint64_t timebase_ns,
                                               std::uint8_t lidar_id, const std::vector<LivoxPoint>& points) {
  ByteWriter out;
  writeHeader(out, header);
  out.u64(timebase_ns);
  out.u32(static_cast<std::uint32_t>(points.size()));  // point_num
  out.u8(lidar_id);
  for (int i = 0; i < 3; ++i) out.u8(0);  // rsvd
  out.u32(static_cast<std::uint32_t>(points.size()));
  for (const LivoxPoint& p : points) {
    out.u32(p.offset_time);
    out.f32(p.x);
    out.f32(p.y);
    out.f32(p.z);
    out.u8(p.reflectivity);
    out.u8(p.tag);
    out.u8(p.line);
  }
  return std::move(out.bytes());
}

Time rosTime(double t, double offset) {
  if (!std::isfinite(t) || !std::isfinite(offset) || t < 0.0 || t > 4294967296.0) {
    throw BagError("time " + std::to_string(t + offset) + " s is outside ROS time (0 .. 2^32 s)");
  }
  const double sec = std::floor(t);
  // t - sec is exact (Sterbenz); the sum keeps the offset's precision.
  long long ns = std::llround(((t - sec) + offset) * 1e9);
  long long whole = static_cast<long long>(sec) + ns / 1000000000;
  ns %= 1000000000;
  if (ns < 0) {
    ns += 1000000000;
    --whole;
  }
  if (whole < 0 || whole > 0xffffffffLL) {
    throw BagError("time " + std::to_string(t + offset) + " s is outside ROS time (0 .. 2^32 s)");
  }
  return Time{static_cast<std::uint32_t>(whole), static_cast<std::uint32_t>(ns)};
}

}  // namespace balins::bag
