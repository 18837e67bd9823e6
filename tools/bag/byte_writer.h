// Little-endian serialization into a growing byte vector: the ROS1 wire
// format of messages (fixed-size fields as they are, strings and arrays with
// a uint32 length first) and the <len>name=value fields of bag record
// headers.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "tools/bag/bag_types.h"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "balins_bag writes little-endian ROS data with memcpy: a big-endian host needs byte swaps here"
#endif

namespace balins::bag {

class ByteWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u32(std::uint32_t v) { raw(&v, 4); }
  void u64(std::uint64_t v) { raw(&v, 8); }
  void f32(float v) { raw(&v, 4); }
  void f64(double v) { raw(&v, 8); }
  void time(Time t) {
    u32(t.sec);
    u32(t.nsec);
  }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }

  // One field of a record header: <uint32 len>name=value.
  void field(std::string_view name, const void* value, std::size_t n) {
    u32(static_cast<std::uint32_t>(name.size() + 1 + n));
    raw(name.data(), name.size());
    u8('=');
    raw(value, n);
  }
  void field(std::string_view name, std::string_view value) { field(name, value.data(), value.size()); }
  void fieldU8(std::string_view name, std::uint8_t v) { field(name, &v, 1); }
  void fieldU32(std::string_view name, std::uint32_t v) { field(name, &v, 4); }
  void fieldU64(std::string_view name, std::uint64_t v) { field(name, &v, 8); }
  void fieldTime(std::string_view name, Time t) {
    const std::uint32_t v[2] = {t.sec, t.nsec};
    field(name, v, 8);
  }

  std::size_t size() const { return bytes_.size(); }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }
  std::vector<std::uint8_t>& bytes() { return bytes_; }
  void clear() { bytes_.clear(); }

 private:
  std::vector<std::uint8_t> bytes_;
};

}  // namespace balins::bag
