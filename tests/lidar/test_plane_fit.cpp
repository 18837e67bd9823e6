// Plane fits (eqs. 4-6): exact recovery, hand-computed thickness, the bias
// of the algebraic fit, its least-squares solution against a long-double one,
// degenerate input rejected with a status.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "lidar/plane_fit.h"

using namespace balins;

namespace {

// Four corners (+-1, +-1) at height z0 with offsets +e, -e, -e, +e: the
// offsets are orthogonal to 1, x and y, so the least-squares plane in z is
// z = z0 exactly, and the scatter has no x-z / y-z coupling.
std::vector<Eigen::Vector3d> saddle(double z0, double e) {
  return {{1, 1, z0 + e}, {1, -1, z0 - e}, {-1, 1, z0 - e}, {-1, -1, z0 + e}};
}

}  // namespace

TEST_CASE("both fits recover an exact plane", "[lidar][plane_fit]") {
  const Eigen::Vector3d n = Eigen::Vector3d(1, -2, 0.5).normalized();
  const double d = -3.0;
  const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 6; ++i) pts.push_back(-d * n + std::cos(i) * 2.0 * t1 + std::sin(1.7 * i) * t2);
  for (const auto method : {PlaneFitMethod::kAlgebraic, PlaneFitMethod::kTotalLeastSquares}) {
    const PlaneFitResult fit = fitPlane(pts.data(), 6, method);
    REQUIRE(fit.ok());
    const double sign = fit.plane.n.dot(n) > 0 ? 1.0 : -1.0;
    CHECK((sign * fit.plane.n - n).norm() < 1e-12);
    CHECK(sign * fit.plane.d == Approx(d).epsilon(1e-12));
    CHECK(fit.thickness < 1e-24);
  }
}

TEST_CASE("thickness (eq. 6) on a hand-computed case, and the algebraic fit's bias", "[lidar][plane_fit]") {
  const double z0 = 5.0, e = 0.1;
  const auto pts = saddle(z0, e);
  // TLS: scatter diag(1, 1, e^2) -> plane z = z0, Gamma = e^2.
  const PlaneFitResult tls = fitPlane(pts.data(), 4, PlaneFitMethod::kTotalLeastSquares);
  REQUIRE(tls.ok());
  CHECK(std::abs(tls.plane.n.z()) == Approx(1.0).epsilon(1e-12));
  CHECK(-tls.plane.d / tls.plane.n.z() == Approx(z0).epsilon(1e-12));
  CHECK(tls.thickness == Approx(e * e).epsilon(1e-12));
  CHECK(tls.max_abs_distance == Approx(e).epsilon(1e-12));  // every point e off the plane
  // Algebraic with origin 0: by symmetry m = (0, 0, mz), minimizing
  // sum (mz z_i + 1)^2 gives mz = -sum z_i / sum z_i^2 = -z0 / (z0^2 + e^2):
  // the plane z = z0 + e^2 / z0, Gamma = e^2 + e^4 / z0^2.
  const PlaneFitResult alg = fitPlane(pts.data(), 4, PlaneFitMethod::kAlgebraic, Eigen::Vector3d::Zero());
  REQUIRE(alg.ok());
  CHECK(-alg.plane.d / alg.plane.n.z() == Approx(z0 + e * e / z0).epsilon(1e-12));
  CHECK(alg.thickness == Approx(e * e + e * e * e * e / (z0 * z0)).epsilon(1e-12));
  CHECK(planeThickness(pts.data(), 4, alg.plane) == Approx(alg.thickness).epsilon(1e-15));
  CHECK(alg.max_abs_distance == Approx(e + e * e / z0).epsilon(1e-12));  // the points at z0 - e
}

