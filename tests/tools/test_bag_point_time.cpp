// Per-point time layouts of PointCloud2 (tools/bag/point_time_layout.h):
// each known driver layout on a hand-serialized cloud whose times are known,
// the two `timestamp` float64 layouts told apart by magnitude, the stamp at
// the sweep's end, and the errors that name the fields and the setup keys.
#include <catch2/catch.hpp>

#include <cstring>
#include <tuple>

#include "tools/bag/message_types.h"
#include "tools/bag/point_time_layout.h"
#include "tools/bag/pointcloud2_decoder.h"

using namespace balins::bag;
using Catch::Contains;

namespace {

constexpr std::uint32_t kStampSec = 1700000000;
constexpr int kPoints = 5;
// Point i lies 0.025 * i s after the stamp (a 0.1 s sweep). Absolute float64
// seconds near 1.7e9 carry ~2.4e-7 s resolution, float64 ns ~2.4e-7 s too:
// 1e-6 s is a bound no correct decoding exceeds and any wrong unit does.
constexpr double kDt = 0.025, kTimeTol = 1e-6;

struct Bytes {
  std::vector<std::uint8_t> b;
  template <typename T>
  Bytes& put(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
    return *this;
  }
  Bytes& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
};

// x y z float32 at 0, 4, 8, then the time field at 12 (8 bytes reserved).
std::vector<std::uint8_t> cloud(const std::string& time_field, std::uint8_t datatype, double (*value)(int)) {
  Bytes w;
  w.put<std::uint32_t>(0).put<std::uint32_t>(kStampSec).put<std::uint32_t>(0).str("lidar");
  w.put<std::uint32_t>(1).put<std::uint32_t>(kPoints);
  const bool has_time = !time_field.empty();
  w.put<std::uint32_t>(has_time ? 4 : 3);
  for (const char* axis : {"x", "y", "z"}) {
    w.str(axis).put<std::uint32_t>(static_cast<std::uint32_t>(4 * (axis[0] - 'x'))).put<std::uint8_t>(kFloat32).put<std::uint32_t>(1);
  }
  if (has_time) w.str(time_field).put<std::uint32_t>(12).put<std::uint8_t>(datatype).put<std::uint32_t>(1);
  w.put<std::uint8_t>(0).put<std::uint32_t>(20).put<std::uint32_t>(20 * kPoints).put<std::uint32_t>(20 * kPoints);
  for (int i = 0; i < kPoints; ++i) {
    w.put<float>(1.0f + i).put<float>(2.0f).put<float>(3.0f);
    std::uint8_t t[8] = {};
    if (datatype == kFloat64) {
      const double v = has_time ? value(i) : 0.0;
      std::memcpy(t, &v, 8);
    } else if (datatype == kFloat32) {
      const float v = static_cast<float>(value(i));
      std::memcpy(t, &v, 4);
    } else {
      const std::uint32_t v = static_cast<std::uint32_t>(value(i));
      std::memcpy(t, &v, 4);
    }
    w.b.insert(w.b.end(), t, t + 8);
  }
  w.put<std::uint8_t>(1);
  return w.b;
}

struct CloudMessage {
  Connection connection;
  std::vector<std::uint8_t> bytes;
  BagMessage m;
  explicit CloudMessage(std::vector<std::uint8_t> data) : bytes(std::move(data)) {
    connection.topic = "/points";
    connection.type = "sensor_msgs/PointCloud2";
    connection.md5sum = kPointCloud2Md5;
    m.connection = &connection;
    m.data = bytes.data();
    m.size = bytes.size();
  }
};

void checkTimes(const balins::LidarFrame& f, double first_point_time) {
  REQUIRE(f.points.size() == static_cast<std::size_t>(kPoints));
  CHECK(f.timestamp == Approx(first_point_time).margin(kTimeTol));
  for (int i = 0; i < kPoints; ++i) CHECK(f.points[i].time_offset == Approx(kDt * i).margin(kTimeTol));
}

}  // namespace

