#include "tools/eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "solver/lie.h"

namespace balins::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double wrapDeg(double angle) {
  double a = std::fmod(angle + 180.0, 360.0);
  if (a < 0.0) a += 360.0;
  return a - 180.0;
}

}  // namespace

void checkEvaluationOptions(const EvaluationOptions& options) {
  if (!(options.max_dt >= 0.0) || !std::isfinite(options.max_dt)) {
    throw std::invalid_argument("evaluation: max_dt must be finite and >= 0");
  }
  if (options.rpe_start_stride == 0) {
    throw std::invalid_argument("evaluation: rpe_start_stride must be >= 1");
  }
  for (double length : options.rpe_segment_lengths) {
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw std::invalid_argument("evaluation: RPE segment lengths must be finite and > 0");
    }
  }
}

namespace {

// Relative pose B^-1 A as (rotation, translation).
struct RelativePose {
  Eigen::Quaterniond q;
  Eigen::Vector3d p;
};
RelativePose between(const StampedPose& from, const StampedPose& to) {
  const Eigen::Quaterniond q_inv = from.q_w_b.conjugate();
  return {q_inv * to.q_w_b, q_inv * (to.p_w_b - from.p_w_b)};
}

void computeRpe(const Trajectory& gt, const Trajectory& est, const EvaluationOptions& options,
                EvaluationResult& result) {
  const std::size_t n = gt.size();
  std::vector<double> distance(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    distance[k] = distance[k - 1] + (gt[k].p_w_b - gt[k - 1].p_w_b).norm();
  }
  std::vector<double> all_translation, all_rotation;
  for (double length : options.rpe_segment_lengths) {
    std::vector<double> translation, rotation;
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; i += options.rpe_start_stride) {
      j = std::max(j, i);
      while (j < n && !(distance[j] > distance[i] + length)) ++j;
      if (j == n) break;  // later starts cannot find an end either
      const RpeSegmentError e = rpeSegmentError(gt[i], gt[j], est[i], est[j], length);
      translation.push_back(e.translation_pct);
      rotation.push_back(e.rotation_deg_per_100m);
    }
    all_translation.insert(all_translation.end(), translation.begin(), translation.end());
    all_rotation.insert(all_rotation.end(), rotation.begin(), rotation.end());
    RpeStatistics stats;
    stats.segment_length = length;
    stats.translation_pct = computeStatistics(std::move(translation));
    stats.rotation_deg_per_100m = computeStatistics(std::move(rotation));
    result.rpe.push_back(stats);
  }
  result.rpe_translation_pct = computeStatistics(std::move(all_translation));
  result.rpe_rotation_deg_per_100m = computeStatistics(std::move(all_rotation));
}

}  // namespace

RpeSegmentError rpeSegmentError(const StampedPose& gt_i, const StampedPose& gt_j, const StampedPose& est_i,
                                const StampedPose& est_j, double length) {
  const RelativePose G = between(gt_i, gt_j);
  const RelativePose E = between(est_i, est_j);
  // D = G^-1 E: |trans(D)| = |R_G^T (p_E - p_G)| = |p_E - p_G|.
  return {100.0 * (E.p - G.p).norm() / length, 100.0 * rotationAngleDeg(G.q.conjugate() * E.q) / length};
}

namespace {

std::string timeRange(const Trajectory& trajectory) {
  std::ostringstream out;
  out.precision(15);
  out << "[" << trajectory.front().t << ", " << trajectory.back().t << "] s";
  return out.str();
}

}  // namespace

ErrorStatistics computeStatistics(std::vector<double> errors) {
  ErrorStatistics s;
  s.count = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0, sum_sq = 0.0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  const double n = double(errors.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(errors.begin(), errors.end());
  s.min = errors.front();
  s.max = errors.back();
  const std::size_t mid = errors.size() / 2;
  s.median = errors.size() % 2 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  return s;
}

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): R(2,0) = -sin(pitch),
  // R(2,1) = cos(pitch) sin(roll), R(2,2) = cos(pitch) cos(roll),
  // R(1,0) = cos(pitch) sin(yaw), R(0,0) = cos(pitch) cos(yaw).
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

double rotationAngleDeg(const Eigen::Quaterniond& q) { return so3Log(q).norm() * kRadToDeg; }

TrajectorySummary summarizeTrajectory(const Trajectory& trajectory) {
  TrajectorySummary s;
  s.poses = trajectory.size();
  if (trajectory.empty()) return s;
  s.duration = trajectory.back().t - trajectory.front().t;
  for (std::size_t k = 1; k < trajectory.size(); ++k) {
    s.path_length += (trajectory[k].p_w_b - trajectory[k - 1].p_w_b).norm();
  }
  s.end_to_end_m = (trajectory.back().p_w_b - trajectory.front().p_w_b).norm();
  return s;
}

