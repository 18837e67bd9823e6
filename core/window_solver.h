// One solve of the sliding window (paper IV, FF-LINS's two-step
// optimization): associate the newest keyframe's query points with the
// window's maps, build the LiDAR factors, check them (too few, degenerate),
// solve, cull the outliers, solve again, check the result (diverged:
// restore the window), and reset t_d when it ran beyond its threshold.
//
// The outcome (timings, iteration counts, events) is returned as data; the
// caller emits the events and keeps the timings. Internal to core/.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/estimator_options.h"
#include "core/estimator_types.h"
#include "core/sliding_window.h"
#include "solver/levenberg_marquardt.h"

namespace balins {

struct WindowSolveOutcome {
  // Seconds per stage, iterations and factor counts (KeyframeTiming fields).
  double association = 0.0;
  double first_solve = 0.0;
  double outlier_culling = 0.0;
  double second_solve = 0.0;
  int first_iterations = 0;
  int second_iterations = 0;
  TerminationReason first_termination = TerminationReason::kNotRun;
  TerminationReason second_termination = TerminationReason::kNotRun;
  int lidar_factors = 0;   // after culling (0 after a rejected solve)
  int culled_factors = 0;
  bool rejected = false;   // diverged: the window was restored to its values before the solve
  int held_calibration_directions = 0;  // directions of the free calibration held as unobserved (0..7)
  // kFewConstraints, kDegenerate, kSolveRejected, kTimeDelayReset, in the
  // order they happened, stamped with the newest keyframe's time.
  std::vector<EstimatorEvent> events;
};

class WindowSolver {
 public:
  explicit WindowSolver(const EstimatorOptions& options);

  // Solves the window (at least two keyframes) in place.
  WindowSolveOutcome solve(SlidingWindow& window);

 private:
  LidarConstraints associate(SlidingWindow& window, WindowSolveOutcome* outcome) const;
  // One LM step of `iterations` (0: none); false when a factor could not be
  // evaluated at the start values.
  bool runSolver(SlidingWindow& window, int iterations, int* iterations_done, TerminationReason* termination);
  // Why the solve must be rejected ("" if it is fine).
  std::string divergenceReason(SlidingWindow& window, bool failed, const Eigen::Isometry3d& T_prior) const;
  void resetTimeDelayIfNeeded(SlidingWindow& window, WindowSolveOutcome* outcome) const;

  std::unique_ptr<ThreadPool> pool_;  // optimization.num_threads > 1: assembly and association
  EstimatorOptions options_;          // association.pool points at pool_
  Solver solver_;
};

}  // namespace balins