TEST_CASE("degenerate neighbourhoods are rejected, never NaN", "[lidar][plane_fit]") {
  const std::vector<Eigen::Vector3d> collinear = {{1, 2, 3}, {2, 4, 6.0}, {3, 6, 9}, {4, 8, 12}, {5, 10, 15}};
  const std::vector<Eigen::Vector3d> repeated(5, Eigen::Vector3d(1, 2, 3));
  std::vector<Eigen::Vector3d> with_nan = saddle(5.0, 0.1);
  with_nan[2].y() = std::nan("");
  for (const auto method : {PlaneFitMethod::kAlgebraic, PlaneFitMethod::kTotalLeastSquares}) {
    CHECK(fitPlane(collinear.data(), 5, method).status == PlaneFitStatus::kDegenerate);
    CHECK(fitPlane(repeated.data(), 5, method).status == PlaneFitStatus::kDegenerate);
    CHECK(fitPlane(with_nan.data(), 4, method).status == PlaneFitStatus::kNonFinite);
    CHECK(fitPlane(collinear.data(), 2, method).status == PlaneFitStatus::kTooFewPoints);
  }
  // Nearly collinear (1 mm across a 4 m line): below the 1e-4 eigenvalue ratio.
  const std::vector<Eigen::Vector3d> thin = {{0, 0, 5}, {1, 0.001, 5}, {2, -0.001, 5}, {3, 0.001, 5}, {4, 0, 5}};
  CHECK(fitPlane(thin.data(), 5, PlaneFitMethod::kTotalLeastSquares).status == PlaneFitStatus::kDegenerate);
  // A plane through the algebraic fit's origin cannot be written A m = -1.
  const auto through_origin = saddle(0.0, 0.0);
  CHECK(fitPlane(through_origin.data(), 4, PlaneFitMethod::kAlgebraic).status == PlaneFitStatus::kDegenerate);
  CHECK(fitPlane(through_origin.data(), 4, PlaneFitMethod::kTotalLeastSquares).ok());
  // ... but with the origin off the plane it is fine.
  CHECK(fitPlane(through_origin.data(), 4, PlaneFitMethod::kAlgebraic, Eigen::Vector3d(0, 0, 3)).ok());
}

TEST_CASE("the algebraic fit solves A m = -1 in least squares to its rounding bound", "[lidar][plane_fit]") {
  // Noisy planes (sigma 2 cm) 5-100 m from the origin o, 5-11 points. The
  // reference m solves the normal equations M m = -b (M = A^T A, rows of A:
  // p_i - o) in long double, 2^11 times finer than double. The fit's error,
  // with u = eps / 2: forming M and b costs <= N u relative each, the refined
  // adjugate solve a few u; to first order |m - m_ref| / |m_ref| <=
  // kappa(M) (2 N + 3) u. The check allows (2 N + 3) kappa(M) eps, twice
  // that. A wrong adjugate entry or sign errs by O(1); without the
  // refinement step the error exceeds it.
  using Vector3l = Eigen::Matrix<long double, 3, 1>;
  using Matrix3l = Eigen::Matrix<long double, 3, 3>;
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto randomUnit = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized(); };
  const double eps = std::numeric_limits<double>::epsilon();
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int count = 5 + trial % 7;
    const Eigen::Vector3d origin =
        trial % 2 ? Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d center = origin + (5.0 + 95.0 * uniform(rng)) * randomUnit();
    const Eigen::Vector3d u = randomUnit();
    const Eigen::Vector3d v = u.cross(randomUnit()).normalized();
    const Eigen::Vector3d normal = u.cross(v);
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < count; ++i) {
      pts.push_back(center + gauss(rng) * u + gauss(rng) * v + 0.02 * gauss(rng) * normal);
    }
    const PlaneFitResult fit = fitPlane(pts.data(), count, PlaneFitMethod::kAlgebraic, origin);
    Matrix3l M = Matrix3l::Zero();
    Vector3l b = Vector3l::Zero();
    for (const Eigen::Vector3d& p : pts) {
      const Vector3l q = (p - origin).cast<long double>();
      M += q * q.transpose();
      b += q;
    }
    const Eigen::JacobiSVD<Matrix3l> svd(M);
    const auto kappa_M = static_cast<double>(svd.singularValues()(0) / svd.singularValues()(2));
    INFO("trial " << trial << ", " << count << " points, kappa(M) " << kappa_M);
    // The fit refuses a Frobenius condition above 1e12, which lies in
    // [kappa(M), 3 kappa(M)]; the drawn planes stay far below (~5e7).
    if (kappa_M > 1e12) {
      CHECK(fit.status == PlaneFitStatus::kDegenerate);
      continue;
    }
    if (3.0 * kappa_M > 1e12) continue;
    REQUIRE(fit.ok());
    const Vector3l m_ref = M.fullPivLu().solve(-b);
    // n = m / |m|, d = 1 / |m| - n^T o, so |m| = 1 / (d + n^T o).
    const Eigen::Vector3d m = fit.plane.n / (fit.plane.d + fit.plane.n.dot(origin));
    const auto error = static_cast<double>((m.cast<long double>() - m_ref).norm() / m_ref.norm());
    CHECK(error <= (2 * count + 3) * kappa_M * eps);
    ++compared;
  }
  CHECK(compared > 250);
}
