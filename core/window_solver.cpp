#include "core/window_solver.h"

#include <cmath>
#include <sstream>
#include <utility>

#include <Eigen/Eigenvalues>

#include "core/degeneracy_projection.h"
#include "core/stage_timer.h"
#include "solver/lie.h"

namespace balins {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << v;
  return os.str();
}

std::unique_ptr<ThreadPool> makePool(int num_threads) {
  return num_threads > 1 ? std::make_unique<ThreadPool>(num_threads) : nullptr;
}

EstimatorOptions withPool(EstimatorOptions o, ThreadPool* pool) {
  o.association.pool = pool;
  return o;
}

SolverOptions windowSolverOptions(const EstimatorOptions& o) {
  SolverOptions so;
  so.num_threads = o.optimization.num_threads;
  so.pool = o.association.pool;
  so.function_tolerance = 1e-6;
  so.function_tolerance_absolute = o.optimization.min_cost_change;
  so.exact_robust_curvature_below = o.optimization.exact_robust_curvature_below;
  so.linear_solver = LinearSolverType::kDense;
  so.initial_lambda = o.optimization.initial_lambda;
  return so;
}

std::string keyframeLabel(const WindowKeyframe& k) { return "keyframe " + std::to_string(k.id) + ": "; }

// For plane landmarks: the weakest position direction's information in
// units of what the planes' normal noise alone would give along a
// direction the scene does not constrain (core/lidar_constraints.h
// newestPositionNoiseFloor): ~1 where the scene is invariant along it (a
// corridor), well above 1 where the data constrain it, only weakly.
std::string noiseFloorNote(const Eigen::Matrix<double, 6, 6>& information, const LidarConstraints& constraints) {
  const Eigen::Matrix3d F = newestPositionNoiseFloor(constraints);
  if (!(F.trace() > 0.0)) return "";
  const Eigen::Matrix3d H = information.topLeftCorner<3, 3>();
  const Eigen::Vector3d u = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(H).eigenvectors().col(0);
  const double floor = u.dot(F * u);
  if (!(floor > 0.0)) return "";
  return "; weakest position direction " + fmt(u.dot(H * u) / floor, 1) + "x the planes' normal-noise floor";
}

// Every LiDAR factor's pose blocks get the position directions V projected
// out (core/degeneracy_projection.h); the other blocks (plane landmarks,
// extrinsic, t_d) keep their Jacobians.
void projectOut(const Eigen::MatrixXd& directions, const std::vector<ConstraintKeyframe>& keyframes,
                LidarConstraints* constraints) {
  for (LidarConstraint& c : constraints->factors) {
    std::vector<int> pose_blocks;
    for (int b = 0; b < static_cast<int>(c.blocks.size()); ++b) {
      for (const ConstraintKeyframe& k : keyframes) {
        if (c.blocks[b] == k.pose) pose_blocks.push_back(b);
      }
    }
    c.factor = std::make_shared<DegeneracyProjectedFactor>(c.factor, pose_blocks, directions);
  }
}

}  // namespace

// One pool for the whole window solve: the association and the solver's
// assembly never run at the same time.
WindowSolver::WindowSolver(const EstimatorOptions& options)
    : pool_(makePool(options.optimization.num_threads)),
      options_(withPool(options, pool_.get())),
      solver_(windowSolverOptions(options_)) {}

WindowSolveOutcome WindowSolver::solve(SlidingWindow& window) {
  WindowSolveOutcome outcome;
  const OptimizationOptions& o = options_.optimization;
  window.reintegrateIfNeeded();
  window.clearLidarFactors();
  timed(&outcome.association, [&] {
    window.setLidarFactors(associate(window, &outcome));
    window.updateCalibrationGating();
    outcome.held_calibration_directions = window.holdUnobservedCalibration();
  });

  const WindowSnapshot before = window.snapshot();
  const Eigen::Isometry3d T_prior = window.newest().T_w_b();
  bool failed = timed(&outcome.first_solve, [&] {
    return !runSolver(window, o.first_iterations, &outcome.first_iterations, &outcome.first_termination);
  });
  if (o.cull_outliers && !failed) {
    timed(&outcome.outlier_culling, [&] {
      outcome.culled_factors = window.cullLidarFactors(o.outlier_chi2);
      if (window.numLidarFactors() == 0) {
        window.updateCalibrationGating();
        outcome.held_calibration_directions = window.holdUnobservedCalibration();
      }
    });
  }
  if (!failed) {
    failed = timed(&outcome.second_solve, [&] {
      return !runSolver(window, o.second_iterations, &outcome.second_iterations, &outcome.second_termination);
    });
  }
  outcome.lidar_factors = window.numLidarFactors();
  window.releaseCalibrationHold();

  const std::string why = divergenceReason(window, failed, T_prior);
  if (!why.empty()) {
    outcome.rejected = true;
    window.restore(before);
    window.clearLidarFactors();
    window.updateCalibrationGating();
    outcome.events.push_back({EventKind::kSolveRejected, window.newest().t,
                              keyframeLabel(window.newest()) + "solve rejected (" + why +
                                  "); states reset to the INS prior"});
  }
  resetTimeDelayIfNeeded(window, &outcome);
  return outcome;
}

