// `balins run` on ROS1 bags in the layouts common drivers publish, each with
// nothing but a sensor setup file (SLOW: one simulated sequence, written as
// seven bags by python3-rosbag, tests/tools/write_setup_bags.py, and ten
// estimator runs, about 17 s in Release).
//
// Every bag carries the same data as the dataset folder it was written from
// (the simulated quick_campus, first 10 s: 3 s still, then 1.5 m/s); the
// setup is the preset of configs/sensors for its layout plus the rig's
// extrinsic guess and noise from the dataset's sensors.yaml.
#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "core/config/sensor_setup.h"
#include "tests/tools/child_process.h"
#include "tests/tools/documented_result_folder.h"
#include "tools/dataset/dataset_io.h"
#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"
#include "tools/eval/trajectory_metrics.h"
#include "tools/eval/tum_trajectory.h"

using namespace balins;
using Catch::Contains;

namespace {

const std::string kDir = std::string(BALINS_TEST_TMP_DIR) + "/run_bags";
const std::string kData = kDir + "/quick_campus_10s";

using test::balinsExecutable;
using test::readText;
using test::runShell;

// The simulated sequence, its bags and the dataset run, once per process.
void prepare() {
  static bool done = false;
  if (done) return;
  REQUIRE(runShell("rm -rf '" + kDir + "' && mkdir -p '" + kDir + "/bags'") == 0);
  REQUIRE(runShell(balinsExecutable() + " simulate --config '" + BALINS_SOURCE_DIR +
                   "/configs/sim/quick_campus.yaml' --seed 1 --duration 10 --out '" + kData + "' > '" + kDir +
                   "/simulate.log' 2>&1") == 0);
  const int rc = runShell("/usr/bin/python3 '" + std::string(BALINS_SETUP_BAG_SCRIPT) + "' '" + kData + "' '" + kDir +
                       "/bags' > '" + kDir + "/writer.log' 2>&1");
  if (rc != 0) FAIL("the bag writer failed; python3-rosbag is needed (tools/install_deps.sh); see " << kDir << "/writer.log");
  REQUIRE(runShell(balinsExecutable() + " run '" + kData + "' --out '" + kDir + "/dataset_run' --quiet > /dev/null") == 0);
  done = true;
}

// The preset with the rig's extrinsic guess and noise (what sensors.yaml gives a dataset run).
std::string setupFile(const std::string& layout, const std::string& preset, const std::string& accel_unit = "") {
  config::SensorSetup s = config::loadSensorSetup(std::string(BALINS_SOURCE_DIR) + "/configs/sensors/" + preset + ".yaml");
  const dataset::DatasetSensors rig = dataset::readSensorsYaml(kData + "/sensors.yaml");
  s.has_extrinsic = true;
  s.p_b_r = rig.p_b_r;
  s.q_b_r = rig.q_b_r;
  s.imu.has_noise = true;
  s.imu.noise = rig.imu_noise;
  if (!accel_unit.empty()) s.imu.accel_unit = parseAccelUnit(accel_unit);
  const std::string path = kDir + "/" + layout + (accel_unit.empty() ? "" : "_wrong_unit") + ".yaml";
  eval::writeTextFile(path, config::sensorSetupToYaml(s));
  return path;
}

// Runs a bag with only --sensors; returns the exit code, stderr in *err.
int runBag(const std::string& layout, const std::string& setup, const std::string& out, std::string* err) {
  const std::string log = out + ".stderr";
  const int rc = runShell(balinsExecutable() + " run '" + kDir + "/bags/" + layout + ".bag' --sensors '" + setup +
                          "' --out '" + out + "' --quiet > /dev/null 2> '" + log + "'");
  *err = readText(log);
  return rc;
}

// Unaligned ATE: both world frames start at the initial still pose, and an
// SE(3) fit of a 4 m path would itself move the estimate by centimetres.
double unalignedAte(const std::string& result_dir) {
  eval::EvaluationOptions o;
  o.alignment = eval::AlignmentMode::kNone;
  return eval::evaluateTrajectory(eval::readTumTrajectory(kData + "/groundtruth.txt"),
                                  eval::readTumTrajectory(result_dir + "/trajectory_realtime.txt"), o)
      .ate_m.rmse;
}

}  // namespace

