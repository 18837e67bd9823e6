// Trajectory accuracy metrics: ATE, ARE, RPE and the end-to-end error.
//
// Definitions (docs/design.md, "Evaluation"; they give the same
// numbers as evo for the same association and alignment):
//   association  associateByTime (nearest timestamp within max_dt, as evo).
//   alignment    Umeyama on the matched positions (alignment.h): SE(3)
//                (evo_ape -a, the default), Sim(3) (evo_ape -as) or none.
//                Applied to the whole estimate: p' = s R p + t, R' = R R_est.
//   ATE (m)      statistics of e_k = |p'_est,k - p_gt,k| over the matched
//                poses (evo_ape --pose_relation trans_part, RMSE reported).
//   ARE (deg)    statistics of the angle of R_gt,k^-1 R'_est,k (evo_ape
//                --pose_relation angle_deg), after the same alignment.
//   RPE          KITTI odometry style, on the matched poses: d_k is the
//                distance travelled along the ground truth up to pose k.
//                For each start index i (every rpe_start_stride-th) and each
//                segment length L, j is the first index with d_j > d_i + L
//                (no segment when there is none). With the relative motions
//                G = G_i^-1 G_j (ground truth) and E = E_i^-1 E_j (aligned
//                estimate), the error is D = G^-1 E and
//                  translational error = 100 |trans(D)| / L     (%),
//                  rotational error    = 100 angle(D) / L       (deg/100 m).
//                Reported per length and over all segments of all lengths
//                (the KITTI average). SE(3) alignment does not change RPE;
//                Sim(3) alignment scales the estimated relative translation.
//   end-to-end   |p_end - p_start| of the whole estimate (not only the matched
//                poses, no alignment: the norm is invariant to it). This is
//                the R3LIVE convention for sequences that return to their start.
//   attitude errors (for plots)  ZYX Euler angles (roll, pitch, yaw) of the
//                aligned estimate minus those of the ground truth, each wrapped
//                to [-180, 180) deg, as the paper's Figs. 11-12 show them.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/eval/alignment.h"
#include "tools/eval/association.h"
#include "tools/eval/tum_trajectory.h"

namespace balins::eval {

struct EvaluationOptions {
  double max_dt = 0.005;                       // s, association tolerance (evo: --t_max_diff)
  AlignmentMode alignment = AlignmentMode::kSE3;
  std::vector<double> rpe_segment_lengths = {50, 100, 150, 200, 250, 300};  // m, > 0
  std::size_t rpe_start_stride = 1;            // use every n-th matched pose as a segment start
};

// Statistics of a set of non-negative errors (like evo's: rmse, mean,
// median, std (population), min, max). All zero when count == 0 (the JSON
// writes them as null: no segment is not a zero error).
struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;  // middle value, or the mean of the two middle values
  double std = 0.0;     // sqrt(mean((e - mean)^2))
  double min = 0.0;
  double max = 0.0;
};
ErrorStatistics computeStatistics(std::vector<double> errors);

struct RpeStatistics {
  double segment_length = 0.0;       // m
  ErrorStatistics translation_pct;   // %
  ErrorStatistics rotation_deg_per_100m;
};

// Errors at one matched pose, in the world frame of the ground truth.
struct PoseError {
  double t = 0.0;                                            // s, ground-truth time
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();  // p'_est - p_gt, m
  Eigen::Vector3d attitude_error_deg = Eigen::Vector3d::Zero();  // roll, pitch, yaw
  double translation_error = 0.0;                            // |position_error|, m
  double rotation_error_deg = 0.0;                           // angle(R_gt^-1 R'_est)
};

struct EvaluationResult {
  EvaluationOptions options;
  std::size_t gt_poses = 0;
  std::size_t est_poses = 0;
  std::size_t matched_poses = 0;
  double max_matched_dt = 0.0;      // s, largest |t_gt - t_est| among the matches
  double matched_duration = 0.0;    // s, from the first to the last matched pose
  double gt_path_length = 0.0;      // m, along the matched ground-truth poses
  SimilarityTransform alignment;    // identity for AlignmentMode::kNone
  ErrorStatistics ate_m;
  ErrorStatistics are_deg;
  // ARE of the estimate as it is, without the alignment's rotation. On a
  // short path the position fit may rotate the estimate by more than its
  // own attitude error, and then are_deg mostly measures the fit.
  ErrorStatistics are_unaligned_deg;
  double alignment_rotation_deg = 0.0;  // angle of alignment.R
  // |p_end - p_gt,end| after moving the estimate so that its first matched
  // pose is the ground truth's (position and attitude): the drift a user of
  // the real-time output sees at the end, with no fit over the whole run.
  double end_drift_first_pose_m = 0.0;
  std::vector<RpeStatistics> rpe;   // one per segment length (count 0 if too short)
  ErrorStatistics rpe_translation_pct;     // over all segments of all lengths
  ErrorStatistics rpe_rotation_deg_per_100m;
  double end_to_end_m = 0.0;        // estimate, all poses
  double gt_end_to_end_m = 0.0;     // ground truth, all poses (how closed the loop is)
  std::vector<PoseError> pose_errors;  // one per match, in time order
  Trajectory gt_matched;            // the matched ground-truth poses
  Trajectory est_aligned;           // the whole estimate after the alignment
};

// Throws std::invalid_argument for bad options (max_dt, stride, lengths).
void checkEvaluationOptions(const EvaluationOptions& options);

// The RPE of one segment from pose i to pose j (header: D = G^-1 E).
struct RpeSegmentError {
  double translation_pct = 0.0;
  double rotation_deg_per_100m = 0.0;
};
RpeSegmentError rpeSegmentError(const StampedPose& gt_i, const StampedPose& gt_j, const StampedPose& est_i,
                                const StampedPose& est_j, double length);

// Evaluates est against gt. Throws std::invalid_argument for bad options and
// std::runtime_error when fewer than 3 poses are associated (the message
// gives both time ranges, the usual cause being different clocks).
EvaluationResult evaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                    const EvaluationOptions& options = {});

// What can be said about an estimate without ground truth (R3LIVE sequences).
struct TrajectorySummary {
  std::size_t poses = 0;
  double duration = 0.0;     // s
  double path_length = 0.0;  // m
  double end_to_end_m = 0.0; // |p_end - p_start|
};
TrajectorySummary summarizeTrajectory(const Trajectory& trajectory);

// ZYX Euler angles (roll, pitch, yaw) in rad of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R);
// Angle of the rotation in deg, in [0, 180].
double rotationAngleDeg(const Eigen::Quaterniond& q);

}  // namespace balins::eval
