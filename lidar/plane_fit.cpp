#include "lidar/plane_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace balins {

const char* toString(PlaneFitMethod method) {
  switch (method) {
    case PlaneFitMethod::kAlgebraic: return "algebraic";
    case PlaneFitMethod::kTotalLeastSquares: return "total_least_squares";
  }
  return "unknown";
}

const char* toString(PlaneFitStatus status) {
  switch (status) {
    case PlaneFitStatus::kOk: return "ok";
    case PlaneFitStatus::kTooFewPoints: return "too_few_points";
    case PlaneFitStatus::kNonFinite: return "non_finite";
    case PlaneFitStatus::kDegenerate: return "degenerate";
  }
  return "unknown";
}

namespace {

// Gamma (eq. 6) of points about plane, and the largest |eps_i| (count > 0).
double thicknessAndLargestDistance(const Eigen::Vector3d* points, int count, const Plane& plane,
                                   double* max_abs_distance) {
  double sum = 0.0;
  *max_abs_distance = 0.0;
  for (int i = 0; i < count; ++i) {
    const double eps = plane.distance(points[i]);  // eq. (5)
    sum += eps * eps;
    *max_abs_distance = std::max(*max_abs_distance, std::abs(eps));
  }
  return sum / count;  // eq. (6)
}

// Shape test on the centered scatter C (eigenvalues l0 <= l1 <= l2) without
// an eigen-decomposition: with tr = l0 + l1 + l2 and c2 = l0 l1 + l0 l2 + l1 l2
// (the sum of the principal 2x2 minors),
//   l2 <= tr <= 3 l2   and   l1 l2 <= c2 <= 3 l1 l2,
// so c2 / tr^2 lies in [l1 / (9 l2), 3 l1 / l2]: a scale-free measure of the
// second spread, within a factor 9 of l1 / l2. Collinear points give c2 ~ 0,
// repeated points tr ~ 0.
bool spreadsInTwoDirections(const Eigen::Matrix3d& C, const PlaneFitOptions& options) {
  const double tr = C.trace();
  const double c2 = C(0, 0) * C(1, 1) - C(0, 1) * C(0, 1) + C(0, 0) * C(2, 2) - C(0, 2) * C(0, 2) +
                    C(1, 1) * C(2, 2) - C(1, 2) * C(1, 2);
  return tr > options.min_spread * options.min_spread && c2 > options.min_eigenvalue_ratio * tr * tr;
}

}  // namespace

double planeThickness(const Eigen::Vector3d* points, int count, const Plane& plane) {
  if (count <= 0) return 0.0;
  double max_abs_distance;
  return thicknessAndLargestDistance(points, count, plane, &max_abs_distance);
}

PlaneFitResult fitPlane(const Eigen::Vector3d* points, int count, PlaneFitMethod method, const Eigen::Vector3d& origin,
                        const PlaneFitOptions& options) {
  PlaneFitResult result;
  if (count < 3) return result;  // kTooFewPoints
  if (!origin.allFinite()) {
    result.status = PlaneFitStatus::kNonFinite;
    return result;
  }
  // One pass: M = sum q q^T and b = sum q with q = p - origin (the normal
  // equations of the algebraic fit), from which the centered scatter is
  // C = M / N - c c^T, c = b / N. The cancellation costs ~eps |q|^2 / l1
  // relative (1e-10 for 100 m ranges and 1 cm spreads), ample for the shape
  // test; the TLS normal is computed from a centered second pass.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d q = points[i] - origin;
    M.noalias() += q * q.transpose();
    b += q;
  }
  if (!M.allFinite() || !b.allFinite()) {
    result.status = PlaneFitStatus::kNonFinite;
    return result;
  }
  const Eigen::Vector3d c = b / count;
  const Eigen::Matrix3d C = M / count - c * c.transpose();
  if (!spreadsInTwoDirections(C, options)) {
    result.status = PlaneFitStatus::kDegenerate;
    return result;
  }

  if (method == PlaneFitMethod::kTotalLeastSquares) {
    // Centered scatter, then the iterative solver: the normal is accurate to
    // machine precision (the factor's paper Jacobian, 2/N eps_i n^T, is first
    // order in n).
    const Eigen::Vector3d centroid = c + origin;
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d e = points[i] - centroid;
      S.noalias() += e * e.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S / count);
    result.plane.n = eig.eigenvectors().col(0).normalized();
    result.plane.d = -result.plane.n.dot(centroid);
  } else {
    // A m = -1: M m = -b, by the adjugate (3x3); condition number
    // |M|_F |M^-1|_F rejects a plane through (or near) the origin.
    const Eigen::Matrix3d adj = [&] {
      Eigen::Matrix3d a;
      a(0, 0) = M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1);
      a(0, 1) = M(0, 2) * M(2, 1) - M(0, 1) * M(2, 2);
      a(0, 2) = M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1);
      a(1, 0) = M(1, 2) * M(2, 0) - M(1, 0) * M(2, 2);
      a(1, 1) = M(0, 0) * M(2, 2) - M(0, 2) * M(2, 0);
      a(1, 2) = M(0, 2) * M(1, 0) - M(0, 0) * M(1, 2);
      a(2, 0) = M(1, 0) * M(2, 1) - M(1, 1) * M(2, 0);
      a(2, 1) = M(0, 1) * M(2, 0) - M(0, 0) * M(2, 1);
      a(2, 2) = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
      return a;
    }();
    const double det = M.row(0).dot(adj.col(0));
    if (!(std::abs(det) > 0.0) || !(M.norm() * adj.norm() < options.max_condition * std::abs(det))) {
      result.status = PlaneFitStatus::kDegenerate;
      return result;
    }
    Eigen::Vector3d m = -(adj * b) / det;
    // One step of iterative refinement: the adjugate's cancellations cost
    // ~kappa eps relative; the refined m is as accurate as a pivoted
    // factorization (the factor's finite-difference tests need it).
    m += adj * (-b - M * m) / det;
    const double m_norm = m.norm();
    if (!std::isfinite(m_norm) || m_norm <= 0.0) {
      result.status = PlaneFitStatus::kDegenerate;
      return result;
    }
    result.plane.n = m / m_norm;
    result.plane.d = 1.0 / m_norm - result.plane.n.dot(origin);
  }
  result.thickness = thicknessAndLargestDistance(points, count, result.plane, &result.max_abs_distance);
  result.status = std::isfinite(result.thickness) ? PlaneFitStatus::kOk : PlaneFitStatus::kNonFinite;
  return result;
}

}  // namespace balins
