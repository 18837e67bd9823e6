// ATE / ARE / RPE / end-to-end on small trajectories whose expected values
// are computed by hand in the comments (not with the code under test).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "solver/lie.h"
#include "tools/eval/metrics_report.h"
#include "tools/eval/trajectory_metrics.h"

using namespace balins::eval;
using Catch::Matchers::Contains;

namespace {

constexpr double kDeg = M_PI / 180.0;

StampedPose pose(double t, const Eigen::Vector3d& p,
                 const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  StampedPose s;
  s.t = t;
  s.p_w_b = p;
  s.q_w_b = q;
  return s;
}

Eigen::Quaterniond rotZ(double deg) { return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitZ())); }
Eigen::Quaterniond rotX(double deg) { return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitX())); }

// Ground truth: 4 poses on the x axis, 1 m apart, identity attitude.
Trajectory lineGroundTruth() {
  Trajectory gt;
  for (int k = 0; k < 4; ++k) gt.push_back(pose(k, Eigen::Vector3d(k, 0, 0)));
  return gt;
}

}  // namespace

TEST_CASE("ATE and ARE by hand without alignment", "[eval][metrics]") {
  const Trajectory gt = lineGroundTruth();
  // Position errors d_k = (0,0,0), (0,0.3,0), (0,0,0.4), (0.3,0.4,0):
  //   |d_k| = 0, 0.3, 0.4, 0.5.
  // Attitude errors: Rz(0), Rz(3 deg), Rz(4 deg), Rx(12 deg): angles 0, 3, 4, 12.
  // Timestamps off by 1-4 ms (within the 5 ms default).
  Trajectory est = {pose(0.001, Eigen::Vector3d(0, 0, 0)),
                    pose(1.002, Eigen::Vector3d(1, 0.3, 0), rotZ(3)),
                    pose(1.996, Eigen::Vector3d(2, 0, 0.4), rotZ(4)),
                    pose(3.004, Eigen::Vector3d(3.3, 0.4, 0), rotX(12))};
  EvaluationOptions options;
  options.alignment = AlignmentMode::kNone;
  const EvaluationResult r = evaluateTrajectory(gt, est, options);
  REQUIRE(r.matched_poses == 4);
  CHECK(r.max_matched_dt == Approx(0.004).epsilon(1e-9));
  // ATE: rmse = sqrt((0 + 0.09 + 0.16 + 0.25) / 4) = sqrt(0.125) = 0.35355339;
  // mean = 1.2 / 4 = 0.3; median = (0.3 + 0.4) / 2 = 0.35; min 0, max 0.5;
  // std = sqrt(((0-.3)^2 + 0 + (.1)^2 + (.2)^2) / 4) = sqrt(0.035) = 0.18708287.
  // Tolerance 1e-12: only rounding of sums of 4 numbers < 1.
  CHECK(r.ate_m.rmse == Approx(0.35355339059327373).margin(1e-12));
  CHECK(r.ate_m.mean == Approx(0.3).margin(1e-12));
  CHECK(r.ate_m.median == Approx(0.35).margin(1e-12));
  CHECK(r.ate_m.min == Approx(0.0).margin(1e-12));
  CHECK(r.ate_m.max == Approx(0.5).margin(1e-12));
  CHECK(r.ate_m.std == Approx(0.18708286933869706).margin(1e-12));
  // ARE: rmse = sqrt((0 + 9 + 16 + 144) / 4) = sqrt(42.25) = 6.5 deg;
  // mean = 19 / 4 = 4.75; median = (3 + 4) / 2 = 3.5; max 12.
  // Tolerance 1e-9 deg: the angle goes through quaternion -> Log (~1e-15 rad).
  CHECK(r.are_deg.rmse == Approx(6.5).margin(1e-9));
  CHECK(r.are_deg.mean == Approx(4.75).margin(1e-9));
  CHECK(r.are_deg.median == Approx(3.5).margin(1e-9));
  CHECK(r.are_deg.max == Approx(12.0).margin(1e-9));
  // Per-axis errors for the plots: pose 1 yaw +3 deg, pose 3 roll +12 deg,
  // position error of pose 3 = (0.3, 0.4, 0).
  REQUIRE(r.pose_errors.size() == 4);
  CHECK(r.pose_errors[1].attitude_error_deg(2) == Approx(3.0).margin(1e-9));
  CHECK(r.pose_errors[3].attitude_error_deg(0) == Approx(12.0).margin(1e-9));
  CHECK(r.pose_errors[3].attitude_error_deg(2) == Approx(0.0).margin(1e-9));
  CHECK((r.pose_errors[3].position_error - Eigen::Vector3d(0.3, 0.4, 0)).norm() < 1e-12);
  // End-to-end of the estimate: |(3.3, 0.4, 0) - 0| = sqrt(10.89 + 0.16) = 3.32415403;
  // of the ground truth: 3.
  CHECK(r.end_to_end_m == Approx(3.3241540277189325).margin(1e-12));
  CHECK(r.gt_end_to_end_m == Approx(3.0).margin(1e-12));
}

