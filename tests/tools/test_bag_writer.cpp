// The bag writer (tools/bag/bag_writer.h, message_writers.h) read back by
// balins' reader, whose layout handling is checked against bags written by
// the ROS tools (test_bag_real, test_bag_python); that python3-rosbag reads
// what this writer writes is test_sim_bags' part.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tools/bag/bag_error.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/bag_writer.h"
#include "tools/bag/imu_decoder.h"
#include "tools/bag/livox_decoder.h"
#include "tools/bag/message_writers.h"
#include "tools/bag/point_time_layout.h"
#include "tools/bag/pointcloud2_decoder.h"

using namespace balins::bag;
using Catch::Contains;

namespace {

const std::string kWriterTmp = std::string(BALINS_TEST_TMP_DIR) + "/bag_writer_";

// Message k of a test connection: bytes that name it, of varying length.
std::vector<std::uint8_t> writerPayload(std::uint32_t connection, std::uint32_t k) {
  std::vector<std::uint8_t> b(5 + (k * 37) % 300);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(connection * 100 + k + i);
  return b;
}

MessageType writerTestType(const char* name) {
  return {name, std::string(32, 'a'), "uint8[] data\n"};
}

}  // namespace

TEST_CASE("bag writer: every message read back in time order, in every chunk compression", "[bag][writer]") {
  for (ChunkCompression compression : {ChunkCompression::kNone, ChunkCompression::kBz2, ChunkCompression::kLz4}) {
    const std::string path = kWriterTmp + compressionName(compression) + ".bag";
    INFO(path);
    // 1 kB chunks: the 60 messages (~10 kB) span several, so chunk infos,
    // per-chunk index records and connection records inside chunks are all used.
    BagWriter w(path, {compression, 1024});
    const std::uint32_t a = w.addConnection("/a", writerTestType("test_msgs/A"), "/node_a");
    const std::uint32_t b = w.addConnection("/b", writerTestType("test_msgs/B"));
    for (std::uint32_t k = 0; k < 30; ++k) {
      // /b is recorded 1 ms after /a, except message 10 of /b, recorded out
      // of order (before everything): the index must order it first.
      w.write(a, Time{100, k * 10000000u}, writerPayload(a, k));
      w.write(b, k == 10 ? Time{99, 0} : Time{100, k * 10000000u + 1000000u}, writerPayload(b, k));
    }
    w.close();
    CHECK(w.messageCount() == 60);

    BagReader bag(path);
    CHECK_FALSE(bag.recovery().used);
    REQUIRE(bag.connections().size() == 2);
    CHECK(bag.connections()[0].topic == "/a");
    CHECK(bag.connections()[0].type == "test_msgs/A");
    CHECK(bag.connections()[0].md5sum == std::string(32, 'a'));
    CHECK(bag.connections()[0].message_definition == "uint8[] data\n");
    CHECK(bag.connections()[0].callerid == "/node_a");
    CHECK(bag.chunks().size() > 5);
    for (const ChunkSummary& c : bag.chunks()) CHECK(c.compression == compressionName(compression));
    CHECK(bag.messageCount() == 60);
    CHECK(bag.startTime() == Time{99, 0});
    CHECK(bag.endTime() == Time{100, 291000000});

    auto stream = bag.messages();
    BagMessage m;
    std::vector<std::pair<std::string, std::uint32_t>> order;
    Time previous{0, 0};
    while (stream.next(m)) {
      CHECK_FALSE(m.time < previous);
      previous = m.time;
      const std::uint32_t c = m.connection->topic == "/a" ? 0 : 1;
      // The message's number from its time (the out-of-order one is /b's 10).
      const std::uint32_t k = m.time.sec == 99 ? 10 : (m.time.nsec - c * 1000000u) / 10000000u;
      const std::vector<std::uint8_t> expected = writerPayload(c, k);
      REQUIRE(m.size == expected.size());
      CHECK(std::equal(expected.begin(), expected.end(), m.data));
      order.emplace_back(m.connection->topic, k);
    }
    REQUIRE(order.size() == 60);
    CHECK(order.front() == std::make_pair(std::string("/b"), 10u));
  }
}

TEST_CASE("bag writer: a bag never closed reads as a cut recording, up to its last chunk", "[bag][writer]") {
  const std::string path = kWriterTmp + "unclosed.bag";
  {
    BagWriter w(path, {ChunkCompression::kNone, 512});
    const std::uint32_t a = w.addConnection("/a", writerTestType("test_msgs/A"));
    for (std::uint32_t k = 0; k < 20; ++k) w.write(a, Time{1, k}, writerPayload(a, k));
  }  // no close(): the chunks written so far, no index section, index_pos 0
  BagReader bag(path);
  CHECK(bag.recovery().used);
  CHECK_THAT(bag.recovery().reason, Contains("index_pos is 0"));
  // Chunks are written when they reach 512 bytes; what was still buffered is lost.
  CHECK(bag.messageCount() > 0);
  CHECK(bag.messageCount() < 20);
}

