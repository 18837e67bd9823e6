// sensor_msgs/PointCloud2 -> LidarFrame, driven by the message's field list
// (names, datatypes, offsets, is_bigendian, point_step, row_step).
//
// Per-point time is where LiDAR drivers differ most (and what users of LIO
// systems report most). The known layouts (point_time_layout.h: Velodyne
// `time`, Ouster `t`, Hesai and livox_ros_driver2 `timestamp`, `offset_time`)
// are matched by field name and datatype, and a candidate is accepted only if
// its times fall within max_time_offset of header.stamp; a layout that does
// not fit is an error naming the field, the range found and the sensor-setup
// keys that describe another layout (lidar.point_time.{field, type, unit,
// reference}, docs/sensor_setup.md).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "lidar/point_types.h"
#include "tools/bag/bag_types.h"

namespace balins::bag {

enum class PointTimeFormat {
  kAuto,      // the known layouts by field name and datatype (see above); a cloud without any
              // time-like field (looksLikeTimeField) has no per-point time: stats say so
  kVelodyne,  // `time` float32, s, relative to header.stamp
  kOuster,    // `t` uint32, ns, relative to header.stamp
  kHesai,     // `timestamp` float64, s, absolute
  kLivox2,    // `timestamp` float64, ns, absolute (livox_ros_driver2)
  kCustom,    // time_field, time_datatype, time_scale, time_absolute below
  kNone,      // the cloud has no per-point time: every time_offset is 0
};

struct PointCloud2Options {
  PointTimeFormat time_format = PointTimeFormat::kAuto;
  std::string time_field;             // kCustom only: name of the per-point time field
  std::string time_datatype;          // kCustom only: its datatype ("float64", ...), checked; "" accepts any
  double time_scale = 1.0;            // kCustom only: seconds per unit of the field (1e-9 for ns, 1e-6 for us)
  bool time_absolute = false;         // kCustom only: true if the field holds absolute time, false if relative to header.stamp
  std::string intensity_field = "intensity";  // read into LidarPoint::intensity when present, else 0 ("": never)
  std::string ring_field = "ring";            // read into LidarPoint::line when present, else 0 (must be 0..255; "": never)
  // s: a point time further than this from header.stamp means the unit or
  // the reference is wrong (a LiDAR frame lasts ~0.1 s). Error, not a clamp.
  double max_time_offset = 1.0;
  // true: the frame timestamp is the earliest point's time and every offset
  // is >= 0 (the "frame start" of lidar/point_types.h); false: the frame
  // timestamp is header.stamp and offsets may be negative.
  bool start_at_earliest_point = true;
  // header.stamp marks the END of the sweep while relative times count from
  // its start (>= 0): times are shifted so that the latest point falls on the
  // stamp. Absolute times need no shift.
  bool stamp_at_sweep_end = false;
  // s, without per-point time: every point is put at the middle of the sweep
  // (stamp + sweep_duration / 2, or - with stamp_at_sweep_end), which halves
  // the largest time error of a point that cannot be deskewed; 0: at the stamp.
  double sweep_duration = 0.0;
};

struct PointCloud2Stats {
  std::size_t points_in_message = 0;  // width * height
  std::size_t dropped_non_finite = 0;  // points with NaN/inf x, y or z (no return in non-dense clouds)
  std::string time_field;              // the field used ("" without per-point time)
  std::string time_layout;             // the layout used, PointTimeLayout::describe() ("" without per-point time)
  std::vector<std::string> fields;     // every field of the cloud, "name datatype" (for messages)
  double time_scale = 0.0;             // seconds per unit used
  bool time_absolute = false;
};

// Throws BagError for another type or md5, missing x/y/z or time field,
// lengths that do not fit the data, or per-point times out of range.
LidarFrame decodePointCloud2(const BagMessage& m, const PointCloud2Options& options = {},
                             PointCloud2Stats* stats = nullptr);

}  // namespace balins::bag