TEST_CASE("Yaw errors are wrapped across +-180 deg", "[eval][metrics]") {
  // Ground-truth yaw 179 deg, estimated yaw -179 deg: the error is +2 deg,
  // not -358 deg; the rotation angle between them is 2 deg too.
  Trajectory gt, est;
  for (int k = 0; k < 3; ++k) {
    gt.push_back(pose(k, Eigen::Vector3d(k, k * k, 0), rotZ(179)));
    est.push_back(pose(k, Eigen::Vector3d(k, k * k, 0), rotZ(-179)));
  }
  EvaluationOptions options;
  options.alignment = AlignmentMode::kNone;
  const EvaluationResult r = evaluateTrajectory(gt, est, options);
  CHECK(r.pose_errors[0].attitude_error_deg(2) == Approx(2.0).margin(1e-9));
  CHECK(r.are_deg.max == Approx(2.0).margin(1e-9));
}

TEST_CASE("SE(3) alignment removes a rigid offset, Sim(3) a scale", "[eval][metrics]") {
  // A square path in the x-y plane with a height bump (not collinear).
  Trajectory gt;
  const Eigen::Vector3d corners[5] = {{0, 0, 0}, {10, 0, 1}, {10, 10, 0}, {0, 10, 1}, {0, 0, 0.5}};
  for (int k = 0; k < 5; ++k) gt.push_back(pose(k, corners[k], rotZ(10.0 * k)));

  SECTION("constant offset c = (1, 2, 2), |c| = 3") {
    Trajectory est = gt;
    for (auto& p : est) p.p_w_b += Eigen::Vector3d(1, 2, 2);
    EvaluationOptions none;
    none.alignment = AlignmentMode::kNone;
    // Without alignment every error is |c| = sqrt(1 + 4 + 4) = 3.
    CHECK(evaluateTrajectory(gt, est, none).ate_m.rmse == Approx(3.0).margin(1e-12));
    // With SE(3) alignment the offset is removed entirely (rounding only).
    const EvaluationResult r = evaluateTrajectory(gt, est);
    CHECK(r.ate_m.rmse < 1e-12);
    CHECK(r.are_deg.rmse < 1e-9);
    CHECK((r.alignment.t + Eigen::Vector3d(1, 2, 2)).norm() < 1e-12);
  }
  SECTION("estimate at half scale about the origin") {
    Trajectory est = gt;
    for (auto& p : est) p.p_w_b *= 0.5;
    EvaluationOptions sim3;
    sim3.alignment = AlignmentMode::kSim3;
    const EvaluationResult r = evaluateTrajectory(gt, est, sim3);
    CHECK(r.alignment.scale == Approx(2.0).margin(1e-12));
    CHECK(r.ate_m.rmse < 1e-12);
    // SE(3) cannot undo the scale: the best rigid fit leaves an error.
    CHECK(evaluateTrajectory(gt, est).ate_m.rmse > 1.0);
  }
  SECTION("a random rigid motion of the estimate does not change ATE, ARE or RPE") {
    // Alignment makes the metrics independent of the estimate's world frame.
    Trajectory est = gt;
    est[2].p_w_b += Eigen::Vector3d(0.3, -0.2, 0.1);
    est[3].q_w_b = est[3].q_w_b * rotX(2.0);
    const EvaluationResult a = evaluateTrajectory(gt, est);
    const Eigen::Quaterniond q = rotZ(37) * rotX(-20);
    const Eigen::Vector3d t(100, -50, 3);
    for (auto& p : est) {
      p.p_w_b = q * p.p_w_b + t;
      p.q_w_b = q * p.q_w_b;
    }
    const EvaluationResult b = evaluateTrajectory(gt, est);
    CHECK(b.ate_m.rmse == Approx(a.ate_m.rmse).margin(1e-9));
    CHECK(b.are_deg.rmse == Approx(a.are_deg.rmse).margin(1e-7));
  }
}

