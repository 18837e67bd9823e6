// Bags written by Debian's python3-rosbag (tests/tools/write_test_bags.py)
// with Imu, PointCloud2 (Velodyne, Ouster, Hesai layouts) and Livox
// CustomMsg messages of known values, in all three chunk compressions; the
// decoders must return exactly those values. The expected values are the
// script's formulas, restated here; they are exactly representable in the
// float32/float64 fields, so coordinates compare with ==.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>

#include "tests/tools/written_bags.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/imu_decoder.h"
#include "tools/bag/lidar_frame_decoder.h"

using namespace balins::bag;
using balins::LidarFrame;
using balins::LidarPoint;

namespace {

constexpr std::uint32_t kSec = 1700000000;  // SEC in the script
// Absolute times as double seconds near 1.7e9 s carry an ulp of 2.4e-7 s;
// a value built from two rounded operations is within 2 ulp of the exact sum.
constexpr double kAbsTimeTol = 5e-7;
// Relative offsets below 1 s: a few ulp of 1e-16 s.
constexpr double kRelTimeTol = 1e-15;

}  // namespace

namespace {

std::vector<BagMessage> readAll(MessageStream& s) {
  std::vector<BagMessage> out;
  BagMessage m;
  while (s.next(m)) out.push_back(m);  // data pointers are not used after the next call
  return out;
}

template <typename F>
void forEachMessage(BagReader& bag, const std::string& topic, F f) {
  auto stream = bag.messages({topic});
  BagMessage m;
  int i = 0;
  while (stream.next(m)) f(m, i++);
  CHECK(i == 5);
}

void checkBag(const std::string& compression) {
  const std::string path = writtenBagDir() + "/written_" + compression + ".bag";
  BagReader bag(path);
  INFO(path);
  for (const auto& c : bag.chunks()) CHECK(c.compression == compression);
  CHECK(bag.chunks().size() > 5);  // chunk_threshold 4096: the messages span many chunks

  const std::map<std::string, std::uint64_t> counts = {{"/imu", 40},    {"/velodyne", 5}, {"/ouster", 5},
                                                       {"/hesai", 5},   {"/livox", 5},    {"/livox2", 5},
                                                       {"/bad_imu", 1}};
  const auto topics = bag.topics();
  REQUIRE(topics.size() == counts.size());
  for (const auto& t : topics) CHECK(t.message_count == counts.at(t.topic));

  SECTION("Imu: written out of order across chunks, read in time order with exact values") {
    auto stream = bag.messages({"/imu"});
    BagMessage m;
    std::uint32_t k = 0;
    while (stream.next(m)) {
      INFO("k = " << k);
      const ImuMessage imu = decodeImu(m);
      CHECK(imu.header.seq == k);
      CHECK(imu.header.stamp.sec == kSec);
      CHECK(imu.header.stamp.nsec == k * 5000000u);
      CHECK(imu.header.frame_id == "imu_link");
      CHECK(m.time == imu.header.stamp);
      CHECK(imu.sample.t == Time{kSec, k * 5000000u}.toSec());
      CHECK(imu.sample.gyro == Eigen::Vector3d(k / 8.0, -(k / 16.0), 0.5));
      CHECK(imu.sample.accel == Eigen::Vector3d(1.0 + k / 4.0, -2.0, 9.75));
      CHECK(imu.orientation.coeffs() == Eigen::Vector4d(0.0, 0.0, 0.6, 0.8));  // x y z w
      CHECK(imu.hasOrientation() == (k % 2 == 0));
      for (int i = 0; i < 9; ++i) {
        CHECK(imu.angular_velocity_covariance(i / 3, i % 3) == i / 32.0);
        CHECK(imu.linear_acceleration_covariance(i / 3, i % 3) == i / 16.0);
      }
      ++k;
    }
    CHECK(k == 40);
  }

  SECTION("Imu with accel_scale (an IMU that publishes g)") {
    auto stream = bag.messages({"/imu"});
    BagMessage m;
    REQUIRE(stream.next(m));
    ImuDecodeOptions o;
    o.accel_scale = 9.80665;
    CHECK(decodeImu(m, o).sample.accel == 9.80665 * Eigen::Vector3d(1.0, -2.0, 9.75));
  }

  SECTION("PointCloud2, Velodyne layout: float32 time in s relative, NaN point dropped and counted") {
    forEachMessage(bag, "/velodyne", [](const BagMessage& m, int f) {
      PointCloud2Stats stats;
      const LidarFrame frame = decodePointCloud2(m, {}, &stats);  // kAuto finds `time`
      CHECK(stats.time_field == "time");
      CHECK(stats.dropped_non_finite == 1);
      REQUIRE(frame.points.size() == 99);
      // Earliest point at (0 - 50) / 1024 s: the frame starts there.
      CHECK(frame.timestamp == Approx(Time{kSec, f * 100000000u}.toSec() - 50.0 / 1024).margin(kAbsTimeTol));
      std::size_t j = 0;
      for (int i = 0; i < 100; ++i) {
        if (i == 7) continue;
        const LidarPoint& p = frame.points[j++];
        INFO("point " << i);
        CHECK(p.p == Eigen::Vector3d(1.0 + i / 4.0, -(i / 8.0), f + 0.5));
        CHECK(p.intensity == static_cast<float>(i % 256));
        CHECK(p.line == i % 16);
        CHECK(p.time_offset == Approx(i / 1024.0).margin(kRelTimeTol));
      }
      PointCloud2Options keep;
      keep.start_at_earliest_point = false;
      const LidarFrame raw = decodePointCloud2(m, keep);
      CHECK(raw.timestamp == Time{kSec, f * 100000000u}.toSec());
      CHECK(raw.points.front().time_offset == -50.0 / 1024);
    });
  }

  SECTION("PointCloud2, Ouster layout: organized 2 x 64, padded rows, uint32 t in ns") {
    forEachMessage(bag, "/ouster", [](const BagMessage& m, int f) {
      PointCloud2Stats stats;
      const LidarFrame frame = decodePointCloud2(m, {}, &stats);
      CHECK(stats.time_field == "t");
      CHECK(stats.time_scale == 1e-9);
      REQUIRE(frame.points.size() == 128);
      CHECK(frame.timestamp == Approx(Time{kSec + 1, f * 100000000u}.toSec()).margin(kAbsTimeTol));
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 64; ++c) {
          const LidarPoint& p = frame.points[r * 64 + c];
          INFO("row " << r << " col " << c);
          CHECK(p.p == Eigen::Vector3d(c / 2.0, r, -1.5));
          CHECK(p.intensity == static_cast<float>(r * 64 + c));
          CHECK(p.line == r);
          CHECK(p.time_offset == Approx(c * 1562500 * 1e-9).margin(kRelTimeTol));
        }
      }
      // The same cloud read with the Velodyne convention has no `time` field.
      PointCloud2Options velodyne;
      velodyne.time_format = PointTimeFormat::kVelodyne;
      CHECK_THROWS_WITH(decodePointCloud2(m, velodyne), Catch::Contains("no per-point time field 'time'"));
      // `t` taken as seconds: offsets up to 98 million s, an error naming the unit.
      PointCloud2Options seconds;
      seconds.time_format = PointTimeFormat::kCustom;
      seconds.time_field = "t";
      seconds.time_scale = 1.0;
      CHECK_THROWS_WITH(decodePointCloud2(m, seconds), Catch::Contains("wrong unit"));
    });
  }

  SECTION("PointCloud2, Hesai layout: big-endian, float64, unaligned absolute timestamp") {
    forEachMessage(bag, "/hesai", [](const BagMessage& m, int f) {
      PointCloud2Stats stats;
      const LidarFrame frame = decodePointCloud2(m, {}, &stats);
      CHECK(stats.time_field == "timestamp");
      CHECK(stats.time_absolute);
      REQUIRE(frame.points.size() == 50);
      CHECK(frame.timestamp == Approx(kSec + 2.0 + f + 0.25).margin(kAbsTimeTol));
      for (int i = 0; i < 50; ++i) {
        const LidarPoint& p = frame.points[i];
        INFO("point " << i);
        CHECK(p.p == Eigen::Vector3d(i * 0.125, 2.0, -(i / 32.0)));
        CHECK(p.intensity == static_cast<float>(i));
        CHECK(p.line == i % 32);
        // Differences of absolute doubles: the absolute tolerance applies.
        CHECK(p.time_offset == Approx(i / 2048.0).margin(kAbsTimeTol));
      }
      PointCloud2Options relative;
      relative.time_format = PointTimeFormat::kCustom;
      relative.time_field = "timestamp";
      relative.time_absolute = false;
      CHECK_THROWS_WITH(decodePointCloud2(m, relative), Catch::Contains("wrong unit or reference"));
    });
  }

  for (const char* topic : {"/livox", "/livox2"}) {
    SECTION(std::string("Livox CustomMsg on ") + topic) {
      const std::uint8_t lidar_id = std::string(topic) == "/livox" ? 0 : 1;
      forEachMessage(bag, topic, [&](const BagMessage& m, int f) {
        LivoxFrameInfo info;
        const LidarFrame frame = decodeLivoxCustomMsg(m, &info);
        CHECK(info.lidar_id == lidar_id);
        CHECK(info.timebase_ns == (kSec + 3ull) * 1000000000ull + f * 100000000ull);
        CHECK(frame.timestamp == Approx(kSec + 3.0 + f * 0.1).margin(kAbsTimeTol));
        REQUIRE(frame.points.size() == 96);
        for (int i = 0; i < 96; ++i) {
          const LidarPoint& p = frame.points[i];
          INFO("point " << i);
          CHECK(p.p == Eigen::Vector3d(i / 4.0, -(i / 2.0), 0.25));
          CHECK(p.time_offset == Approx(i * 1e-5).margin(kRelTimeTol));
          CHECK(p.intensity == static_cast<float>(i));
          CHECK(p.tag == (i % 2 ? 0x10 : 0x00));
          CHECK(p.line == i % 6);
        }
        // The dispatcher gives the same frame.
        CHECK(decodeLidarFrame(m).points.size() == 96);
      });
    }
  }

  SECTION("A type whose md5 differs from the decoder's definition is an error that says so") {
    auto stream = bag.messages({"/bad_imu"});
    BagMessage m;
    REQUIRE(stream.next(m));
    CHECK(m.connection->type == "sensor_msgs/Imu");
    CHECK_THROWS_WITH(decodeImu(m), Catch::Contains("md5 " + m.connection->md5sum) &&
                                        Catch::Contains(std::string("md5 ") + kImuMd5) &&
                                        Catch::Contains("/bad_imu"));
  }

  SECTION("A decoder given another type names both types") {
    auto stream = bag.messages({"/velodyne"});
    BagMessage m;
    REQUIRE(stream.next(m));
    CHECK_THROWS_WITH(decodeImu(m), Catch::Contains("has type sensor_msgs/PointCloud2, expected sensor_msgs/Imu"));
    auto imu = bag.messages({"/imu"});
    REQUIRE(imu.next(m));
    CHECK_THROWS_WITH(decodeLidarFrame(m), Catch::Contains("not a LiDAR type"));
  }

  SECTION("All topics at once: one time-ordered stream of 66 messages") {
    auto stream = bag.messages();
    const auto all = readAll(stream);
    CHECK(all.size() == 66);
    for (std::size_t i = 1; i < all.size(); ++i) CHECK_FALSE(all[i].time < all[i - 1].time);
  }
}

}  // namespace

TEST_CASE("python3-rosbag bag, uncompressed chunks: decoded values are the written ones", "[bag][python]") {
  checkBag("none");
}

TEST_CASE("python3-rosbag bag, bz2 chunks: decoded values are the written ones", "[bag][python]") {
  checkBag("bz2");
}

TEST_CASE("python3-rosbag bag, lz4 chunks: decoded values are the written ones", "[bag][python]") {
  checkBag("lz4");
}
