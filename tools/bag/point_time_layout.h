// Per-point time layouts of PointCloud2 clouds as common LiDAR drivers write
// them, and the sensor_msgs/PointField datatypes they are stored in.
//
//   driver                        field        datatype  unit  reference
//   Velodyne (velodyne_pointcloud) time         float32   s     relative to header.stamp
//   Ouster (ouster-ros)           t            uint32    ns    relative to header.stamp
//   Hesai (HesaiLidar_ROS)        timestamp    float64   s     absolute
//   livox_ros_driver2             timestamp    float64   ns    absolute
//   Livox CustomMsg converted     offset_time  uint32    ns    relative to header.stamp
//
// Two layouts share `timestamp` float64; they differ by nine orders of
// magnitude, so the one whose times fall near header.stamp is the one meant
// (pointcloud2_decoder.cpp checks every candidate against the cloud).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace balins::bag {

// sensor_msgs/PointField datatypes.
enum : std::uint8_t { kInt8 = 1, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::size_t datatypeSize(std::uint8_t datatype);  // 0 for an unknown datatype
// "int8" .. "float64"; "datatype N" for an unknown one.
std::string datatypeName(std::uint8_t datatype);
// The datatype of a name ("float64" -> kFloat64); 0 for an unknown name.
std::uint8_t datatypeFromName(const std::string& name);

struct PointTimeLayout {
  std::string driver;        // for messages: "Velodyne", "Ouster", ...
  std::string field;         // field name
  std::uint8_t datatype = 0; // 0: any datatype (a user's layout that does not name one)
  double scale = 1.0;        // seconds per unit
  bool absolute = false;     // true: a time on the clock; false: relative to header.stamp
  std::string describe() const;  // "Velodyne: `time` float32 s relative to header.stamp"
};

// The table above, in that order.
const std::vector<PointTimeLayout>& knownPointTimeLayouts();

// Whether a field name suggests a per-point time (t, time*, *time, *stamp*,
// offset*): such a field that matches no known layout is an error, not a
// cloud without time.
bool looksLikeTimeField(const std::string& name);

}  // namespace balins::bag