TEST_CASE("bag writer: misuse is an error naming the file", "[bag][writer]") {
  const std::string path = kWriterTmp + "misuse.bag";
  BagWriter w(path);
  CHECK_THROWS_WITH(w.addConnection("/a", {"test_msgs/A", "abc", "uint8 x\n"}),
                    Contains(path) && Contains("32-digit md5sum"));
  const std::uint32_t a = w.addConnection("/a", writerTestType("test_msgs/A"));
  CHECK_THROWS_WITH(w.write(a + 1, Time{1, 0}, {}), Contains("never added"));
  CHECK_THROWS_WITH(w.write(a, Time{1, 1000000000u}, {}), Contains("nsec"));
  w.close();
  CHECK_THROWS_WITH(w.write(a, Time{1, 0}, {}), Contains("after close()"));
  CHECK_THROWS_WITH(BagWriter("/nonexistent-dir/x.bag"), Contains("/nonexistent-dir/x.bag") && Contains("cannot create"));
}

TEST_CASE("rosTime: the nearest nanosecond, also of a small offset on an epoch clock", "[bag][writer]") {
  CHECK(rosTime(0.0) == Time{0, 0});
  CHECK(rosTime(1.5) == Time{1, 500000000});
  CHECK(rosTime(2.9999999999) == Time{3, 0});  // rounds up into the next second
  // 1700000000.1 as a double is 1700000000.099999904632568359375; a 3 ns
  // offset added to it first would be lost in its 0.24 us ulp.
  CHECK(rosTime(1700000000.1, 3e-9) == Time{1700000000, 100000003 - 95});
  CHECK(rosTime(5.0, -0.25) == Time{4, 750000000});
  CHECK_THROWS_AS(rosTime(-1.0), BagError);
  CHECK_THROWS_AS(rosTime(5e9), BagError);
}

// The encoders against the decoders (the decoders read the ROS tools' bags
// exactly: test_bag_python), through a written and re-read bag.
TEST_CASE("message encoders: Imu, PointCloud2 and CustomMsg decode to the values encoded", "[bag][writer]") {
  const std::string path = kWriterTmp + "messages.bag";
  const RosHeader h{7, Time{1700000000, 250000000}, "frame"};
  {
    BagWriter w(path);
    const std::uint32_t imu = w.addConnection("/imu", imuMessageType());
    const std::uint32_t cloud = w.addConnection("/cloud", pointCloud2MessageType());
    const std::uint32_t livox = w.addConnection("/livox", livoxCustomMsgType("livox_ros_driver2"));
    w.write(imu, h.stamp, encodeImu(h, {0.5, -0.25, 0.125}, {1.0, 2.0, 9.75}));
    std::vector<std::uint8_t> data(16 * 2);
    const float values[8] = {1.5f, -2.0f, 3.25f, 0.05f, 4.0f, 5.0f, -6.0f, 0.0f};  // x y z time per point
    std::memcpy(data.data(), values, sizeof values);
    w.write(cloud, h.stamp,
            encodePointCloud2(h, {{"x", 0, kFloat32}, {"y", 4, kFloat32}, {"z", 8, kFloat32}, {"time", 12, kFloat32}},
                              16, 2, data));
    w.write(livox, h.stamp, encodeLivoxCustomMsg(h, 1700000000250000000ull, 3, {{1000, 1.0f, 2.0f, 3.0f, 40, 16, 2}}));
    w.close();
  }
  BagReader bag(path);
  auto stream = bag.messages();
  BagMessage m;
  REQUIRE(stream.next(m));
  const ImuMessage imu = decodeImu(m);
  CHECK(imu.header.seq == 7);
  CHECK(imu.header.frame_id == "frame");
  CHECK(imu.sample.gyro == Eigen::Vector3d(0.5, -0.25, 0.125));
  CHECK(imu.sample.accel == Eigen::Vector3d(1.0, 2.0, 9.75));
  CHECK_FALSE(imu.hasOrientation());
  REQUIRE(stream.next(m));
  PointCloud2Stats stats;
  const balins::LidarFrame cloud = decodePointCloud2(m, {}, &stats);
  CHECK(stats.time_field == "time");
  REQUIRE(cloud.points.size() == 2);
  CHECK(cloud.points[1].p == Eigen::Vector3d(4.0, 5.0, -6.0));
  // Earliest point first: offsets 0.05 - 0 and 0, timestamp stamp + 0.
  CHECK(cloud.points[0].time_offset == Approx(static_cast<double>(0.05f)).margin(1e-15));
  REQUIRE(stream.next(m));
  LivoxFrameInfo info;
  const balins::LidarFrame livox = decodeLivoxCustomMsg(m, &info);
  CHECK(m.connection->type == "livox_ros_driver2/CustomMsg");
  CHECK(info.timebase_ns == 1700000000250000000ull);
  CHECK(info.lidar_id == 3);
  REQUIRE(livox.points.size() == 1);
  CHECK(livox.points[0].p == Eigen::Vector3d(1.0, 2.0, 3.0));
  CHECK(livox.points[0].time_offset == Approx(1e-6).margin(1e-18));
  CHECK(livox.points[0].intensity == 40.0f);
  CHECK(livox.points[0].tag == 16);
  CHECK(livox.points[0].line == 2);
  CHECK_FALSE(stream.next(m));
}
