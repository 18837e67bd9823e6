// Short end-to-end smoke test (not SLOW, runs under the sanitizers): 10 s of
// the quick simulated sequence (3 s still, 6 s moving, 1 s still).
#include <catch2/catch.hpp>

#include "tests/core/dataset_run.h"

namespace balins {

TEST_CASE("estimator smoke: 10 s of quick_campus initializes, makes keyframes, no NaN", "[core][e2e]") {
  const std::string dir = test::simulateSequence("quick_campus", 10.0, std::string(BALINS_TEST_TMP_DIR) + "/smoke10");
  const dataset::Dataset ds = dataset::Dataset::open(dir);
  const test::DatasetRun run = test::runDataset(ds, [](EstimatorOptions&) {});
  REQUIRE(run.initialized);
  // 6 s of motion, a keyframe at least every 0.475 s: at least 10 keyframes.
  CHECK(run.statistics.keyframes >= 10);
  CHECK(run.statistics.rejected_solves == 0);
  CHECK(test::allFinite(run.realtime));
  CHECK(test::allFinite(run.keyframes));
  CHECK(run.keyframes.size() == static_cast<std::size_t>(run.statistics.keyframes));
  // Loose accuracy sanity (the bounded test is test_estimator_e2e): 5 s of
  // IMU-only dead reckoning with the ADIS16465 would already stay within a
  // few cm, so 0.2 m / 2 deg only catches a broken pipeline (wrong frame,
  // sign or time base gives metres).
  // No alignment: both world frames are defined at the initial still pose
  // (origin, gravity, yaw of the initial heading), and an SE(3) fit of a
  // short, nearly straight path would itself rotate the estimate by degrees.
  eval::EvaluationOptions eo;
  eo.alignment = eval::AlignmentMode::kNone;
  const eval::EvaluationResult r = eval::evaluateTrajectory(ds.groundTruth(), run.realtime, eo);
  INFO("ATE " << r.ate_m.rmse << " m, ARE " << r.are_deg.rmse << " deg (unaligned)");
  CHECK(r.ate_m.rmse < 0.2);
  CHECK(r.are_deg.rmse < 1.0);

  SECTION("with a timing callback each keyframe's timing goes to it, none is kept") {
    EstimatorOptions o;
    dataset::applySensors(ds.sensors(), &o);
    Estimator e(o);
    std::vector<KeyframeTiming> sent;
    e.setKeyframeTimingCallback([&](const KeyframeTiming& t) { sent.push_back(t); });
    dataset::feedDataset(ds, e);
    e.finish();
    CHECK(e.keyframeTimings().empty());
    REQUIRE(run.timings.size() == static_cast<std::size_t>(run.statistics.keyframes));
    REQUIRE(sent.size() == run.timings.size());
    for (std::size_t k = 0; k < sent.size(); ++k) {
      CHECK(sent[k].keyframe == run.timings[k].keyframe);
      CHECK(sent[k].first_iterations == run.timings[k].first_iterations);
    }
  }
}

}  // namespace balins
