// The bag reader against real bags written by the ROS tools themselves
// (tests/data/rosbag). Expected counts and times are the figures of
// tests/data/README.md, not output of this reader.
#include <catch2/catch.hpp>

#include <cstring>
#include <map>
#include <string>

#include "tools/bag/bag_reader.h"

using balins::bag::BagMessage;
using balins::bag::BagReader;

namespace {

const std::string kDir = std::string(BALINS_TEST_DATA_DIR) + "/rosbag/";

// tests/data/README.md gives times with 6 decimals: rounding error <= 0.5 us,
// plus the nanosecond-to-double conversion (~2e-7 s at 1.4e9 s).
constexpr double kReadmeTimeTol = 0.5e-6 + 2.5e-7;

const std::map<std::string, std::pair<std::string, std::uint64_t>> kCruiseTopics = {
    {"/rosout", {"rosgraph_msgs/Log", 10}},
    {"/tf", {"tf/tfMessage", 2688}},
    {"/tf_static", {"tf2_msgs/TFMessage", 1}},
    {"/turtle1/cmd_vel", {"geometry_msgs/Twist", 357}},
    {"/turtle1/color_sensor", {"turtlesim/Color", 1351}},
    {"/turtle1/pose", {"turtlesim/Pose", 1344}},
    {"/turtle2/cmd_vel", {"geometry_msgs/Twist", 208}},
    {"/turtle2/color_sensor", {"turtlesim/Color", 1344}},
    {"/turtle2/pose", {"turtlesim/Pose", 1344}},
};

void checkCruise(const std::string& file, const std::string& compression) {
  BagReader bag(kDir + file);
  const auto topics = bag.topics();
  REQUIRE(topics.size() == kCruiseTopics.size());
  for (const auto& t : topics) {
    INFO(t.topic);
    const auto it = kCruiseTopics.find(t.topic);
    REQUIRE(it != kCruiseTopics.end());
    CHECK(t.type == it->second.first);
    CHECK(t.message_count == it->second.second);
  }
  CHECK(bag.messageCount() == 8647);
  CHECK(bag.startTime().toSec() == Approx(1396293887.844784).margin(kReadmeTimeTol));
  CHECK(bag.endTime().toSec() == Approx(1396293909.544870).margin(kReadmeTimeTol));
  for (const auto& c : bag.chunks()) CHECK(c.compression == compression);

  // Reading every message: per-topic counts agree with the README too, the
  // times are non-decreasing and inside the time range.
  auto stream = bag.messages();
  CHECK(stream.size() == 8647);
  std::map<std::string, std::uint64_t> counted;
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> read_times;  // first, last
  BagMessage m;
  std::uint64_t last = 0;
  while (stream.next(m)) {
    ++counted[m.connection->topic];
    CHECK(m.time.toNsec() >= last);
    last = m.time.toNsec();
    read_times.try_emplace(m.connection->topic, last, last).first->second.second = last;
  }
  for (const auto& [topic, expected] : kCruiseTopics) CHECK(counted[topic] == expected.second);
  CHECK(last == bag.endTime().toNsec());
  // Each topic's time range from the index alone: the first and last of its
  // messages as read in time order.
  const auto ranges = bag.topicTimeRanges();
  CHECK(ranges.size() == kCruiseTopics.size());
  for (const auto& [topic, range] : ranges) {
    INFO(topic);
    CHECK(range.start.toNsec() == read_times.at(topic).first);
    CHECK(range.end.toNsec() == read_times.at(topic).second);
  }
}

}  // namespace

TEST_CASE("cruise_example.bag, uncompressed: README counts and time range", "[bag][real]") {
  checkCruise("cruise_example.bag", "none");
}

TEST_CASE("cruise_example-bz2.bag: README counts and time range", "[bag][real]") {
  checkCruise("cruise_example-bz2.bag", "bz2");
}

TEST_CASE("cruise_example-lz4.bag: README counts and time range", "[bag][real]") {
  checkCruise("cruise_example-lz4.bag", "lz4");
}

