// Bags written by `balins simulate --bag` read by Debian's python3-rosbag
// (tests/tools/check_sim_bag.py: types, md5 sums against genpy and the
// installed messages, counts, every value of the first, a middle and the
// last IMU and LiDAR message against the dataset folder), and `balins bag
// info` against what python3-rosbag counts. The sequences: sim_bags.h, the
// Livox one cut to 10 s (about 3 s in Release, 11 s under ASan).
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

}  // namespace

TEST_CASE("simulate --bag: python3-rosbag reads every bag the simulator writes, and bag info agrees with it",
          "[sim][bag][python]") {
  const std::vector<test::SimBag> bags = test::prepareSimBags("sim_bags_python", 10.0);
  for (const test::SimBag& b : bags) {
    INFO(b.name);
    const std::string json = b.dir + "/" + b.name + ".rosbag.json";
    const std::string err = b.dir + "/" + b.name + ".rosbag.err";
    const int rc = runShell("/usr/bin/python3 '" + std::string(BALINS_CHECK_SIM_BAG_SCRIPT) + "' '" + b.dataset() +
                                  "' '" + b.bag() + "' " + b.layout + " > '" + json + "' 2> '" + err + "'");
    INFO("check_sim_bag.py: " << test::readText(err));
    REQUIRE(rc == 0);

    const std::string info_path = b.dir + "/" + b.name + ".info";
    REQUIRE(runShell(test::balinsExecutable() + " bag info '" + b.bag() + "' > '" + info_path + "'") == 0);
    const std::string info = test::readText(info_path);
    INFO(info);
    const eval::JsonValue topics = eval::JsonValue::parse(test::readText(json), json);
    std::uint64_t first = UINT64_MAX, last = 0, total = 0;
    REQUIRE(topics.keys().size() == 2);
    for (const std::string& topic : topics.keys()) {
      const eval::JsonValue& t = topics.at(topic, json);
      const std::uint64_t count = static_cast<std::uint64_t>(t.at("count", topic).asNumber("count"));
      const std::string type = t.at("type", topic).asString("type");
      first = std::min(first, nanoseconds(t.at("first_ns", topic).asString("first_ns")));
      last = std::max(last, nanoseconds(t.at("last_ns", topic).asString("last_ns")));
      total += count;
      std::smatch m;
      REQUIRE(std::regex_search(info, m, std::regex("\n[a-z: ]*" + topic + " +([0-9]+) msgs : ([^ \n]+)")));
      CHECK(std::stoull(m[1]) == count);
      CHECK(m[2] == type);
    }
    std::smatch m;
    REQUIRE(std::regex_search(info, m, std::regex("messages: +([0-9]+)")));
    CHECK(std::stoull(m[1]) == total);
    REQUIRE(std::regex_search(info, m, std::regex("start: .*\\(([0-9]+\\.[0-9]{9})\\)")));
    const std::uint64_t info_first = nanoseconds(m[1]);
    REQUIRE(std::regex_search(info, m, std::regex("end: .*\\(([0-9]+\\.[0-9]{9})\\)")));
    const std::uint64_t info_last = nanoseconds(m[1]);
    CHECK(info_first == first);
    CHECK(info_last == last);
    CHECK_THAT(info, Catch::Contains("index read from the bag's index section"));
  }
}
