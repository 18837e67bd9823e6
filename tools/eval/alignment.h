// Umeyama alignment of an estimated trajectory to ground truth.
//
// S. Umeyama, "Least-squares estimation of transformation parameters between
// two point patterns", IEEE TPAMI 13(4), 1991. Given matched positions x_i
// (estimate) and y_i (ground truth), i = 1..n, it finds the similarity
//   y ~= s R x + t
// minimizing sum |y_i - (s R x_i + t)|^2:
//   mu_x, mu_y             means,
//   sigma_x^2 = 1/n sum |x_i - mu_x|^2,
//   Sigma_xy  = 1/n sum (y_i - mu_y)(x_i - mu_x)^T = U D V^T (SVD),
//   S = diag(1, 1, det(U) det(V) < 0 ? -1 : 1)     (a rotation, never a reflection),
//   R = U S V^T,  s = trace(D S) / sigma_x^2  (1 for SE(3)),  t = mu_y - s R mu_x.
// This is what evo uses for "-a" (SE(3), positions only) and "-as" (Sim(3)).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/eval/tum_trajectory.h"

namespace balins::eval {

enum class AlignmentMode { kNone, kSE3, kSim3 };

const char* alignmentModeName(AlignmentMode mode);  // "none", "se3", "sim3"
// Parses "none" / "se3" / "sim3"; throws std::invalid_argument otherwise.
AlignmentMode parseAlignmentMode(const std::string& name);

// p_gt ~= scale * R * p_est + t; the estimate's attitude becomes R * R_est.
struct SimilarityTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
  // True when the estimated positions are (nearly) collinear: then the
  // rotation about that line is not determined by the positions, and the
  // attitude errors after alignment (ARE) depend on an arbitrary choice.
  // Set when the second singular value of Sigma_xy is below 1e-9 times the first.
  bool degenerate = false;

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
};

// Umeyama fit of dst ~= s R src + t (s = 1 unless with_scale). Needs at least
// 3 pairs and src points that are not all the same; throws
// std::invalid_argument otherwise.
SimilarityTransform umeyamaAlignment(const std::vector<Eigen::Vector3d>& src,
                                     const std::vector<Eigen::Vector3d>& dst, bool with_scale);

// The fit from the moments above (mu_x, mu_y, sigma_x^2, Sigma_xy), for
// callers that accumulate them over a stream. Throws std::invalid_argument
// when sigma_x^2 is not > 0 (all source points identical).
SimilarityTransform umeyamaFromMoments(const Eigen::Vector3d& mu_x, const Eigen::Vector3d& mu_y, double sigma2_x,
                                       const Eigen::Matrix3d& sigma_xy, bool with_scale);

// Applies the transform to every pose: p' = s R p + t, q' = q(R) * q.
Trajectory applyAlignment(const SimilarityTransform& transform, const Trajectory& trajectory);
StampedPose alignedPose(const SimilarityTransform& transform, const StampedPose& pose);

}  // namespace balins::eval
