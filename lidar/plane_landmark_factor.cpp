#include "lidar/plane_landmark_factor.h"

#include <cmath>
#include <stdexcept>

#include "lidar/plane_manifold.h"
#include "lidar/same_plane_association.h"
#include "lidar/world_point.h"
#include "solver/manifold.h"

namespace balins {

// Jacobians of r = (n^T (p^w - a) + d_a) / sigma, right perturbations:
//   states: d r / d x = n^T (d p^w / d x) / sigma with d p^w / d x of
//     world_point.h (pose [I, -R [E u]x], extrinsic [R', -R' R_b_r [p^r]x],
//     t_d R' [omega]x u + v);
//   plane:  n' = Exp_n(B(n) dtheta) moves n by B(n) dtheta to first order
//     (plane_manifold.h), d_a' = d_a + dd:  d r / d dtheta = (p^w - a)^T B(n) / sigma,
//     d r / d dd = 1 / sigma.

PlaneLandmarkFactor::PlaneLandmarkFactor(const Eigen::Vector3d& p_r, const KeyframeMotion& motion, double sigma,
                                         const Eigen::Vector3d& anchor_w)
    : Factor(1, {6, 6, 1, 3}), p_r_(p_r), motion_(motion), sigma_(sigma), anchor_w_(anchor_w) {
  if (!(sigma_ > 0.0) || !std::isfinite(sigma_)) {
    throw std::invalid_argument("PlaneLandmarkFactor: sigma must be finite and > 0 m, got " + std::to_string(sigma_));
  }
  if (!p_r_.allFinite() || !anchor_w_.allFinite() || !motion_.v_w.allFinite() || !motion_.omega_b.allFinite() ||
      !std::isfinite(motion_.t_d_ref)) {
    throw std::invalid_argument("PlaneLandmarkFactor: non-finite point, anchor or keyframe motion");
  }
}

bool PlaneLandmarkFactor::evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Matrix3d R_wb = poseRotation(parameters[0]).normalized().toRotationMatrix();
  const Eigen::Matrix3d R_br = poseRotation(parameters[1]).normalized().toRotationMatrix();
  const DelayedPose moved = delayPose(R_wb, posePosition(parameters[0]), motion_, parameters[2][0]);
  const Eigen::Vector3d u = R_br * p_r_ + posePosition(parameters[1]);
  const Eigen::Vector3d q_w = moved.apply(u) - anchor_w_;  // p^w - a
  const Plane plane = planeFromValues(parameters[3]);
  const double inv_sigma = 1.0 / sigma_;
  residuals[0] = plane.distance(q_w) * inv_sigma;
  if (!std::isfinite(residuals[0])) return false;
  if (!jacobians) return true;

  const Eigen::RowVector3d g = plane.n.transpose() * inv_sigma;  // d r / d p^w
  if (jacobians[0] || jacobians[1] || jacobians[2]) {
    const WorldPointJacobian J = worldPointJacobian(R_wb, moved, R_br, p_r_, u, motion_);
    using Row6 = Eigen::Map<RowMajorMatrix<1, 6>>;
    if (jacobians[0]) Row6{jacobians[0]} = g * J.pose;
    if (jacobians[1]) Row6{jacobians[1]} = g * J.extrinsic;
    if (jacobians[2]) jacobians[2][0] = g.dot(J.time_delay);
  }
  if (jacobians[3]) {
    Eigen::Map<RowMajorMatrix<1, 3>> J(jacobians[3]);
    J.leftCols<2>() = q_w.transpose() * planeTangentBasis(plane.n) * inv_sigma;
    J(2) = inv_sigma;
  }
  return true;
}

PlaneLandmarkCluster buildPlaneLandmark(const SamePlaneMeasurement& measurement,
                                        const std::vector<KeyframeMotion>& motions,
                                        const std::vector<const double*>& pose_values, const double* extrinsic,
                                        double t_d, double sigma, const PlaneFitOptions& fit_options) {
  const std::size_t n = measurement.points.size();
  if (motions.size() != n || pose_values.size() != n) {
    throw std::invalid_argument("buildPlaneLandmark: measurement of query " + std::to_string(measurement.query) +
                                " has " + std::to_string(n) + " points but " + std::to_string(motions.size()) +
                                " motions and " + std::to_string(pose_values.size()) + " pose values");
  }
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("buildPlaneLandmark: sigma must be finite and > 0 m, got " + std::to_string(sigma));
  }
  const Eigen::Matrix3d R_br = poseRotation(extrinsic).normalized().toRotationMatrix();
  const Eigen::Vector3d p_br = posePosition(extrinsic);
  std::vector<Eigen::Vector3d> points_w(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d R_wb = poseRotation(pose_values[i]).normalized().toRotationMatrix();
    const DelayedPose moved = delayPose(R_wb, posePosition(pose_values[i]), motions[i], t_d);
    points_w[i] = moved.apply(R_br * measurement.points[i].p_r + p_br);
  }
  PlaneLandmarkCluster cluster;
  const PlaneFitResult fit = fitPlane(points_w.data(), static_cast<int>(n), PlaneFitMethod::kTotalLeastSquares,
                                      Eigen::Vector3d::Zero(), fit_options);
  cluster.status = fit.status;
  if (!fit.ok()) return cluster;
  cluster.plane_w = fit.plane;
  for (const Eigen::Vector3d& p : points_w) cluster.anchor_w += p;
  cluster.anchor_w /= static_cast<double>(n);
  cluster.thickness = fit.thickness;
  cluster.sigma = sigma;
  cluster.factors.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    cluster.factors.push_back(
        std::make_shared<PlaneLandmarkFactor>(measurement.points[i].p_r, motions[i], sigma, cluster.anchor_w));
  }
  return cluster;
}

}  // namespace balins
