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
  double sum = 0.0, largest = 0.0;
  for (int i = 0; i < count; ++i) {
    const double eps = plane.distance(points[i]);  // eq. (5)
    sum += eps * eps;
    largest = std::max(largest, std::abs(eps));
  }
  *max_abs_distance = largest;
  return sum / count;  // eq. (6)
}

// Sums over q = p - origin of q q^T (symmetric: six entries) and of q: the
// normal equations of the algebraic fit, and, divided by N, the moments from
// which the centered scatter follows. In scalars: the Eigen 3x3 expressions
// this replaces computed all nine entries and were not all inlined (GCC 12).
struct Moments {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  double x = 0, y = 0, z = 0;
  bool allFinite() const {
    return std::isfinite(xx) && std::isfinite(xy) && std::isfinite(xz) && std::isfinite(yy) && std::isfinite(yz) &&
           std::isfinite(zz) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
  }
};

Moments momentsAbout(const Eigen::Vector3d* points, int count, const Eigen::Vector3d& origin) {
  Moments s;
  for (int i = 0; i < count; ++i) {
    const double qx = points[i].x() - origin.x(), qy = points[i].y() - origin.y(), qz = points[i].z() - origin.z();
    s.xx += qx * qx;
    s.xy += qx * qy;
    s.xz += qx * qz;
    s.yy += qy * qy;
    s.yz += qy * qz;
    s.zz += qz * qz;
    s.x += qx;
    s.y += qy;
    s.z += qz;
  }
  return s;
}

// Shape test on the centered scatter C = M / N - c c^T, c = b / N
// (eigenvalues l0 <= l1 <= l2) without an eigen-decomposition: with
// tr = l0 + l1 + l2 and c2 = l0 l1 + l0 l2 + l1 l2 (the sum of the principal
// 2x2 minors),
//   l2 <= tr <= 3 l2   and   l1 l2 <= c2 <= 3 l1 l2,
// so c2 / tr^2 lies in [l1 / (9 l2), 3 l1 / l2]: a scale-free measure of the
// second spread, within a factor 9 of l1 / l2. Collinear points give c2 ~ 0,
// repeated points tr ~ 0. Computing C from the uncentered sums costs
// ~eps |q|^2 / l1 relative (2e-8 for 100 m ranges and 1 cm spreads), ample
// for this test.
bool spreadsInTwoDirections(const Moments& s, double inv_count, const PlaneFitOptions& options) {
  const double cx = s.x * inv_count, cy = s.y * inv_count, cz = s.z * inv_count;
  const double xx = s.xx * inv_count - cx * cx, xy = s.xy * inv_count - cx * cy, xz = s.xz * inv_count - cx * cz;
  const double yy = s.yy * inv_count - cy * cy, yz = s.yz * inv_count - cy * cz, zz = s.zz * inv_count - cz * cz;
  const double tr = xx + yy + zz;
  const double c2 = xx * yy - xy * xy + xx * zz - xz * xz + yy * zz - yz * yz;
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
  // One pass for the normal equations M m = -b of the algebraic fit and the
  // shape test; the TLS normal is computed from a centered second pass.
  const Moments s = momentsAbout(points, count, origin);
  if (!s.allFinite()) {
    result.status = PlaneFitStatus::kNonFinite;
    return result;
  }
  // The algebraic fit (the association's, ~20,000 per keyframe) and the
  // shape test multiply by reciprocals instead of dividing (one more
  // rounding, ~1 ulp): a division costs several products. The TLS path
  // keeps its divisions, so its values do not depend on this choice (the
  // sign of its eigenvector can flip with the last bit of the scatter).
  const double inv_count = 1.0 / count;
  if (!spreadsInTwoDirections(s, inv_count, options)) {
    result.status = PlaneFitStatus::kDegenerate;
    return result;
  }

  if (method == PlaneFitMethod::kTotalLeastSquares) {
    // Centered scatter, then the iterative solver: the normal is accurate to
    // machine precision (the factor's paper Jacobian, 2/N eps_i n^T, is first
    // order in n).
    const Eigen::Vector3d centroid = Eigen::Vector3d(s.x, s.y, s.z) / count + origin;
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d e = points[i] - centroid;
      S.noalias() += e * e.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S / count);
    result.plane.n = eig.eigenvectors().col(0).normalized();
    result.plane.d = -result.plane.n.dot(centroid);
  } else {
    // A m = -1: M m = -b, by the adjugate of the symmetric M (itself
    // symmetric); condition number |M|_F |adj M|_F / |det M| = |M|_F |M^-1|_F
    // rejects a plane through (or near) the origin.
    const double axx = s.yy * s.zz - s.yz * s.yz;
    const double axy = s.xz * s.yz - s.xy * s.zz;
    const double axz = s.xy * s.yz - s.xz * s.yy;
    const double ayy = s.xx * s.zz - s.xz * s.xz;
    const double ayz = s.xz * s.xy - s.xx * s.yz;
    const double azz = s.xx * s.yy - s.xy * s.xy;
    const double det = s.xx * axx + s.xy * axy + s.xz * axz;
    const double M_norm2 = s.xx * s.xx + s.yy * s.yy + s.zz * s.zz + 2.0 * (s.xy * s.xy + s.xz * s.xz + s.yz * s.yz);
    const double adj_norm2 = axx * axx + ayy * ayy + azz * azz + 2.0 * (axy * axy + axz * axz + ayz * ayz);
    const double condition_bound = options.max_condition * std::abs(det);
    if (!(std::abs(det) > 0.0) || !(std::sqrt(M_norm2) * std::sqrt(adj_norm2) < condition_bound)) {
      result.status = PlaneFitStatus::kDegenerate;
      return result;
    }
    const double inv_det = 1.0 / det;
    double mx = -(axx * s.x + axy * s.y + axz * s.z) * inv_det;
    double my = -(axy * s.x + ayy * s.y + ayz * s.z) * inv_det;
    double mz = -(axz * s.x + ayz * s.y + azz * s.z) * inv_det;
    // One step of iterative refinement on the residual r = -b - M m: the
    // adjugate's cancellations cost ~kappa eps relative; the refined m is as
    // accurate as a pivoted factorization (the factor's finite-difference
    // tests need it).
    const double rx = -s.x - (s.xx * mx + s.xy * my + s.xz * mz);
    const double ry = -s.y - (s.xy * mx + s.yy * my + s.yz * mz);
    const double rz = -s.z - (s.xz * mx + s.yz * my + s.zz * mz);
    mx += (axx * rx + axy * ry + axz * rz) * inv_det;
    my += (axy * rx + ayy * ry + ayz * rz) * inv_det;
    mz += (axz * rx + ayz * ry + azz * rz) * inv_det;
    const double m_norm = std::sqrt(mx * mx + my * my + mz * mz);
    if (!std::isfinite(m_norm) || m_norm <= 0.0) {
      result.status = PlaneFitStatus::kDegenerate;
      return result;
    }
    const double inv_m_norm = 1.0 / m_norm;
    result.plane.n = Eigen::Vector3d(mx * inv_m_norm, my * inv_m_norm, mz * inv_m_norm);
    result.plane.d = inv_m_norm - result.plane.n.dot(origin);
  }
  result.thickness = thicknessAndLargestDistance(points, count, result.plane, &result.max_abs_distance);
  result.status = std::isfinite(result.thickness) ? PlaneFitStatus::kOk : PlaneFitStatus::kNonFinite;
  return result;
}

}  // namespace balins
