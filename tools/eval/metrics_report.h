// Human-readable table and machine-readable JSON of evaluation results.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>

#include "tools/eval/trajectory_metrics.h"

namespace balins::eval {

// The headline numbers of one evaluation, as the tables (paper Tables II-VI)
// use them. NaN means "not available" (no ground truth, or no RPE segment).
struct EvaluationMetrics {
  bool has_ground_truth = false;
  std::size_t matched_poses = 0;
  std::string alignment;                    // "se3" | "sim3" | "none"; empty without ground truth
  double ate_rmse_m = std::nan("");
  double are_rmse_deg = std::nan("");
  double are_unaligned_rmse_deg = std::nan("");  // before the alignment (NaN in files older than the key)
  double alignment_rotation_deg = std::nan("");  // angle of the alignment's rotation (idem)
  double rpe_translation_pct = std::nan(""); // mean over all segments of all lengths
  double rpe_rotation_deg_per_100m = std::nan("");
  double end_to_end_m = std::nan("");       // of the estimate
  double path_length_m = std::nan("");      // ground truth's (matched) or, without it, the estimate's
  double duration_s = std::nan("");         // matched span, or the estimate's duration
};
EvaluationMetrics metricsOf(const EvaluationResult& result);
EvaluationMetrics metricsOf(const TrajectorySummary& summary);
// Reads a file written from evaluationToJson or summaryToJson (format
// "balins-eval/1"). Throws std::runtime_error naming the file and the key
// that is missing or of the wrong type.
EvaluationMetrics readEvaluationMetrics(const std::string& json_path);

// Multi-line table (ATE, ARE, RPE per segment length, end-to-end error,
// association and alignment summary) for a terminal.
std::string formatEvaluationTable(const EvaluationResult& result);
std::string formatSummaryTable(const TrajectorySummary& summary);

// JSON document with format tag "balins-eval/1". Keys (units in the names):
//   gt_poses, est_poses, matched_poses, max_dt_s, max_matched_dt_s,
//   matched_duration_s, gt_path_length_m, alignment ("se3"|"sim3"|"none"),
//   alignment_transform {R (row-major 9), t (3), scale, degenerate},
//   alignment_rotation_deg (the angle of R),
//   ate_m, are_deg (after the alignment), are_unaligned_deg (before it),
//   rpe_translation_pct, rpe_rotation_deg_per_100m
//     (each {count, rmse, mean, median, std, min, max}; with count 0 the
//     numbers are null),
//   end_drift_first_pose_m (EvaluationResult::end_drift_first_pose_m),
//   rpe: [{segment_length_m, translation_pct {...}, rotation_deg_per_100m {...}}],
//   end_to_end_m, gt_end_to_end_m.
// Numbers are shortest round-trip decimals; a non-finite number would be
// written as null (none is expected: inputs are checked to be finite).
std::string evaluationToJson(const EvaluationResult& result);
// {"format": "balins-eval/1", "poses", "duration_s", "path_length_m", "end_to_end_m"}
std::string summaryToJson(const TrajectorySummary& summary);
// Writes text to path; throws std::runtime_error naming the path on failure.
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace balins::eval
