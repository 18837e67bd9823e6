#include "tools/bag/point_time_layout.h"

#include <algorithm>
#include <cctype>

namespace balins::bag {

namespace {

const char* const kDatatypeNames[] = {"int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

}  // namespace

std::size_t datatypeSize(std::uint8_t d) {
  switch (d) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

std::string datatypeName(std::uint8_t d) {
  if (d >= kInt8 && d <= kFloat64) return kDatatypeNames[d - kInt8];
  return "datatype " + std::to_string(d);
}

std::uint8_t datatypeFromName(const std::string& name) {
  for (std::uint8_t d = kInt8; d <= kFloat64; ++d) {
    if (name == kDatatypeNames[d - kInt8]) return d;
  }
  return 0;
}

std::string PointTimeLayout::describe() const {
  const char* unit = scale == 1.0 ? "s" : scale == 1e-3 ? "ms" : scale == 1e-6 ? "us" : scale == 1e-9 ? "ns" : "units";
  return driver + ": `" + field + "` " + (datatype ? datatypeName(datatype) : std::string("any type")) + " " + unit +
         (absolute ? " absolute" : " relative to header.stamp");
}

const std::vector<PointTimeLayout>& knownPointTimeLayouts() {
  static const std::vector<PointTimeLayout> layouts = {
      {"Velodyne", "time", kFloat32, 1.0, false},
      {"Ouster", "t", kUint32, 1e-9, false},
      {"Hesai", "timestamp", kFloat64, 1.0, true},
      {"livox_ros_driver2", "timestamp", kFloat64, 1e-9, true},
      {"Livox offset_time", "offset_time", kUint32, 1e-9, false},
  };
  return layouts;
}

bool looksLikeTimeField(const std::string& name) {
  const std::string n = lower(name);
  return n == "t" || contains(n, "time") || contains(n, "stamp") || n.rfind("offset", 0) == 0;
}

}  // namespace balins::bag