namespace {

ErrorStatistics unalignedAre(const Trajectory& gt, const Trajectory& est, const std::vector<PoseMatch>& matches) {
  std::vector<double> errors;
  errors.reserve(matches.size());
  for (const auto& m : matches) errors.push_back(rotationAngleDeg(gt[m.gt_index].q_w_b.conjugate() * est[m.est_index].q_w_b));
  return computeStatistics(std::move(errors));
}

// T_gt0 T_est0^-1 applied to the last matched estimate, against the last ground truth.
double firstPoseEndDrift(const Trajectory& gt, const Trajectory& est, const std::vector<PoseMatch>& matches) {
  const StampedPose& g0 = gt[matches.front().gt_index];
  const StampedPose& e0 = est[matches.front().est_index];
  const StampedPose& g1 = gt[matches.back().gt_index];
  const StampedPose& e1 = est[matches.back().est_index];
  const Eigen::Quaterniond R = g0.q_w_b * e0.q_w_b.conjugate();
  return (R * (e1.p_w_b - e0.p_w_b) + g0.p_w_b - g1.p_w_b).norm();
}

}  // namespace

EvaluationResult evaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                    const EvaluationOptions& options) {
  checkEvaluationOptions(options);
  if (gt.empty() || est.empty()) throw std::invalid_argument("evaluation: empty trajectory");
  EvaluationResult result;
  result.options = options;
  result.gt_poses = gt.size();
  result.est_poses = est.size();
  result.end_to_end_m = summarizeTrajectory(est).end_to_end_m;
  result.gt_end_to_end_m = summarizeTrajectory(gt).end_to_end_m;

  const std::vector<PoseMatch> matches = associateByTime(gt, est, options.max_dt);
  if (matches.size() < 3) {
    std::ostringstream msg;
    msg << "only " << matches.size() << " poses associated within max_dt = " << options.max_dt
        << " s (need 3); ground truth spans " << timeRange(gt) << ", estimate " << timeRange(est)
        << " (same clock?)";
    throw std::runtime_error(msg.str());
  }
  result.matched_poses = matches.size();
  std::vector<Eigen::Vector3d> p_est, p_gt;
  p_est.reserve(matches.size());
  p_gt.reserve(matches.size());
  for (const auto& m : matches) {
    result.max_matched_dt = std::max(result.max_matched_dt, std::abs(gt[m.gt_index].t - est[m.est_index].t));
    p_est.push_back(est[m.est_index].p_w_b);
    p_gt.push_back(gt[m.gt_index].p_w_b);
    result.gt_matched.push_back(gt[m.gt_index]);
  }
  if (options.alignment != AlignmentMode::kNone) {
    result.alignment = umeyamaAlignment(p_est, p_gt, options.alignment == AlignmentMode::kSim3);
  }
  result.est_aligned = applyAlignment(result.alignment, est);
  result.matched_duration = result.gt_matched.back().t - result.gt_matched.front().t;

  Trajectory est_matched;
  std::vector<double> translation_errors, rotation_errors;
  for (const auto& m : matches) {
    const StampedPose& g = gt[m.gt_index];
    const StampedPose& e = result.est_aligned[m.est_index];
    est_matched.push_back(e);
    PoseError pe;
    pe.t = g.t;
    pe.position_error = e.p_w_b - g.p_w_b;
    pe.translation_error = pe.position_error.norm();
    pe.rotation_error_deg = rotationAngleDeg(g.q_w_b.conjugate() * e.q_w_b);
    const Eigen::Vector3d rpy_e = rollPitchYaw(e.q_w_b.toRotationMatrix()) * kRadToDeg;
    const Eigen::Vector3d rpy_g = rollPitchYaw(g.q_w_b.toRotationMatrix()) * kRadToDeg;
    for (int a = 0; a < 3; ++a) pe.attitude_error_deg(a) = wrapDeg(rpy_e(a) - rpy_g(a));
    translation_errors.push_back(pe.translation_error);
    rotation_errors.push_back(pe.rotation_error_deg);
    result.pose_errors.push_back(pe);
  }
  result.ate_m = computeStatistics(std::move(translation_errors));
  result.are_deg = computeStatistics(std::move(rotation_errors));
  result.are_unaligned_deg = unalignedAre(gt, est, matches);
  result.alignment_rotation_deg = rotationAngleDeg(Eigen::Quaterniond(result.alignment.R));
  result.end_drift_first_pose_m = firstPoseEndDrift(gt, est, matches);
  result.gt_path_length = summarizeTrajectory(result.gt_matched).path_length;
  computeRpe(result.gt_matched, est_matched, options, result);
  return result;
}

}  // namespace balins::eval
