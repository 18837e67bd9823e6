#include "tools/eval/alignment.h"

#include <stdexcept>
#include <string>

#include <Eigen/SVD>

namespace balins::eval {

const char* alignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone: return "none";
    case AlignmentMode::kSE3: return "se3";
    case AlignmentMode::kSim3: return "sim3";
  }
  return "?";
}

AlignmentMode parseAlignmentMode(const std::string& name) {
  if (name == "none") return AlignmentMode::kNone;
  if (name == "se3") return AlignmentMode::kSE3;
  if (name == "sim3") return AlignmentMode::kSim3;
  throw std::invalid_argument("unknown alignment '" + name + "' (expected se3, sim3 or none)");
}

SimilarityTransform umeyamaAlignment(const std::vector<Eigen::Vector3d>& src,
                                     const std::vector<Eigen::Vector3d>& dst, bool with_scale) {
  if (src.size() != dst.size()) {
    throw std::invalid_argument("umeyamaAlignment: " + std::to_string(src.size()) + " source and " +
                                std::to_string(dst.size()) + " target points");
  }
  const std::size_t n = src.size();
  if (n < 3) {
    throw std::invalid_argument("umeyamaAlignment: needs at least 3 matched positions, got " +
                                std::to_string(n));
  }
  Eigen::Vector3d mu_x = Eigen::Vector3d::Zero(), mu_y = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mu_x += src[i];
    mu_y += dst[i];
  }
  mu_x /= double(n);
  mu_y /= double(n);
  double sigma2_x = 0.0;
  Eigen::Matrix3d sigma_xy = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dx = src[i] - mu_x;
    sigma2_x += dx.squaredNorm();
    sigma_xy += (dst[i] - mu_y) * dx.transpose();
  }
  sigma2_x /= double(n);
  sigma_xy /= double(n);
  return umeyamaFromMoments(mu_x, mu_y, sigma2_x, sigma_xy, with_scale);
}

SimilarityTransform umeyamaFromMoments(const Eigen::Vector3d& mu_x, const Eigen::Vector3d& mu_y, double sigma2_x,
                                       const Eigen::Matrix3d& sigma_xy, bool with_scale) {
  if (!(sigma2_x > 0.0)) {
    throw std::invalid_argument("umeyamaAlignment: all estimated positions are identical");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Vector3d S(1.0, 1.0, 1.0);
  if (U.determinant() * V.determinant() < 0.0) S(2) = -1.0;

  SimilarityTransform T;
  T.R = U * S.asDiagonal() * V.transpose();
  T.scale = with_scale ? svd.singularValues().dot(S) / sigma2_x : 1.0;
  T.t = mu_y - T.scale * (T.R * mu_x);
  const Eigen::Vector3d& d = svd.singularValues();
  T.degenerate = !(d(1) > 1e-9 * d(0));
  return T;
}

StampedPose alignedPose(const SimilarityTransform& transform, const StampedPose& pose) {
  const Eigen::Quaterniond q_align(transform.R);
  return {pose.t, transform.apply(pose.p_w_b), (q_align * pose.q_w_b).normalized()};
}

Trajectory applyAlignment(const SimilarityTransform& transform, const Trajectory& trajectory) {
  Trajectory out;
  out.reserve(trajectory.size());
  for (const auto& pose : trajectory) out.push_back(alignedPose(transform, pose));
  return out;
}

}  // namespace balins::eval
