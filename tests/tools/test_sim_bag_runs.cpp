// `balins run` on the bags `balins simulate --bag` writes, with nothing but
// the sensor setup written beside them, against the run of the dataset
// folder the bag was written from: the same trajectory up to what the bag
// format rounds, and the ATE bound of a correct run. The sequences:
// sim_bags.h, the Livox one at its full 20 s, the spinning one at 12 s (2 s
// still, 10 s driving). SLOW: six estimator runs, about 9 s in Release.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "tests/tools/run_result_files.h"
#include "tests/tools/sim_bags.h"
#include "tools/eval/trajectory_metrics.h"
#include "tools/eval/tum_trajectory.h"

using namespace balins;
using Catch::Contains;
using test::SimBag;
using test::runShell;
using test::balinsExecutable;

namespace {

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
// make of that (measured) 0.016 um on the Livox sequence, 0.12 um in the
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
// - the spinning sequence: 20 mm, the range noise of its simulated LiDAR
//   (an estimate at the level of its measurements; examples/replay_bag's
//   bound on the 7.5 s recording of the same configuration, for the same
//   reason). Measured here at 12 s: 5.3 mm in both layouts; the Velodyne
//   bag with every `time` field 0 (no deskew) 75 mm, so the bound fails a
//   misread time field and leaves a correct run 4x its error.
constexpr double kLivoxAteBound = 0.08;     // m
constexpr double kSpinningAteBound = 0.02;  // m

// s: the spinning sequence as long as a short recording run in CI would be
// (10-20 s), its still start kept (2 s) and the rest driving.
constexpr double kSpinningDuration = 12.0;

std::string runDir(const SimBag& b, const char* input) {
  return b.dir + "/run_" + b.name + "_" + input;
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

TEST_CASE("simulated bags through balins run: the dataset folder's trajectory, within the ATE bound",
          "[sim][bag][run]") {
  const std::vector<SimBag> bags = test::prepareSimBags("sim_bags_runs", 20.0, kSpinningDuration);
  for (const SimBag& b : bags) {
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
