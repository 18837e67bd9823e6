#include "solver/pseudo_inverse.h"

#include <algorithm>

#include <Eigen/Eigenvalues>

namespace balins {

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double threshold) {
  if (A.rows() == 0) return A;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double limit = threshold * std::max(ev.maxCoeff(), 0.0);
  Eigen::VectorXd inv(ev.size());
  for (int i = 0; i < ev.size(); ++i) inv[i] = (ev[i] > limit && ev[i] > 0.0) ? 1.0 / ev[i] : 0.0;
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace balins