TEST_CASE("RPE by hand on a straight 200 m line", "[eval][metrics][rpe]") {
  // Ground truth: 201 poses at x = 0, 1, ..., 200 m, so d_k = k.
  // For length L the segment from i ends at the first j with d_j > d_i + L,
  // i.e. j = i + L + 1; it exists for i + L + 1 <= 200.
  //   L = 50:  j = i + 51, i = 0..149 -> 150 segments;
  //   L = 100: j = i + 101, i = 0..99 -> 100 segments;
  //   L = 300: none (the line is only 200 m long).
  Trajectory gt;
  for (int k = 0; k <= 200; ++k) gt.push_back(pose(k, Eigen::Vector3d(k, 0, 0)));
  EvaluationOptions options;
  options.alignment = AlignmentMode::kNone;
  options.rpe_segment_lengths = {50, 100, 300};

  SECTION("1 % scale error") {
    // Estimate x = 1.01 k: the relative translation over a segment of
    // n = j - i poses is 1.01 n against n, an error of 0.01 n:
    //   L = 50:  0.51 m / 50 m  = 1.02 %   (KITTI divides by L, not by d_j - d_i)
    //   L = 100: 1.01 m / 100 m = 1.01 %
    // All segments: (150 * 1.02 + 100 * 1.01) / 250 = 254 / 250 = 1.016 %.
    Trajectory est = gt;
    for (auto& p : est) p.p_w_b *= 1.01;
    const EvaluationResult r = evaluateTrajectory(gt, est, options);
    REQUIRE(r.rpe.size() == 3);
    CHECK(r.rpe[0].translation_pct.count == 150);
    CHECK(r.rpe[1].translation_pct.count == 100);
    CHECK(r.rpe[2].translation_pct.count == 0);
    // Tolerance 1e-10 %: differences of positions ~200 m carry ~1e-13 m rounding.
    CHECK(r.rpe[0].translation_pct.mean == Approx(1.02).margin(1e-10));
    CHECK(r.rpe[0].translation_pct.max == Approx(1.02).margin(1e-10));
    CHECK(r.rpe[1].translation_pct.mean == Approx(1.01).margin(1e-10));
    CHECK(r.rpe[0].rotation_deg_per_100m.max == Approx(0.0).margin(1e-10));
    CHECK(r.rpe_translation_pct.count == 250);
    CHECK(r.rpe_translation_pct.mean == Approx(1.016).margin(1e-10));
  }
  SECTION("roll drift of 0.01 deg per metre about the direction of travel") {
    // R_est,k = Rx(0.01 k deg), positions exact. Rotating about x leaves the
    // relative translation R_i^T (p_j - p_i) = (j - i, 0, 0) unchanged, so the
    // translational error is 0; the rotational error is 0.01 (j - i) deg:
    //   L = 50:  0.51 deg / 50 m * 100  = 1.02 deg/100 m
    //   L = 100: 1.01 deg / 100 m * 100 = 1.01 deg/100 m
    Trajectory est = gt;
    for (int k = 0; k <= 200; ++k) est[k].q_w_b = rotX(0.01 * k);
    const EvaluationResult r = evaluateTrajectory(gt, est, options);
    CHECK(r.rpe[0].rotation_deg_per_100m.mean == Approx(1.02).margin(1e-8));
    CHECK(r.rpe[1].rotation_deg_per_100m.mean == Approx(1.01).margin(1e-8));
    CHECK(r.rpe[0].translation_pct.max == Approx(0.0).margin(1e-10));
    // ARE grows linearly: angles 0.01 k deg, rmse = 0.01 sqrt(sum k^2 / 201)
    // = 0.01 sqrt(200 * 201 * 401 / 6 / 201) = 0.01 sqrt(13366.67) = 1.15614.
    CHECK(r.are_deg.rmse == Approx(1.1561430130683).margin(1e-9));
  }
  SECTION("start stride") {
    // Every 10th start: i = 0, 10, ..., 140 for L = 50 -> 15 segments.
    options.rpe_start_stride = 10;
    const EvaluationResult r = evaluateTrajectory(gt, gt, options);
    CHECK(r.rpe[0].translation_pct.count == 15);
    CHECK(r.rpe[1].translation_pct.count == 10);
  }
}

TEST_CASE("Evaluation rejects unusable input with a clear message", "[eval][metrics]") {
  const Trajectory gt = lineGroundTruth();
  Trajectory shifted = gt;
  for (auto& p : shifted) p.t += 1000.0;  // another clock
  CHECK_THROWS_WITH(evaluateTrajectory(gt, shifted),
                    Contains("only 0 poses associated") && Contains("[1000, 1003] s"));
  EvaluationOptions bad;
  bad.rpe_segment_lengths = {-5};
  CHECK_THROWS_AS(evaluateTrajectory(gt, gt, bad), std::invalid_argument);
  bad = EvaluationOptions{};
  bad.rpe_start_stride = 0;
  CHECK_THROWS_AS(evaluateTrajectory(gt, gt, bad), std::invalid_argument);
}

TEST_CASE("Statistics of an even and an odd number of errors", "[eval][metrics]") {
  // {4, 1, 3}: sorted 1 3 4, median 3, mean 8/3, rmse sqrt(26/3).
  const ErrorStatistics s = computeStatistics({4, 1, 3});
  CHECK(s.median == 3.0);
  CHECK(s.mean == Approx(8.0 / 3.0).margin(1e-15));
  CHECK(s.rmse == Approx(std::sqrt(26.0 / 3.0)).margin(1e-15));
  CHECK(computeStatistics({}).count == 0);
}