// The LiDAR constraints of the star around the newest keyframe, or none when
// they are too few; a degenerate newest pose is reported, and its weak
// position direction projected out of the LiDAR factors
// (core/degeneracy_projection.h).
LidarConstraints WindowSolver::associate(SlidingWindow& window, WindowSolveOutcome* outcome) const {
  const WindowKeyframe& newest = window.newest();
  std::vector<ConstraintKeyframe> keyframes;
  for (const WindowKeyframe& k : window.keyframes()) {
    keyframes.push_back(ConstraintKeyframe{k.id, &k == &newest ? nullptr : k.map.get(), k.pose.get(), k.motion});
  }
  LidarConstraintStats stats;
  LidarConstraints constraints = buildLidarConstraints(
      keyframes, newest.query_points, window.extrinsic(), window.timeDelay(), options_, &stats);
  const FailureOptions& f = options_.failure;
  if (constraints.numMeasurements() < f.min_lidar_constraints) {
    outcome->events.push_back({EventKind::kFewConstraints, newest.t,
                               keyframeLabel(newest) + std::to_string(constraints.numMeasurements()) +
                                   " LiDAR constraints (< " + std::to_string(f.min_lidar_constraints) +
                                   "): solved on IMU and priors; " + stats.f2f.summary()});
    constraints = LidarConstraints();
  } else if (f.degeneracy_eigen_ratio > 0.0) {
    const Eigen::Matrix<double, 6, 6> information = newestPoseInformation(constraints);
    const Eigen::MatrixXd directions = f.project_degenerate_directions
                                           ? degeneratePositionDirections(information, f.degeneracy_eigen_ratio)
                                           : Eigen::MatrixXd(3, 0);
    const Eigen::Vector2d ratios = degeneracyRatios(information);
    if (ratios.minCoeff() < f.degeneracy_eigen_ratio) {
      // The floor of the factors as built: projected ones lose the direction it is about.
      outcome->events.push_back({EventKind::kDegenerate, newest.t,
                                 keyframeLabel(newest) + "LiDAR information of the newest pose is degenerate " +
                                     "(eigenvalue ratio position " + fmt(ratios[0], 6) + ", attitude " +
                                     fmt(ratios[1], 6) + noiseFloorNote(information, constraints) + "): " +
                                     (directions.cols() > 0
                                          ? "its LiDAR information along the weak position direction is removed, which rests on the IMU"
                                          : "solved as it is")});
    }
    if (directions.cols() > 0) projectOut(directions, keyframes, &constraints);
  }
  return constraints;
}

bool WindowSolver::runSolver(SlidingWindow& window, int iterations, int* iterations_done,
                             TerminationReason* termination) {
  if (iterations <= 0) return true;
  solver_.mutableOptions().max_iterations = iterations;
  const SolverSummary summary = solver_.solve(window.problem());
  *iterations_done = summary.iterations;
  *termination = summary.termination;
  return summary.termination != TerminationReason::kInitialCostFailed;
}

std::string WindowSolver::divergenceReason(SlidingWindow& window, bool failed, const Eigen::Isometry3d& T_prior) const {
  if (failed) return "a factor could not be evaluated at the initial values";
  if (!window.isFinite()) return "non-finite state";
  const FailureOptions& f = options_.failure;
  const WindowKeyframe& newest = window.newest();
  const Eigen::Isometry3d T_new = newest.T_w_b();
  const double dp = (T_new.translation() - T_prior.translation()).norm();
  const double dr = so3Log(Eigen::Matrix3d(T_prior.linear().transpose() * T_new.linear())).norm();
  const double speed = Eigen::Map<const Eigen::Vector3d>(newest.speedbias->values()).norm();
  if (dp > f.max_position_correction) return "newest position moved " + fmt(dp) + " m from the INS prediction";
  if (dr > f.max_rotation_correction_deg * kDegToRad) {
    return "newest attitude moved " + fmt(dr / kDegToRad, 2) + " deg from the INS prediction";
  }
  if (speed > f.max_speed) return "speed " + fmt(speed, 1) + " m/s";
  return "";
}

// FF-LINS: a t_d beyond the threshold is not believed; it restarts from 0.
void WindowSolver::resetTimeDelayIfNeeded(SlidingWindow& window, WindowSolveOutcome* outcome) const {
  const double threshold = options_.calibration.td_reset_threshold;
  const double t_d = window.timeDelayValue();
  if (std::abs(t_d) <= threshold) return;
  outcome->events.push_back({EventKind::kTimeDelayReset, window.newest().t,
                             "|t_d| = " + fmt(std::abs(t_d), 4) + " s > " + fmt(threshold, 3) + " s: t_d reset to 0"});
  window.resetTimeDelay();
}

}  // namespace balins
