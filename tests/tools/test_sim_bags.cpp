// Simulated sequences written as bags by `balins simulate --bag`:
// - read by Debian's python3-rosbag (tests/tools/check_sim_bag.py: types,
//   md5 sums against genpy and the installed messages, counts, every value
//   of the first, a middle and the last IMU and LiDAR message against the
//   dataset folder), and `balins bag info` against what python3-rosbag counts;
// - run by `balins run` with nothing but the sensor setup written beside
//   them, against the run of the dataset folder the bag was written from:
//   the same trajectory up to what the bag format rounds, and the ATE bound
//   of a correct run.
// The sequences: quick_campus (20 s: 3 s still, then up to 1.5 m/s; Mid-70
// CustomMsg, lz4 chunks) and tests/data/rosbag/sim_campus_spinning.yaml
// (7.5 s on an epoch clock, 16 rings at 4 deg azimuth steps: 1440 rays a
// sweep) in the Velodyne layout (uncompressed) and in the Ouster layout
// (bz2), each from its own folder. One test case, so that they are
// simulated once.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include "tests/tools/run_result_files.h"
#include "tools/eval/json_value.h"
#include "tools/eval/trajectory_metrics.h"
#include "tools/eval/tum_trajectory.h"

using namespace balins;
using Catch::Contains;

namespace {

struct SimBag {
  std::string name;    // folder and bag name under simBagDir()
  std::string layout;  // check_sim_bag.py's: livox, velodyne, ouster
  std::string dataset() const;
  std::string bag() const;
  std::string setup() const;  // the setup written beside the bag
};

std::string simBagDir() { return std::string(BALINS_TEST_TMP_DIR) + "/sim_bags"; }
std::string SimBag::dataset() const { return simBagDir() + "/" + name; }
std::string SimBag::bag() const { return simBagDir() + "/" + name + ".bag"; }
std::string SimBag::setup() const { return simBagDir() + "/" + name + ".sensors.yaml"; }

int runShell(const std::string& command) { return std::system(command.c_str()); }
std::string balinsExecutable() { return std::string("'") + BALINS_EXECUTABLE + "'"; }

const std::vector<SimBag>& simBags() {
  static const std::vector<SimBag> bags = {
      {"livox", "livox"}, {"spinning_velodyne", "velodyne"}, {"spinning_ouster", "ouster"}};
  return bags;
}

// Simulates the three sequences and their bags (about 2 s in Release), once per process.
void prepareSimBags() {
  static bool done = false;
  if (done) return;
  const std::string dir = simBagDir();
  REQUIRE(runShell("rm -rf '" + dir + "' && mkdir -p '" + dir + "'") == 0);
  const std::string source = BALINS_SOURCE_DIR;
  const auto simulate = [&](const SimBag& b, const std::string& config, const std::string& args) {
    INFO(b.name << ": see " << dir << "/" << b.name << ".log");
    REQUIRE(runShell(balinsExecutable() + " simulate --config '" + source + "/" + config + "' --seed 1 --out '" +
                     b.dataset() + "' --bag '" + b.bag() + "' " + args + " --quiet > '" + dir + "/" + b.name +
                     ".log' 2>&1") == 0);
  };
  simulate(simBags()[0], "configs/sim/quick_campus.yaml", "--bag-compression lz4");
  simulate(simBags()[1], "tests/data/rosbag/sim_campus_spinning.yaml", "--bag-layout velodyne");
  simulate(simBags()[2], "tests/data/rosbag/sim_campus_spinning.yaml", "--bag-layout ouster --bag-compression bz2");
  done = true;
}

// "S.NNNNNNNNN" (balins bag info's exact time) or "N" (python's ns) in nanoseconds.
std::uint64_t nanoseconds(const std::string& text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string::npos) return std::stoull(text);
  return std::stoull(text.substr(0, dot)) * 1000000000ull + std::stoull(text.substr(dot + 1));
}

// What the bag rounds: every point time to a nanosecond (ROS time,
// offset_time, Ouster's t: <= 0.5 ns each for the stamp and the offset) or
// to float32 seconds (Velodyne's time: <= 3.7 ns at 0.1 s); positions are
// the PLY's float32 values, unchanged, and the IMU numbers are imu.csv's.
// A keyframe's time is its frame's last point's time, so it moves by that much.
constexpr double kKeyframeTimeTolerance = 5e-9;  // s
// An IMU stamp goes through whole nanoseconds and back to a double: 1 ulp
// of its time (0.24 us on the epoch clock of the spinning sequence), plus
// the nanosecond.
double imuTimeTolerance(double t) { return 1e-9 + 2.0 * (std::nextafter(t, 1e300) - t); }
// A point time off by 4 ns moves the point by v dt + w r dt < 0.5 um (1.5
// m/s, 1 rad/s at 100 m); the solver's stopping rule and the marginalization
// make of that (measured) 0.016 um on the Livox sequence, 0.1 um in the
// Ouster layout, and nothing in the Velodyne layout: there the bag's
// nanoseconds round to the same doubles, whose ulp on the epoch clock is
// 0.24 us, and the two runs agree to the last digit. quick_campus cut to
// 10 s showed 3.6 um. 0.1 mm keeps a margin over that and is 400x below
// the 42 mm a misread time field costs (test_run_bags' no_time bag): equal
// at this level, the two runs read the same data.
constexpr double kPositionTolerance = 1e-4;  // m
constexpr double kRotationTolerance = 1e-6;  // rad: 0.1 mm over 100 m

