#include "core/degeneracy_projection.h"

#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

namespace balins {

Eigen::MatrixXd degeneratePositionDirections(const Eigen::Matrix<double, 6, 6>& information, double ratio) {
  if (!(ratio > 0.0)) return Eigen::MatrixXd(3, 0);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(information.topLeftCorner<3, 3>());
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  int weak = 0;
  while (weak < 3 && !(ev[weak] >= ratio * ev[2])) ++weak;
  if (weak == 3) weak = 0;  // no information at all: nothing to project against (the window has no LiDAR factor)
  return eig.eigenvectors().leftCols(weak);
}

namespace {

Eigen::Matrix3d projectionOut(const Eigen::MatrixXd& directions) {
  if (directions.rows() != 3) throw std::invalid_argument("DegeneracyProjectedFactor: directions must have 3 rows");
  return Eigen::Matrix3d::Identity() - directions * directions.transpose();
}

}  // namespace

DegeneracyProjectedFactor::DegeneracyProjectedFactor(std::shared_ptr<const Factor> inner, std::vector<int> pose_blocks,
                                                     const Eigen::MatrixXd& directions)
    : Factor(inner->residualSize(), inner->tangentSizes()),
      inner_(std::move(inner)),
      is_pose_(inner_->numBlocks(), false),
      projection_(projectionOut(directions)) {
  for (int b : pose_blocks) {
    if (b < 0 || b >= inner_->numBlocks() || inner_->tangentSizes()[b] != 6) {
      throw std::invalid_argument("DegeneracyProjectedFactor: block " + std::to_string(b) + " is not a pose block of " +
                                  inner_->typeName());
    }
    is_pose_[b] = true;
  }
}

// J (rows x 6, row-major): its first three columns J_p become J_p P.
void DegeneracyProjectedFactor::projectJacobians(double** jacobians) const {
  if (!jacobians) return;
  for (int b = 0; b < numBlocks(); ++b) {
    if (!is_pose_[b] || !jacobians[b]) continue;
    Eigen::Map<RowMajorMatrixXd> J(jacobians[b], residualSize(), 6);
    J.leftCols<3>() = (J.leftCols<3>() * projection_).eval();
  }
}

bool DegeneracyProjectedFactor::evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  if (!inner_->evaluate(parameters, residuals, jacobians)) return false;
  projectJacobians(jacobians);
  return true;
}

bool DegeneracyProjectedFactor::evaluateWithCurvature(const double* const* parameters, double* residuals,
                                                      double** jacobians, double* curvature) const {
  if (!inner_->evaluateWithCurvature(parameters, residuals, jacobians, curvature)) return false;
  projectJacobians(jacobians);
  const int t = tangentDimension();
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(t, t);
  int offset = 0;
  for (int b = 0; b < numBlocks(); ++b) {
    if (is_pose_[b]) M.block<3, 3>(offset, offset) = projection_;
    offset += tangentSizes()[b];
  }
  Eigen::Map<Eigen::MatrixXd> C(curvature, t, t);
  C = (M.transpose() * C * M).eval();
  return true;
}

}  // namespace balins
