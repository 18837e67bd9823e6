// Per-point plane residuals with the plane as a landmark block: the
// visual-BA analogy of the same-plane measurement (paper IV.C-IV.E), beside
// the paper's one thickness residual per cluster (plane_point_ba_factor.h).
//
// One factor per point i of a same-plane measurement:
//   blocks (in this order):
//     0  IMU pose of the point's keyframe [p_w_b, q_w_b]  PoseManifold, tangent [dp, dphi]
//     1  extrinsic [p_b_r, q_b_r]                          PoseManifold, tangent [dp_br, dphi_rb]
//     2  time delay t_d (s)                                scalar
//     3  the cluster's plane [n, d_a] in w                 PlaneManifold (plane_manifold.h), tangent
//                                                          [dtheta_1, dtheta_2, dd]; flagged eliminated
//   residual (1): r_i = (n^T (p^w_i - a) + d_a) / sigma   (eq. 5, whitened)
//     p^w_i = R'_i (R_b_r p^ri + p_b_r) + p'_i             (eq. 8, t_d-moved pose: keyframe_motion.h)
//   sigma: the points' noise along the normal (m), sigmaEpsFromNeighbourhoods()
//     in same_plane_association.h (eq. 14's data), the same for every point
//     of a cluster.
// Jacobians (right perturbations; derivation in plane_landmark_factor.cpp).
// The plane's offset d_a is taken at an anchor a, a fixed point of the
// factor (the cluster's centroid when it is built), not at the world origin
// (d = d_a - n^T a). Why: a cluster spans a few decimetres and lies tens of
// metres from the origin; about the origin a tilt dtheta moves the plane at
// the points by |p| dtheta to first order and (n^T p) |dtheta|^2 / 2 to
// second, so the tilt and the offset are nearly collinear and the step that
// tilts a plane about its points is far from linear: LM then converges
// slowly (measured on an exact window: 88 iterations instead of ~10). About
// its centroid the second-order term is n^T (p - a) |dtheta|^2 / 2 ~ 0.
//
// Why: sum_i r_i^2 minimized over the plane is N Gamma / sigma^2 (Gamma of
// the total-least-squares fit, eq. 6): the maximum-likelihood cost of
// Gaussian point noise, linear in Gamma. Its Gauss-Newton Schur complement
// onto the states has the rank N - 3 curvature of N Gamma (up to terms of
// relative size Gamma / lambda_2, lambda_2 the smaller in-plane scatter
// eigenvalue), where the paper's Gamma / sigma_Gamma has a rank-1 J^T J.
//
// How the estimator adds a cluster to a Problem:
//   PlaneLandmarkCluster c = buildPlaneLandmark(m, motions, pose_values, extrinsic->values(),
//                                                t_d->values()[0], sigmaEpsFromNeighbourhoods(m, K, options));
//   if (!c.ok()) skip the measurement (degenerate fit at the current states);
//   auto plane = makePlaneBlock(c.blockValue());    // eliminated (Schur)
//   problem.addParameterBlock(plane);
//   for i: problem.addFactor(c.factors[i], {pose of m.points[i].keyframe, extrinsic, t_d, plane.get()}, huber);
// Each factor touches one eliminated block (its plane), as the Schur
// complement requires (normal_equations.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidar/keyframe_motion.h"
#include "lidar/plane_fit.h"
#include "solver/factor.h"

namespace balins {

struct SamePlaneMeasurement;

class PlaneLandmarkFactor final : public Factor {
 public:
  // p_r: the point in its keyframe's LiDAR frame; motion: that keyframe's
  // frozen velocity / angular rate / t_d_ref; sigma > 0 (m). Throws
  // std::invalid_argument on non-finite input or sigma <= 0.
  // anchor_w: the point a (w) the plane block's offset refers to.
  PlaneLandmarkFactor(const Eigen::Vector3d& p_r, const KeyframeMotion& motion, double sigma,
                      const Eigen::Vector3d& anchor_w);

  bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;
  std::string typeName() const override { return "lidar_plane_landmark_point"; }

  double sigma() const { return sigma_; }
  const Eigen::Vector3d& pointInLidar() const { return p_r_; }
  const Eigen::Vector3d& anchor() const { return anchor_w_; }

 private:
  Eigen::Vector3d p_r_;
  KeyframeMotion motion_;
  double sigma_;
  Eigen::Vector3d anchor_w_;
};

// A same-plane measurement as one plane landmark and its point factors.
struct PlaneLandmarkCluster {
  PlaneFitStatus status = PlaneFitStatus::kTooFewPoints;
  // The total-least-squares fit of the points in w at the given states (so
  // the plane's gradient is zero there), n^T p + d = 0, and the anchor of its
  // block (the points' centroid, on the plane).
  Plane plane_w;
  Eigen::Vector3d anchor_w = Eigen::Vector3d::Zero();
  // The plane block's initial value [n, d_a]: plane_w about anchor_w.
  Plane blockValue() const { return Plane{plane_w.n, plane_w.d + plane_w.n.dot(anchor_w)}; }
  double thickness = 0.0;  // Gamma of that fit, m^2 (eq. 6)
  double sigma = 0.0;      // m, every factor's whitening
  // factors[i] is the point measurement.points[i]; its blocks are
  // {pose of measurement.points[i].keyframe, extrinsic, t_d, plane}.
  std::vector<std::shared_ptr<PlaneLandmarkFactor>> factors;
  bool ok() const { return status == PlaneFitStatus::kOk; }
};

// motions[i] and pose_values[i] ([p_w_b, q_w_b], the block's current value)
// belong to measurement.points[i].keyframe; extrinsic: [p_b_r, q_b_r]; t_d in
// s; sigma > 0 (m). A degenerate fit is returned as a status (no factors);
// sizes that do not match or a bad sigma throw std::invalid_argument.
PlaneLandmarkCluster buildPlaneLandmark(const SamePlaneMeasurement& measurement,
                                        const std::vector<KeyframeMotion>& motions,
                                        const std::vector<const double*>& pose_values, const double* extrinsic,
                                        double t_d, double sigma, const PlaneFitOptions& fit_options = {});

}  // namespace balins