TEST_CASE("The three compressions of cruise_example hold identical message bytes (lz4 also without checksum)", "[bag][real]") {
  BagReader plain(kDir + "cruise_example.bag");
  BagReader bz2(kDir + "cruise_example-bz2.bag");
  BagReader lz4(kDir + "cruise_example-lz4.bag");
  balins::bag::BagReaderOptions unchecked_options;
  unchecked_options.verify_lz4_checksum = false;
  BagReader unchecked(kDir + "cruise_example-lz4.bag", unchecked_options);
  // One topic with a single connection in all three (the uncompressed file
  // splits /rosout over several connections, which changes tie order).
  for (const char* topic : {"/turtle1/pose", "/tf"}) {
    auto a = plain.messages({topic});
    auto b = bz2.messages({topic});
    auto c = lz4.messages({topic});
    auto d = unchecked.messages({topic});
    BagMessage ma, mb, mc, md;
    std::size_t n = 0;
    while (a.next(ma)) {
      REQUIRE(b.next(mb));
      REQUIRE(c.next(mc));
      REQUIRE(d.next(md));
      REQUIRE(std::string(reinterpret_cast<const char*>(ma.data), ma.size) ==
              std::string(reinterpret_cast<const char*>(md.data), md.size));
      REQUIRE(ma.time == mb.time);
      REQUIRE(ma.time == mc.time);
      REQUIRE(std::string(reinterpret_cast<const char*>(ma.data), ma.size) ==
              std::string(reinterpret_cast<const char*>(mb.data), mb.size));
      REQUIRE(std::string(reinterpret_cast<const char*>(ma.data), ma.size) ==
              std::string(reinterpret_cast<const char*>(mc.data), mc.size));
      ++n;
    }
    CHECK_FALSE(b.next(mb));
    CHECK_FALSE(c.next(mc));
    CHECK(n == kCruiseTopics.at(topic).second);
  }
}

TEST_CASE("Unsorted chunks: messages come in time order '1', '2', '3'", "[bag][real]") {
  BagReader bag(kDir + "cruise_example-unsorted-chunks.bag");
  REQUIRE(bag.chunks().size() == 3);
  auto stream = bag.messages({"foo"});
  std::vector<std::string> data;
  std::vector<double> times;
  BagMessage m;
  while (stream.next(m)) {
    CHECK(m.connection->type == "std_msgs/String");
    // std_msgs/String: uint32 length + bytes.
    REQUIRE(m.size >= 4);
    std::uint32_t n;
    std::memcpy(&n, m.data, 4);
    REQUIRE(n == m.size - 4);
    data.emplace_back(reinterpret_cast<const char*>(m.data) + 4, n);
    times.push_back(m.time.toSec());
  }
  CHECK(data == std::vector<std::string>{"1", "2", "3"});
  CHECK(times == std::vector<double>{1.0, 2.0, 3.0});
  // The range is the earliest and latest time, not the first and last chunk's.
  const auto ranges = bag.topicTimeRanges();
  REQUIRE(ranges.count("foo") == 1);
  CHECK(ranges.at("foo").start.toNsec() == 1000000000ull);
  CHECK(ranges.at("foo").end.toNsec() == 3000000000ull);
}

TEST_CASE("A bag with no messages opens, lists nothing and iterates nothing", "[bag][real]") {
  BagReader bag(kDir + "cruise_no-messages.bag");
  CHECK(bag.topics().empty());
  CHECK(bag.messageCount() == 0);
  CHECK(bag.startTime().toNsec() == 0);
  CHECK(bag.topicTimeRanges().empty());
  auto stream = bag.messages();
  BagMessage m;
  CHECK_FALSE(stream.next(m));
  CHECK_THROWS_WITH(bag.messages({"/imu"}), Catch::Contains("no topic '/imu'"));
}

TEST_CASE("rl_test1.bag: 11865 Imu messages with increasing times", "[bag][real]") {
  BagReader bag(kDir + "rl_test1.bag");
  std::map<std::string, std::uint64_t> expected = {
      {"/imu/data", 11865}, {"/husky_velocity_controller/odom", 3952}, {"/fix", 989}};
  for (const auto& t : bag.topics()) CHECK(t.message_count == expected.at(t.topic));
  CHECK(bag.startTime().toSec() == Approx(1432235498.025043).margin(kReadmeTimeTol));
  CHECK(bag.endTime().toSec() == Approx(1432235893.332159).margin(kReadmeTimeTol));
  auto stream = bag.messages({"/imu/data"});
  BagMessage m;
  std::size_t n = 0;
  std::uint64_t last = 0;
  while (stream.next(m)) {
    CHECK(m.connection->type == "sensor_msgs/Imu");
    if (n > 0) CHECK(m.time.toNsec() > last);
    last = m.time.toNsec();
    ++n;
  }
  CHECK(n == 11865);
}