TEST_CASE("PointCloud2 time: every known driver layout is found and read", "[bag][point_time]") {
  const double stamp = kStampSec;
  struct Case {
    const char* field;
    std::uint8_t datatype;
    double (*value)(int);
    const char* layout;
  };
  const Case cases[] = {
      {"time", kFloat32, [](int i) { return kDt * i; }, "Velodyne"},
      {"t", kUint32, [](int i) { return 1e9 * kDt * i; }, "Ouster"},
      {"timestamp", kFloat64, [](int i) { return kStampSec + kDt * i; }, "Hesai"},
      {"timestamp", kFloat64, [](int i) { return 1e9 * (kStampSec + kDt * i); }, "livox_ros_driver2"},
      {"offset_time", kUint32, [](int i) { return 1e9 * kDt * i; }, "Livox offset_time"},
  };
  for (const Case& k : cases) {
    INFO(k.layout);
    CloudMessage msg(cloud(k.field, k.datatype, k.value));
    PointCloud2Stats stats;
    checkTimes(decodePointCloud2(msg.m, {}, &stats), stamp);
    CHECK(stats.time_field == k.field);
    CHECK_THAT(stats.time_layout, Contains(k.layout));
  }
}

TEST_CASE("PointCloud2 time: stamp at the end of the sweep, and no time field", "[bag][point_time]") {
  CloudMessage relative(cloud("t", kUint32, [](int i) { return 1e9 * kDt * i; }));
  PointCloud2Options end;
  end.stamp_at_sweep_end = true;
  // The latest point (4 x 25 ms) falls on the stamp.
  checkTimes(decodePointCloud2(relative.m, end), kStampSec - kDt * (kPoints - 1));
  // Absolute times do not depend on what the stamp marks.
  CloudMessage absolute(cloud("timestamp", kFloat64, [](int i) { return kStampSec + kDt * i; }));
  checkTimes(decodePointCloud2(absolute.m, end), kStampSec);

  CloudMessage none(cloud("", kFloat64, nullptr));
  PointCloud2Options sweep;
  sweep.sweep_duration = 0.1;
  PointCloud2Stats stats;
  CHECK(decodePointCloud2(none.m, sweep, &stats).timestamp == Approx(kStampSec + 0.05).margin(kTimeTol));
  CHECK(stats.time_field.empty());
  sweep.stamp_at_sweep_end = true;
  CHECK(decodePointCloud2(none.m, sweep).timestamp == Approx(kStampSec - 0.05).margin(kTimeTol));
}

TEST_CASE("PointCloud2 time: layouts that do not fit name the fields and the setup keys", "[bag][point_time]") {
  // `timestamp` float64 in microseconds fits neither s nor ns.
  CloudMessage micro(cloud("timestamp", kFloat64, [](int i) { return 1e6 * (kStampSec + kDt * i); }));
  CHECK_THROWS_WITH(decodePointCloud2(micro.m), Contains("x float32, y float32, z float32, timestamp float64") &&
                                                    Contains("Hesai") && Contains("livox_ros_driver2") &&
                                                    Contains("lidar.point_time.{field, type, unit, reference}"));
  // The same described in the setup's terms reads back.
  PointCloud2Options us;
  us.time_format = PointTimeFormat::kCustom;
  us.time_field = "timestamp";
  us.time_datatype = "float64";
  us.time_scale = 1e-6;
  us.time_absolute = true;
  checkTimes(decodePointCloud2(micro.m, us), kStampSec);
  // A datatype other than the setup says.
  us.time_datatype = "float32";
  CHECK_THROWS_WITH(decodePointCloud2(micro.m, us), Contains("is float64, not float32"));
  // A time-like field of no known layout (Velodyne's name in float64).
  CloudMessage odd(cloud("time", kFloat64, [](int i) { return kDt * i; }));
  CHECK_THROWS_WITH(decodePointCloud2(odd.m), Contains("no known per-point time layout") && Contains("time float64"));
  // Ouster's t read as seconds: offsets of millions of seconds.
  CloudMessage ouster(cloud("t", kUint32, [](int i) { return 1e9 * kDt * i; }));
  PointCloud2Options seconds;
  seconds.time_format = PointTimeFormat::kCustom;
  seconds.time_field = "t";
  CHECK_THROWS_WITH(decodePointCloud2(ouster.m, seconds), Contains("wrong unit or reference"));
}
