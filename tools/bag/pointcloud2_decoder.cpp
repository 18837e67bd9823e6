#include "tools/bag/pointcloud2_decoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "tools/bag/message_types.h"
#include "tools/bag/point_time_layout.h"

namespace balins::bag {

namespace {

struct PointField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 0;
};

// Reads one scalar of `datatype` at p (inside the point, bounds checked by
// the caller) as double, swapping bytes for big-endian clouds.
template <typename T>
double load(const std::uint8_t* p, bool swap) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return static_cast<double>(v);
}

double loadAs(const std::uint8_t* p, std::uint8_t datatype, bool swap) {
  switch (datatype) {
    case kInt8: return load<std::int8_t>(p, false);
    case kUint8: return load<std::uint8_t>(p, false);
    case kInt16: return load<std::int16_t>(p, swap);
    case kUint16: return load<std::uint16_t>(p, swap);
    case kInt32: return load<std::int32_t>(p, swap);
    case kUint32: return load<std::uint32_t>(p, swap);
    case kFloat32: return load<float>(p, swap);
    case kFloat64: return load<double>(p, swap);
    default: return 0.0;  // rejected when the field list is read
  }
}

const PointField* findField(const std::vector<PointField>& fields, const std::string& name) {
  for (const PointField& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string fieldList(const std::vector<PointField>& fields) {
  std::string s;
  for (const PointField& f : fields) s += (s.empty() ? "" : ", ") + f.name;
  return s.empty() ? "none" : s;
}

// A field that the decoder reads: checked once against point_step.
struct Access {
  bool present = false;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
};

Access access(const std::vector<PointField>& fields, const std::string& name, std::uint32_t point_step, bool required,
              const std::string& where) {
  Access a;
  const PointField* f = findField(fields, name);
  if (!f) {
    if (required) throw BagError(where + ": no field '" + name + "' among the fields (" + fieldList(fields) + ")");
    return a;
  }
  const std::size_t size = datatypeSize(f->datatype);
  if (size == 0) {
    throw BagError(where + ": field '" + name + "' has unknown datatype " + std::to_string(f->datatype));
  }
  if (f->count == 0 || static_cast<std::uint64_t>(f->offset) + size > point_step) {
    throw BagError(where + ": field '" + name + "' (offset " + std::to_string(f->offset) + ", " + std::to_string(size) +
                   " bytes, count " + std::to_string(f->count) + ") does not fit in point_step " +
                   std::to_string(point_step));
  }
  a.present = true;
  a.offset = f->offset;
  a.datatype = f->datatype;
  return a;
}

// The parsed message: header, field list and the data bytes (inside m).
struct Cloud {
  std::string where;
  RosHeader header;
  std::uint32_t height = 0, width = 0, point_step = 0, row_step = 0;
  std::vector<PointField> fields;
  bool big_endian = false;
  const std::uint8_t* data = nullptr;

  const std::uint8_t* point(std::uint32_t r, std::uint32_t c) const {
    return data + static_cast<std::uint64_t>(r) * row_step + static_cast<std::uint64_t>(c) * point_step;
  }
  double load(const std::uint8_t* p, const Access& a) const { return loadAs(p + a.offset, a.datatype, big_endian); }
};

void checkSizes(const Cloud& c, std::uint32_t data_size) {
  if (static_cast<std::uint64_t>(c.width) * c.height == 0) return;
  if (static_cast<std::uint64_t>(c.width) * c.point_step > c.row_step) {
    throw BagError(c.where + ": row_step " + std::to_string(c.row_step) + " is smaller than width " +
                   std::to_string(c.width) + " x point_step " + std::to_string(c.point_step));
  }
  if (static_cast<std::uint64_t>(c.row_step) * c.height > data_size) {
    throw BagError(c.where + ": height " + std::to_string(c.height) + " x row_step " + std::to_string(c.row_step) +
                   " exceeds the " + std::to_string(data_size) + " data bytes");
  }
}

Cloud readCloud(const BagMessage& m) {
  requireType(m, {"sensor_msgs/PointCloud2"}, kPointCloud2Md5);
  ByteReader in = messageReader(m);
  Cloud c;
  c.where = in.context();
  c.header = readRosHeader(in);
  c.height = in.u32("height");
  c.width = in.u32("width");
  // PointField: string name (>= 4 bytes), uint32 offset, uint8 datatype, uint32 count.
  c.fields.resize(in.arrayLength(13, "fields"));
  for (PointField& f : c.fields) {
    f.name = std::string(in.string("fields.name"));
    f.offset = in.u32("fields.offset");
    f.datatype = in.u8("fields.datatype");
    f.count = in.u32("fields.count");
  }
  c.big_endian = in.u8("is_bigendian") != 0;
  c.point_step = in.u32("point_step");
  c.row_step = in.u32("row_step");
  const std::uint32_t data_size = in.arrayLength(1, "data");
  c.data = in.bytes(data_size, "data");
  in.u8("is_dense");
  requireFullyRead(in, m);
  checkSizes(c, data_size);
  return c;
}

std::string typedFieldList(const std::vector<PointField>& fields) {
  std::string s;
  for (const PointField& f : fields) s += (s.empty() ? "" : ", ") + f.name + " " + datatypeName(f.datatype);
  return s.empty() ? "none" : s;
}

const char* const kSetupKeys =
    "set lidar.point_time.{field, type, unit, reference} in the sensor setup (docs/sensor_setup.md), or "
    "field: none to run without deskew";

// The range of (time - header.stamp) in s over the cloud's finite points
// under `layout`; empty (min > max) when no point is finite.
std::pair<double, double> offsetRange(const Cloud& c, const Access& xyz_x, const Access& time,
                                      const PointTimeLayout& layout) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const double stamp = c.header.stamp.toSec();
  for (std::uint32_t r = 0; r < c.height; ++r) {
    for (std::uint32_t k = 0; k < c.width; ++k) {
      const std::uint8_t* p = c.point(r, k);
      if (!std::isfinite(c.load(p, xyz_x))) continue;
      const double t = c.load(p, time) * layout.scale;
      const double offset = layout.absolute ? t - stamp : t;
      lo = std::min(lo, offset);
      hi = std::max(hi, offset);
    }
  }
  return {lo, hi};
}

std::string rangeText(std::pair<double, double> range) {
  return "[" + std::to_string(range.first) + ", " + std::to_string(range.second) + "] s";
}

// The layout a non-kAuto format names.
PointTimeLayout namedLayout(const PointCloud2Options& o, const std::string& where) {
  const auto& known = knownPointTimeLayouts();
  switch (o.time_format) {
    case PointTimeFormat::kVelodyne: return known[0];
    case PointTimeFormat::kOuster: return known[1];
    case PointTimeFormat::kHesai: return known[2];
    case PointTimeFormat::kLivox2: return known[3];
    default: break;
  }
  const std::uint8_t datatype = o.time_datatype.empty() ? 0 : datatypeFromName(o.time_datatype);
  if (o.time_field.empty() || !(o.time_scale > 0.0) || (!o.time_datatype.empty() && datatype == 0)) {
    throw BagError(where + ": a custom per-point time needs a field name, a known datatype and a positive unit "
                           "(got field '" + o.time_field + "', type '" + o.time_datatype + "')");
  }
  return {"sensor setup", o.time_field, datatype, o.time_scale, o.time_absolute};
}

// The layout of a named format, checked against the cloud's field list.
PointTimeLayout checkedNamedLayout(const PointCloud2Options& o, const Cloud& c) {
  const PointTimeLayout layout = namedLayout(o, c.where);
  const PointField* f = findField(c.fields, layout.field);
  if (!f) {
    throw BagError(c.where + ": no per-point time field '" + layout.field + "' (" + layout.describe() +
                   ") among the fields (" + typedFieldList(c.fields) + "); " + kSetupKeys);
  }
  if (layout.datatype != 0 && f->datatype != layout.datatype) {
    throw BagError(c.where + ": per-point time field '" + layout.field + "' is " + datatypeName(f->datatype) +
                   ", not " + datatypeName(layout.datatype) + " (" + layout.describe() + "); " + kSetupKeys);
  }
  return layout;
}

std::string knownLayoutList() {
  std::string s;
  for (const PointTimeLayout& l : knownPointTimeLayouts()) s += (s.empty() ? "" : ", ") + l.describe();
  return s;
}

// kAuto: the first known layout whose name and datatype match and whose
// times fall within max_time_offset of the stamp; false for a cloud without
// any time-like field.
bool autoLayout(const PointCloud2Options& o, const Cloud& c, const Access& x, PointTimeLayout& out) {
  std::string tried;
  for (const PointTimeLayout& layout : knownPointTimeLayouts()) {
    const PointField* f = findField(c.fields, layout.field);
    if (!f || f->datatype != layout.datatype) continue;
    const Access time = access(c.fields, layout.field, c.point_step, true, c.where);
    const auto range = offsetRange(c, x, time, layout);
    if (!(range.first <= range.second) || (range.first >= -o.max_time_offset && range.second <= o.max_time_offset)) {
      out = layout;
      return true;
    }
    tried += "; " + layout.describe() + " gives offsets from header.stamp in " + rangeText(range);
  }
  bool time_like = false;
  for (const PointField& f : c.fields) time_like = time_like || looksLikeTimeField(f.name);
  if (!time_like) return false;
  throw BagError(c.where + ": no known per-point time layout fits the fields (" + typedFieldList(c.fields) + ")" +
                 (tried.empty() ? std::string("; known: ") + knownLayoutList() : tried) + "; " + kSetupKeys);
}

}  // namespace

