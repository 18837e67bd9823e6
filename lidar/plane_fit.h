// Plane fits used by the association and by the plane-point BA factor.
//
// Plane: n^T p + d = 0 with |n| = 1 (paper eq. 4); signed point distance
// eps = n^T p + d (eq. 5); plane thickness Gamma = 1/N sum eps_i^2 (eq. 6).
//
// Two fits:
//  - kAlgebraic: FF-LINS's least squares A m = -1 (rows of A: p_i - o, for an
//    origin o that is not on the plane: the sensor centre that saw the
//    points), then n = m / |m|, d = 1/|m| - n^T o. It minimizes sum
//    (m^T q_i + 1)^2, not Gamma, so Gamma is NOT stationary with respect to
//    (n, d): the paper's "tiny terms" (plane derivative) are non-zero.
//  - kTotalLeastSquares: centroid c and the eigenvector of the smallest
//    eigenvalue of the scatter; Gamma is then that eigenvalue, the minimum of
//    eq. (6) over all planes, and by the envelope theorem dGamma/d(n, d) = 0.
//
// Degenerate neighbourhoods (repeated points, collinear points, a plane
// through the origin of the algebraic fit, non-finite input) are rejected
// with a status, never returned as NaN.
#pragma once

#include <Eigen/Core>

namespace balins {

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit normal
  double d = 0.0;                                // n^T p + d = 0
  double distance(const Eigen::Vector3d& p) const { return n.dot(p) + d; }
};

enum class PlaneFitMethod { kAlgebraic, kTotalLeastSquares };
const char* toString(PlaneFitMethod method);

enum class PlaneFitStatus { kOk, kTooFewPoints, kNonFinite, kDegenerate };
const char* toString(PlaneFitStatus status);

struct PlaneFitOptions {
  // Rejects nearly collinear or repeated points. With the scatter
  // eigenvalues l0 <= l1 <= l2 (m^2), the test is the closed form
  // c2 / tr^2 > min_eigenvalue_ratio (tr = sum l, c2 = sum of pairwise
  // products), which equals l1 / l2 within a factor 9 (plane_fit.cpp): the
  // points must spread in two directions (1e-4 ~ second spread at least
  // ~1 % of the first, in standard deviation), and tr > min_spread^2.
  double min_eigenvalue_ratio = 1e-4;
  double min_spread = 1e-4;  // m, total standard deviation of the points
  // Algebraic fit only: rejects A^T A with condition number above this
  // (the plane passes through, or very near, the origin o).
  double max_condition = 1e12;
};

struct PlaneFitResult {
  PlaneFitStatus status = PlaneFitStatus::kTooFewPoints;
  Plane plane;
  double thickness = 0.0;  // Gamma of the fitted points, eq. (6)
  double max_abs_distance = 0.0;  // the largest |eps_i| of the fitted points, m
  bool ok() const { return status == PlaneFitStatus::kOk; }
};

// Fits a plane to points[0..count) (count >= 3). `origin` is used by the
// algebraic fit only.
PlaneFitResult fitPlane(const Eigen::Vector3d* points, int count, PlaneFitMethod method,
                        const Eigen::Vector3d& origin = Eigen::Vector3d::Zero(), const PlaneFitOptions& options = {});

// Gamma, eq. (6).
double planeThickness(const Eigen::Vector3d* points, int count, const Plane& plane);

}  // namespace balins