// The bounds of a correct run (SE(3)-aligned real-time ATE against the
// simulator's ground truth, extrinsic and t_d estimated online):
// - quick_campus (20 s): tests/core/test_estimator_e2e.cpp's bound for this
//   sequence, 3 cm random at 3 sigma + 5 cm from the map's voxel centroids
//   on curved surfaces (measured here: 26 mm);
// - the spinning sequence: examples/replay_bag's bound on the same data,
//   20 mm, which a run without per-point times (60-76 mm there) exceeds
//   (measured here: 4.7 mm in both layouts).
constexpr double kLivoxAteBound = 0.08;     // m
constexpr double kSpinningAteBound = 0.02;  // m

std::string runDir(const SimBag& b, const char* input) {
  return simBagDir() + "/run_" + b.name + "_" + input;
}

// Runs the estimator on the folder, and on the bag with its setup only,
// with the options of the simulated suite.
void runBoth(const SimBag& b) {
  const std::string quiet = " --config '" + std::string(BALINS_SOURCE_DIR) + "/configs/sim_run.yaml' --quiet > /dev/null 2> '";
  REQUIRE(runShell(balinsExecutable() + " run '" + b.dataset() + "' --out '" + runDir(b, "dataset") + "'" +
                         quiet + runDir(b, "dataset") + ".err'") == 0);
  const int rc = runShell(balinsExecutable() + " run '" + b.bag() + "' --sensors '" + b.setup() +
                                "' --out '" + runDir(b, "bag") + "'" + quiet + runDir(b, "bag") + ".err'");
  INFO(test::readText(runDir(b, "bag") + ".err"));
  REQUIRE(rc == 0);
}

void compareTrajectories(const std::string& file, bool keyframes, const SimBag& b) {
  const eval::Trajectory a = eval::readTumTrajectory(runDir(b, "dataset") + "/" + file);
  const eval::Trajectory c = eval::readTumTrajectory(runDir(b, "bag") + "/" + file);
  INFO(file);
  REQUIRE(a.size() == c.size());
  double dt = 0.0, dp = 0.0, dq = 0.0;
  bool times_ok = true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double tol = keyframes ? kKeyframeTimeTolerance : imuTimeTolerance(a[i].t);
    times_ok = times_ok && std::abs(a[i].t - c[i].t) <= tol;
    dt = std::max(dt, std::abs(a[i].t - c[i].t));
    dp = std::max(dp, (a[i].p_w_b - c[i].p_w_b).norm());
    dq = std::max(dq, a[i].q_w_b.angularDistance(c[i].q_w_b));
  }
  INFO(a.size() << " poses; largest differences: t " << dt << " s, p " << dp << " m, q " << dq << " rad");
  CHECK(times_ok);
  CHECK(dp <= kPositionTolerance);
  CHECK(dq <= kRotationTolerance);
}

double alignedAte(const SimBag& b, const char* input) {
  return eval::evaluateTrajectory(eval::readTumTrajectory(b.dataset() + "/groundtruth.txt"),
                                  eval::readTumTrajectory(runDir(b, input) + "/trajectory_realtime.txt"))
      .ate_m.rmse;
}

}  // namespace

TEST_CASE("simulate --bag: python3-rosbag reads the bags, balins run on them gives the folder's trajectory",
          "[sim][bag]") {
  prepareSimBags();
  SECTION("python3-rosbag reads every bag the simulator writes, and bag info agrees with it") {
    for (const SimBag& b : simBags()) {
      INFO(b.name);
      const std::string json = simBagDir() + "/" + b.name + ".rosbag.json";
      const std::string err = simBagDir() + "/" + b.name + ".rosbag.err";
      const int rc = runShell("/usr/bin/python3 '" + std::string(BALINS_CHECK_SIM_BAG_SCRIPT) + "' '" + b.dataset() +
                                    "' '" + b.bag() + "' " + b.layout + " > '" + json + "' 2> '" + err + "'");
      INFO("check_sim_bag.py: " << test::readText(err));
      REQUIRE(rc == 0);

      const std::string info_path = simBagDir() + "/" + b.name + ".info";
      REQUIRE(runShell(balinsExecutable() + " bag info '" + b.bag() + "' > '" + info_path + "'") == 0);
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
  SECTION("balins run on each bag with its setup only: the folder's trajectory, within the ATE bound") {
    for (const SimBag& b : simBags()) {
      INFO(b.name << " (" << b.layout << ")");
      runBoth(b);
      CHECK_THAT(test::readText(runDir(b, "bag") + "/summary.txt"), !Contains("WARNING"));
      compareTrajectories("trajectory_keyframes.txt", true, b);
      compareTrajectories("trajectory_realtime.txt", false, b);
      const double ate = alignedAte(b, "bag");
      INFO("ATE: bag run " << ate << " m, dataset run " << alignedAte(b, "dataset") << " m");
      CHECK(ate < (b.layout == "livox" ? kLivoxAteBound : kSpinningAteBound));
    }
  }
}
