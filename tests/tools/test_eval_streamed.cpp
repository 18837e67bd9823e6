// The streamed evaluation of two TUM files gives evaluateTrajectory's
// numbers on the same trajectories: random walks in position and attitude,
// sampled at different rates (each file the denser in turn, so both
// association directions are used), with every alignment and RPE stride.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "solver/lie.h"
#include "tools/eval/streamed_evaluation.h"
#include "tools/eval/trajectory_metrics.h"

using namespace balins::eval;

namespace {

// n poses dt apart on one smooth path (a function of t), plus a random walk
// of `noise` per pose in position and attitude (an estimate's error).
Trajectory randomPath(std::size_t n, double dt, double t0, unsigned seed, double noise) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  Trajectory out;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t k = 0; k < n; ++k) {
    const double t = t0 + dt * double(k);
    // Motion defined in continuous time so that both rates sample one path.
    const Eigen::Vector3d p_t(10.0 * std::cos(0.05 * t) + 0.5 * t, 10.0 * std::sin(0.07 * t), 0.2 * std::sin(t));
    const Eigen::Quaterniond q_t(Eigen::AngleAxisd(0.05 * t, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.1 * std::sin(0.3 * t), Eigen::Vector3d::UnitX()));
    p += noise * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    const Eigen::Vector3d dphi = noise * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    q = (q * balins::so3Exp(dphi)).normalized();
    out.push_back({t, p_t + p, (q_t * q).normalized()});
  }
  return out;
}

std::string writeTemp(const std::string& name, const Trajectory& t) {
  const std::string path = std::string(BALINS_TEST_TMP_DIR) + "/streamed_" + std::to_string(::getpid()) + "_" + name;
  writeTumTrajectory(path, t);
  return path;
}

void checkSame(const ErrorStatistics& a, const ErrorStatistics& b, double rel) {
  CHECK(a.count == b.count);
  for (auto [x, y] : {std::pair{a.rmse, b.rmse}, {a.mean, b.mean}, {a.median, b.median}, {a.std, b.std},
                      {a.min, b.min}, {a.max, b.max}}) {
    CHECK(std::abs(x - y) <= rel * std::max(std::abs(y), 1e-300));
  }
}

void checkSameResult(const EvaluationResult& s, const EvaluationResult& b) {
  CHECK(s.gt_poses == b.gt_poses);
  CHECK(s.est_poses == b.est_poses);
  CHECK(s.matched_poses == b.matched_poses);
  CHECK(s.max_matched_dt == b.max_matched_dt);
  CHECK(s.matched_duration == b.matched_duration);
  CHECK(s.gt_path_length == b.gt_path_length);
  CHECK(s.alignment.R == b.alignment.R);
  CHECK(s.alignment.t == b.alignment.t);
  CHECK(s.alignment.scale == b.alignment.scale);
  CHECK(s.alignment_rotation_deg == b.alignment_rotation_deg);
  CHECK(s.end_drift_first_pose_m == b.end_drift_first_pose_m);
  CHECK(s.end_to_end_m == b.end_to_end_m);
  CHECK(s.gt_end_to_end_m == b.gt_end_to_end_m);
  // Same values summed in the same order: equal to the last bit.
  checkSame(s.ate_m, b.ate_m, 0.0);
  checkSame(s.are_deg, b.are_deg, 0.0);
  checkSame(s.are_unaligned_deg, b.are_unaligned_deg, 0.0);
  REQUIRE(s.rpe.size() == b.rpe.size());
  for (std::size_t l = 0; l < s.rpe.size(); ++l) {
    CHECK(s.rpe[l].segment_length == b.rpe[l].segment_length);
    checkSame(s.rpe[l].translation_pct, b.rpe[l].translation_pct, 0.0);
    checkSame(s.rpe[l].rotation_deg_per_100m, b.rpe[l].rotation_deg_per_100m, 0.0);
  }
  // Over all lengths the sums run in another order: a few ulps of a sum of
  // ~1e4 terms (relative 1e-12 is far above their rounding, 1e4 * 1e-16).
  checkSame(s.rpe_translation_pct, b.rpe_translation_pct, 1e-12);
  checkSame(s.rpe_rotation_deg_per_100m, b.rpe_rotation_deg_per_100m, 1e-12);
}

}  // namespace

TEST_CASE("Streamed evaluation equals the in-memory one", "[eval][streamed]") {
  const Trajectory gt = randomPath(6000, 0.01, 100.0, 1, 0.0);  // 60 s at 100 Hz
  const Trajectory est_sparse = randomPath(1400, 0.043, 100.002, 2, 2e-3);
  const Trajectory est_dense = randomPath(12000, 0.005, 99.5, 3, 1e-3);
  const std::string gt_path = writeTemp("gt.txt", gt);
  for (const auto& [name, est] : {std::pair{"sparse", est_sparse}, {"dense", est_dense}}) {
    const std::string est_path = writeTemp(std::string(name) + ".txt", est);
    for (AlignmentMode mode : {AlignmentMode::kSE3, AlignmentMode::kSim3, AlignmentMode::kNone}) {
      for (std::size_t stride : {1u, 7u}) {
        EvaluationOptions o;
        o.alignment = mode;
        o.rpe_start_stride = stride;
        o.rpe_segment_lengths = {5.0, 20.0, 50.0, 1e4};  // the last finds no segment
        INFO(name << " " << alignmentModeName(mode) << " stride " << stride);
        const EvaluationResult batch = evaluateTrajectory(readTumTrajectory(gt_path), readTumTrajectory(est_path), o);
        REQUIRE(batch.rpe[0].translation_pct.count > 100);
        REQUIRE(batch.rpe[3].translation_pct.count == 0);
        checkSameResult(evaluateTrajectoryFiles(gt_path, est_path, o), batch);
      }
    }
  }
}

TEST_CASE("Streamed evaluation: too few matches and bad lines are errors naming the file", "[eval][streamed]") {
  const std::string gt_path = writeTemp("gt_far.txt", randomPath(100, 0.01, 0.0, 1, 0.0));
  const std::string est_path = writeTemp("est_far.txt", randomPath(100, 0.01, 1000.0, 2, 0.0));
  CHECK_THROWS_WITH(evaluateTrajectoryFiles(gt_path, est_path),
                    Catch::Matchers::Contains("only 0 poses") && Catch::Matchers::Contains(est_path));
  const std::string bad = std::string(BALINS_TEST_TMP_DIR) + "/streamed_bad.txt";
  std::ofstream(bad) << "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0\n";
  CHECK_THROWS_WITH(evaluateTrajectoryFiles(gt_path, bad), Catch::Matchers::Contains("streamed_bad.txt:2"));
}
