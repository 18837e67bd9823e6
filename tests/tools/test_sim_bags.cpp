// Bags written by `balins simulate --bag`, every LiDAR layout (Livox
// CustomMsg, Velodyne and Ouster PointCloud2) with every chunk compression
// (none, bz2, lz4), read by Debian's python3-rosbag
// (tests/tools/check_sim_bag.py: types, md5 sums against genpy and the
// installed messages, the chunks' compression, counts, every value of the
// first, a middle and the last IMU and LiDAR message against the dataset
// folder), and `balins bag info` against what python3-rosbag reads: counts,
// types, compression and each topic's first and last record time, to the
// nanosecond. The sequences: sim_bags.h's short ones (5.5 s; about 2 s in
// Release, 9 s under ASan).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <regex>
#include <string>

#include "tests/tools/run_result_files.h"
#include "tests/tools/sim_bags.h"
#include "tools/eval/json_value.h"

using namespace balins;
using test::runShell;

namespace {

// "S.NNNNNNNNN" (balins bag info's exact time) or "N" (python's ns) in nanoseconds.
std::uint64_t nanoseconds(const std::string& text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string::npos) return std::stoull(text);
  return std::stoull(text.substr(0, dot)) * 1000000000ull + std::stoull(text.substr(dot + 1));
}

// `balins bag info` on b against python3-rosbag's topics of the same bag.
// Both print the record times of the index as stored (whole nanoseconds),
// so the times must agree exactly.
void checkBagInfo(const test::SimBag& b, const eval::JsonValue& topics) {
  const std::string info_path = b.dir + "/" + b.name + ".info";
  REQUIRE(runShell(test::balinsExecutable() + " bag info '" + b.bag() + "' > '" + info_path + "'") == 0);
  const std::string info = test::readText(info_path);
  INFO(info);
  std::uint64_t first = UINT64_MAX, last = 0, total = 0;
  REQUIRE(topics.keys().size() == 2);
  for (const std::string& topic : topics.keys()) {
    INFO(topic);
    const eval::JsonValue& t = topics.at(topic, b.bag());
    const std::uint64_t count = static_cast<std::uint64_t>(t.at("count", topic).asNumber("count"));
    const std::string type = t.at("type", topic).asString("type");
    const std::uint64_t topic_first = nanoseconds(t.at("first_ns", topic).asString("first_ns"));
    const std::uint64_t topic_last = nanoseconds(t.at("last_ns", topic).asString("last_ns"));
    first = std::min(first, topic_first);
    last = std::max(last, topic_last);
    total += count;
    std::smatch m;
    REQUIRE(std::regex_search(info, m, std::regex("\n[a-z: ]*" + topic + " +([0-9]+) msgs : ([^ \n]+)")));
    CHECK(std::stoull(m[1]) == count);
    CHECK(m[2] == type);
    REQUIRE(std::regex_search(
        info, m, std::regex("\n[a-z: ]*" + topic + " +([0-9]+\\.[0-9]{9}) - ([0-9]+\\.[0-9]{9}) \\(")));
    CHECK(nanoseconds(m[1]) == topic_first);
    CHECK(nanoseconds(m[2]) == topic_last);
  }
  std::smatch m;
  REQUIRE(std::regex_search(info, m, std::regex("messages: +([0-9]+)")));
  CHECK(std::stoull(m[1]) == total);
  REQUIRE(std::regex_search(info, m, std::regex("start: .*\\(([0-9]+\\.[0-9]{9})\\)")));
  CHECK(nanoseconds(m[1]) == first);
  REQUIRE(std::regex_search(info, m, std::regex("end: .*\\(([0-9]+\\.[0-9]{9})\\)")));
  CHECK(nanoseconds(m[1]) == last);
  // One compression for all chunks, and more than one chunk (the index
  // across chunks is read).
  REQUIRE(std::regex_search(info, m, std::regex("compression: +([a-z0-9]+) \\[([0-9]+)/([0-9]+) chunks")));
  CHECK(m[1] == b.compression);
  CHECK(m[2] == m[3]);
  CHECK(std::stoull(m[3]) >= 2);
  CHECK_THAT(info, Catch::Contains("index read from the bag's index section"));
}

}  // namespace

TEST_CASE("simulate --bag: python3-rosbag reads every bag the simulator writes, and bag info agrees with it",
          "[sim][bag][python]") {
  const std::vector<test::SimBag> bags = test::prepareAllLayoutBags("sim_bags_python");
  REQUIRE(bags.size() == 9);
  // One python call for all bags: its imports cost a third of a second each time.
  const std::string dir = bags.front().dir;
  std::string args;
  for (const test::SimBag& b : bags) args += " '" + b.dataset() + "' '" + b.bag() + "' " + b.layout + " " + b.compression;
  const int rc = runShell("/usr/bin/python3 '" + std::string(BALINS_CHECK_SIM_BAG_SCRIPT) + "'" + args + " > '" +
                          dir + "/rosbag.json' 2> '" + dir + "/rosbag.err'");
  INFO("check_sim_bag.py: " << test::readText(dir + "/rosbag.err"));
  REQUIRE(rc == 0);
  const eval::JsonValue read = eval::JsonValue::parse(test::readText(dir + "/rosbag.json"), "rosbag.json");
  CHECK(read.keys().size() == bags.size());
  for (const test::SimBag& b : bags) {
    INFO(b.name);
    checkBagInfo(b, read.at(b.bag(), "rosbag.json"));
  }
}

TEST_CASE("simulate --bag: wrong bag options are refused before anything is simulated", "[sim][bag]") {
  const std::string dir = test::freshSimBagDir("sim_bags_options");
  const std::string livox = std::string(BALINS_SOURCE_DIR) + "/tests/tools/sim_bag_short_livox.yaml";
  const std::string spinning = std::string(BALINS_SOURCE_DIR) + "/tests/tools/sim_bag_short_spinning.yaml";
  const auto refused = [&](const std::string& config, const std::string& options, const std::string& message) {
    const std::string out = dir + "/out", err = dir + "/err.txt";
    const int rc = runShell(test::balinsExecutable() + " simulate --config '" + config + "' --out '" + out + "' " +
                            options + " --quiet > /dev/null 2> '" + err + "'");
    const std::string text = test::readText(err);
    INFO(options << ": " << text);
    CHECK(rc != 0);
    CHECK_THAT(text, Catch::Contains(message));
    CHECK(runShell("test -e '" + out + "'") != 0);  // nothing written
  };
  refused(spinning, "--bag-layout ouster", "--bag-layout and --bag-compression need --bag FILE");
  refused(livox, "--bag '" + dir + "/a.bag' --bag-layout ouster", "--bag-layout is for a spinning LiDAR");
  refused(spinning, "--bag '" + dir + "/a.bag' --bag-layout hesai", "'hesai': velodyne or ouster");
  refused(spinning, "--bag '" + dir + "/a.bag' --bag-compression zip", "--bag-compression must be none, bz2 or lz4");
}