// One test case (one process under ctest): the bags are written once.
TEST_CASE("run bags: driver layouts, no time field, wrong units, input detection", "[run][slow]") {
  prepare();
  SECTION("every driver layout with only a sensor setup, as accurate as the dataset run") {
    const double dataset_ate = unalignedAte(kDir + "/dataset_run");
    // With per-point times the bag holds the dataset's numbers up to rounding
    // (times < 1 us, the accelerometer in g 1 ulp), which moves nothing a
    // millimetre can see (measured: the same ATE to 0.1 mm). A layout read
    // without its times costs 42 mm on this sequence (the no_time bag below),
    // a time off by a sweep more: 1 mm tells a right decoding from any wrong one.
    const double same_as_dataset = 1e-3;
    const std::map<std::string, std::string> layouts = {
        {"livox1_custom", "livox_ros_driver_custom_msg"}, {"livox2_custom", "livox_ros_driver2_custom_msg"},
        {"livox2_pc2", "livox_ros_driver2_pointcloud2"},  {"ouster", "ouster"},
        {"velodyne", "velodyne"},                         {"hesai", "hesai"}};
    for (const auto& [layout, preset] : layouts) {
      INFO(layout << " (preset " << preset << ")");
      const std::string out = kDir + "/run_" + layout;
      std::string err;
      REQUIRE(runBag(layout, setupFile(layout, preset), out, &err) == 0);
      const double ate = unalignedAte(out);
      INFO("ATE " << ate << " m, dataset run " << dataset_ate << " m; stderr: " << err);
      CHECK(std::abs(ate - dataset_ate) < same_as_dataset);
      CHECK_THAT(readText(out + "/summary.txt"), !Contains("WARNING"));
    }
    // A bag run's folder as docs/result_folder.md describes it, with the
    // resolved sensor setup that only bag runs write (and no metrics: a bag
    // has no ground truth).
    test::checkDocumentedResultFolder(kDir + "/run_velodyne", kData + "/groundtruth.txt",
                                      {"metrics.json", "metrics_keyframes.json"});
    CHECK(config::loadSensorSetup(kDir + "/run_velodyne/sensor_setup.yaml").lidar.topic == "/velodyne_points");
  }
  SECTION("a cloud without per-point time runs without deskew and says so") {
    const std::string out = kDir + "/run_no_time";
    std::string err;
    REQUIRE(runBag("no_time", setupFile("no_time", "livox_ros_driver_pointcloud2"), out, &err) == 0);
    CHECK_THAT(readText(out + "/summary.txt"), Contains("WARNING") && Contains("no per-point time"));
    // A point placed at mid-sweep is at most v T / 2 = 1.5 m/s x 0.05 s =
    // 75 mm from where it was measured; the trajectory cannot be worse by more.
    const double ate = unalignedAte(out), dataset_ate = unalignedAte(kDir + "/dataset_run");
    INFO("ATE " << ate << " m, dataset run " << dataset_ate << " m");
    CHECK(ate < dataset_ate + 0.075);
    CHECK(std::abs(ate - dataset_ate) > 1e-3);  // the times of the other layouts mattered
  }
  SECTION("a wrong accelerometer unit stops within the still period, naming the unit") {
    struct Case {
      const char* layout;
      const char* preset;
      const char* declared;
      const char* looks_like;
    };
    for (const Case& k : {Case{"livox1_custom", "livox_ros_driver_custom_msg", "m/s^2", "looks like data in g"},
                          Case{"ouster", "ouster", "g", "looks like data in m/s^2"}}) {
      INFO(k.layout << " declared " << k.declared);
      std::string err;
      CHECK(runBag(k.layout, setupFile(k.layout, k.preset, k.declared), kDir + "/run_unit", &err) != 0);
      CHECK_THAT(err, Contains(k.looks_like) && Contains(std::string("declared ") + k.declared));
      // The check fires on a still window: it ends inside the 3 s still start.
      std::smatch m;
      REQUIRE(std::regex_search(err, m, std::regex("t = ([0-9.]+) \\.\\. ([0-9.]+) s")));
      CHECK(std::stod(m[2]) <= 3.0);
      CHECK_THAT(err, !Contains("initialization never finished"));
    }
  }
  SECTION("metrics of a 4 m run: RPE null, ARE aligned and unaligned with the fit's rotation in summary.txt") {
    const eval::JsonValue metrics = eval::JsonValue::parseFile(kDir + "/dataset_run/metrics.json");
    const eval::JsonValue& rpe = metrics.at("rpe_translation_pct", "metrics.json");
    CHECK(rpe.at("count", "rpe").asNumber("count") == 0);
    CHECK(rpe.at("rmse", "rpe").isNull());
    CHECK(rpe.at("mean", "rpe").isNull());
    const double fit_rotation = metrics.at("alignment_rotation_deg", "metrics.json").asNumber("alignment_rotation_deg");
    const double unaligned = metrics.at("are_unaligned_deg", "metrics.json").at("rmse", "are").asNumber("rmse");
    const std::string summary = readText(kDir + "/dataset_run/summary.txt");
    CHECK_THAT(summary, Contains("SE(3)-aligned RMSE"));
    std::smatch m;
    REQUIRE(std::regex_search(summary, m, std::regex("real-time ARE ([0-9.]+) deg .*rotates the estimate by ([0-9.]+) deg")));
    CHECK(std::stod(m[1]) == Approx(unaligned).margin(1e-4));  // printed with 4 decimals
    CHECK(std::stod(m[2]) == Approx(fit_rotation).margin(1e-4));
  }
  SECTION("inputs detected by content; flags a dataset folder cannot honour are refused") {
    const std::string out = kDir + "/run_input";
    const auto fails = [&](const std::string& args, const std::string& message) {
      const int rc = runShell(balinsExecutable() + " run " + args + " --out '" + out + "' --quiet > /dev/null 2> '" +
                              out + ".err'");
      const std::string err = readText(out + ".err");
      INFO(args << ": " << err);
      CHECK(rc != 0);
      CHECK_THAT(err, Contains(message));
    };
    REQUIRE(runShell("mkdir -p '" + kDir + "/ros2' && touch '" + kDir + "/ros2/metadata.yaml'") == 0);
    fails("'" + kDir + "/ros2'", "a ROS2 bag folder");
    REQUIRE(runShell("printf '\\211MCAP0\\r\\n' > '" + kDir + "/x.mcap'") == 0);
    fails("'" + kDir + "/x.mcap'", "an MCAP file");
    fails("'" + kData + "' --accel-unit g", "--accel-unit g disagrees with the dataset");
    fails("'" + kData + "' --sensors '" + BALINS_SOURCE_DIR + "/configs/sensors/ouster.yaml'", "is for bags");
    // A bag named in capitals is still a bag; a preset alone warns about the defaults it leaves.
    REQUIRE(runShell("cp '" + kDir + "/bags/velodyne.bag' '" + kDir + "/VELODYNE.BAG'") == 0);
    REQUIRE(runShell(balinsExecutable() + " run '" + kDir + "/VELODYNE.BAG' --sensors '" + BALINS_SOURCE_DIR +
                  "/configs/sensors/velodyne.yaml' --out '" + out + "' --quiet > /dev/null") == 0);
    const std::string summary = readText(out + "/summary.txt");
    CHECK_THAT(summary, Contains("WARNING          the extrinsic guess is the default"));
    CHECK_THAT(summary, Contains("WARNING          the IMU noise is the default"));
  }
}
