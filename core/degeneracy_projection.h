// Degeneracy-aware LiDAR factors: the LiDAR information along a direction
// of motion that the scene does not constrain is removed, so that the
// direction rests on the IMU alone.
//
// Why: in a scene that is invariant along a direction (a corridor along its
// axis, a tunnel) a LiDAR factor still has a small Jacobian along it, from
// the noise of its plane's normal (n^T u for a free direction u), and that
// information is biased. A point-to-plane residual r = n^T (q - c) with
// a plane fitted to noisy neighbours has E[r (n^T u)] = (q - c)^T u var(n^T u):
// each query point is pulled towards its neighbours' centroid along u, and
// the neighbours lie on the denser side of the scan pattern (nearer the
// sensor on a grazing floor), so the pull is towards less motion; a plane
// landmark refitted with the query point among its points pulls the same
// way. Summed over a window's points it is an information of a few cm std
// along the corridor, which the window trades against the IMU's velocity,
// accelerometer bias and tilt (docs/measurements.md, "Degenerate scenes").
// The remedy is that of degeneracy-aware factors (Zhang et al. 2016's
// solution remapping, applied to the factors as Hinduja et al. 2019 do):
// the position columns of every pose block of a LiDAR factor are projected
// onto the constrained subspace, J_p <- J_p (I - V V^T), with V the
// world-frame directions in which the newest pose's LiDAR information
// (core/lidar_constraints.h newestPoseInformation) is weaker than
// FailureOptions::degeneracy_eigen_ratio of its strongest direction.
// Positions are additive world-frame perturbations (docs/design.md), so the
// projection is the same for every pose; the residual is unchanged, only the
// solve's linear model (and what the marginalization keeps of it) loses
// the direction. Only where the scene is truly invariant along V is the
// residual then consistent with it: projecting a direction the data do
// constrain lets it drift away from the residual's minimum (measured with
// a ratio of 1e-2: the robot sequences diverge). Internal to core/.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/factor.h"

namespace balins {

// World-frame position directions (columns, orthonormal) of the newest
// pose's LiDAR information `information` (6x6, [dp, dphi]) whose eigenvalue
// is below ratio x the largest of the position block; none when ratio <= 0.
Eigen::MatrixXd degeneratePositionDirections(const Eigen::Matrix<double, 6, 6>& information, double ratio);

// A factor whose Jacobians of the blocks `pose_blocks` (pose tangent
// [dp, dphi]) have their dp columns projected by P = I - V V^T; the
// curvature of a second-order factor becomes M^T C M with M the same
// projection over the whole tangent.
class DegeneracyProjectedFactor final : public Factor {
 public:
  DegeneracyProjectedFactor(std::shared_ptr<const Factor> inner, std::vector<int> pose_blocks,
                            const Eigen::MatrixXd& directions);

  bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;
  bool hasCurvature() const override { return inner_->hasCurvature(); }
  bool evaluateWithCurvature(const double* const* parameters, double* residuals, double** jacobians,
                             double* curvature) const override;
  std::string typeName() const override { return inner_->typeName(); }
  const Factor& inner() const { return *inner_; }

 private:
  void projectJacobians(double** jacobians) const;

  std::shared_ptr<const Factor> inner_;
  std::vector<bool> is_pose_;
  Eigen::Matrix3d projection_;  // I - V V^T
};

}  // namespace balins