TEST_CASE("Summary without ground truth: path length and end-to-end error", "[eval][metrics]") {
  // A 3-4-5 triangle walked from (0,0,0) to (3,0,0) to (3,4,0): path 7 m,
  // end-to-end 5 m, duration 2 s.
  const Trajectory t = {pose(0, {0, 0, 0}), pose(1, {3, 0, 0}), pose(2, {3, 4, 0})};
  const TrajectorySummary s = summarizeTrajectory(t);
  CHECK(s.path_length == Approx(7.0).margin(1e-15));
  CHECK(s.end_to_end_m == Approx(5.0).margin(1e-15));
  CHECK(s.duration == 2.0);
}

TEST_CASE("JSON and table reports carry the metrics", "[eval][metrics][report]") {
  const Trajectory gt = lineGroundTruth();
  Trajectory est = gt;
  est[3].p_w_b.y() += 0.5;
  EvaluationOptions options;
  options.alignment = AlignmentMode::kNone;
  const EvaluationResult r = evaluateTrajectory(gt, est, options);
  const std::string json = evaluationToJson(r);
  // rmse = sqrt(0.25 / 4) = 0.25 exactly; end-to-end |(3, 0.5, 0)| = sqrt(9.25).
  CHECK_THAT(json, Contains("\"format\": \"balins-eval/1\""));
  CHECK_THAT(json, Contains("\"ate_m\": {\"count\": 4, \"rmse\": 0.25, \"mean\": 0.125"));
  CHECK_THAT(json, Contains("\"alignment\": \"none\""));
  CHECK_THAT(json, Contains("\"rpe\": ["));
  CHECK_THAT(json, !Contains("nan") && !Contains("inf"));
  const std::string table = formatEvaluationTable(r);
  CHECK_THAT(table, Contains("ATE (m)") && Contains("0.2500") && Contains("ARE (deg)"));
  CHECK_THAT(table, Contains("end-to-end"));
}

TEST_CASE("unaligned ARE, the alignment's rotation and the end drift from the first pose", "[eval][metrics]") {
  // Ground truth: an L (x then y), identity attitude. The estimate is the
  // ground truth turned 3 deg about z around its first pose, with its
  // attitude turned too (a yaw error at the start that the run kept).
  Trajectory gt, est;
  const Eigen::Vector3d corner[] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {2, 2, 0}};
  for (int k = 0; k < 5; ++k) {
    gt.push_back(pose(k, corner[k]));
    est.push_back(pose(k, rotZ(3) * corner[k], rotZ(3)));
  }
  const EvaluationResult r = evaluateTrajectory(gt, est);
  // The SE(3) fit undoes the 3 deg exactly: aligned ARE 0, the fit's rotation 3 deg.
  CHECK(r.alignment_rotation_deg == Approx(3.0).margin(1e-9));
  CHECK(r.are_deg.rmse == Approx(0.0).margin(1e-9));
  CHECK(r.are_unaligned_deg.rmse == Approx(3.0).margin(1e-9));
  // Moved onto the first ground-truth pose (attitude included) it is the ground truth: no drift.
  CHECK(r.end_drift_first_pose_m == Approx(0.0).margin(1e-12));

  // A position drift of 0.1 m along x per pose, attitude exact: the end
  // drift is 4 x 0.1 = 0.4 m whatever the fit does, ARE 0 unaligned.
  Trajectory drift;
  for (int k = 0; k < 5; ++k) drift.push_back(pose(k, corner[k] + Eigen::Vector3d(0.1 * k, 0, 0)));
  const EvaluationResult d = evaluateTrajectory(gt, drift);
  CHECK(d.end_drift_first_pose_m == Approx(0.4).epsilon(1e-12));
  CHECK(d.are_unaligned_deg.rmse == Approx(0.0).margin(1e-12));
}

TEST_CASE("metrics JSON: statistics without any sample are null, not zero", "[eval][metrics]") {
  // 4 m of path: no 50 m RPE segment.
  const EvaluationResult r = evaluateTrajectory(lineGroundTruth(), lineGroundTruth());
  REQUIRE(r.rpe_translation_pct.count == 0);
  const std::string json = evaluationToJson(r);
  CHECK_THAT(json, Contains("\"rpe_translation_pct\": {\"count\": 0, \"rmse\": null, \"mean\": null"));
  CHECK_THAT(json, Contains("\"are_unaligned_deg\": {\"count\": 4, \"rmse\": 0"));
  CHECK_THAT(json, Contains("\"alignment_rotation_deg\": 0"));
  CHECK_THAT(json, Contains("\"end_drift_first_pose_m\": 0"));
}
