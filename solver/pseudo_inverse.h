// Pseudo-inverse of a symmetric positive semi-definite matrix through its
// eigen-decomposition: eigenvalues at or below threshold * (largest) are
// treated as zero (null directions: a gauge, an unobserved landmark
// direction), so their inverse is 0 instead of a huge number.
#pragma once

#include <Eigen/Core>

namespace balins {

// A is symmetrized first ((A + A^T) / 2); an empty A returns empty.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double threshold);

}  // namespace balins