namespace {

struct FieldAccess {
  Access x, y, z, intensity, ring, time;
};

FieldAccess fieldAccess(const Cloud& c, const PointCloud2Options& o, const PointTimeLayout* time) {
  FieldAccess a;
  a.x = access(c.fields, "x", c.point_step, true, c.where);
  a.y = access(c.fields, "y", c.point_step, true, c.where);
  a.z = access(c.fields, "z", c.point_step, true, c.where);
  if (!o.intensity_field.empty()) a.intensity = access(c.fields, o.intensity_field, c.point_step, false, c.where);
  if (!o.ring_field.empty()) a.ring = access(c.fields, o.ring_field, c.point_step, false, c.where);
  if (time) a.time = access(c.fields, time->field, c.point_step, true, c.where);
  return a;
}

// The finite points with offsets relative to header.stamp; *dropped counts the others.
std::vector<LidarPoint> readPoints(const Cloud& c, const PointCloud2Options& o, const FieldAccess& a,
                                   const PointTimeLayout* time, std::size_t* dropped) {
  std::vector<LidarPoint> points;
  points.reserve(static_cast<std::size_t>(static_cast<std::uint64_t>(c.width) * c.height));
  const double stamp = c.header.stamp.toSec();
  for (std::uint32_t r = 0; r < c.height; ++r) {
    for (std::uint32_t k = 0; k < c.width; ++k) {
      const std::uint8_t* p = c.point(r, k);
      const std::string index = std::to_string(static_cast<std::uint64_t>(r) * c.width + k);
      LidarPoint q;
      q.p = Eigen::Vector3d(c.load(p, a.x), c.load(p, a.y), c.load(p, a.z));
      if (!q.p.allFinite()) {
        ++*dropped;
        continue;
      }
      if (a.intensity.present) q.intensity = static_cast<float>(c.load(p, a.intensity));
      if (a.ring.present) {
        const double ring = c.load(p, a.ring);
        if (!(ring >= 0.0 && ring <= 255.0)) {
          throw BagError(c.where + ": field '" + o.ring_field + "' of point " + index + " is " + std::to_string(ring) +
                         ", outside 0..255");
        }
        q.line = static_cast<std::uint8_t>(ring);
      }
      if (time) {
        const double t = c.load(p, a.time) * time->scale;
        q.time_offset = time->absolute ? t - stamp : t;
        if (!std::isfinite(q.time_offset)) {
          throw BagError(c.where + ": non-finite time in field '" + time->field + "' of point " + index);
        }
      }
      points.push_back(q);
    }
  }
  return points;
}

// Checks the offsets against max_time_offset, then puts the frame on the
// clock: the stamp convention, then the frame start at the earliest point
// (the options' comments in the header).
void placeInTime(LidarFrame& frame, const PointCloud2Options& o, const PointTimeLayout* time, const std::string& where) {
  if (!time) {
    frame.timestamp += (o.stamp_at_sweep_end ? -0.5 : 0.5) * o.sweep_duration;
    return;
  }
  if (frame.points.empty()) return;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const LidarPoint& q : frame.points) {
    lo = std::min(lo, q.time_offset);
    hi = std::max(hi, q.time_offset);
  }
  if (hi > o.max_time_offset || lo < -o.max_time_offset) {
    throw BagError(where + ": per-point time field '" + time->field + "' read as " + time->describe() +
                   " gives offsets from header.stamp in " + rangeText({lo, hi}) + ", beyond +-" +
                   std::to_string(o.max_time_offset) + " s: wrong unit or reference? " + kSetupKeys);
  }
  const double shift = o.stamp_at_sweep_end && !time->absolute ? -hi : 0.0;
  const double start = o.start_at_earliest_point ? lo + shift : shift;
  frame.timestamp += start;
  for (LidarPoint& q : frame.points) q.time_offset += shift - start;
}

}  // namespace

LidarFrame decodePointCloud2(const BagMessage& m, const PointCloud2Options& options, PointCloud2Stats* stats) {
  const Cloud c = readCloud(m);
  const Access x = access(c.fields, "x", c.point_step, true, c.where);
  PointTimeLayout layout;
  bool has_time = false;
  if (options.time_format == PointTimeFormat::kAuto) {
    has_time = autoLayout(options, c, x, layout);
  } else if (options.time_format != PointTimeFormat::kNone) {
    layout = checkedNamedLayout(options, c);
    has_time = true;
  }
  const PointTimeLayout* time = has_time ? &layout : nullptr;
  std::size_t dropped = 0;
  LidarFrame frame;
  frame.timestamp = c.header.stamp.toSec();
  frame.points = readPoints(c, options, fieldAccess(c, options, time), time, &dropped);
  placeInTime(frame, options, time, c.where);
  if (stats) {
    stats->points_in_message = static_cast<std::size_t>(static_cast<std::uint64_t>(c.width) * c.height);
    stats->dropped_non_finite = dropped;
    stats->time_field = has_time ? layout.field : std::string();
    stats->time_layout = has_time ? layout.describe() : std::string();
    stats->time_scale = has_time ? layout.scale : 0.0;
    stats->time_absolute = has_time && layout.absolute;
    stats->fields.clear();
    for (const PointField& f : c.fields) stats->fields.push_back(f.name + " " + datatypeName(f.datatype));
  }
  return frame;
}

}  // namespace balins::bag
