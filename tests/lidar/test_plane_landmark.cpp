// Plane landmarks: the plane manifold, the per-point factor (Jacobians
// against central differences on the manifold, block by block, at random
// states), the cluster builder, and the point-noise sigma from the F2F
// neighbourhood thicknesses against a Monte Carlo.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "lidar/plane_landmark_factor.h"
#include "lidar/plane_manifold.h"
#include "lidar/same_plane_association.h"
#include "lidar_test_helpers.h"
#include "plane_cluster_scene.h"
#include "solver/numeric_jacobian.h"

using namespace balins;
using namespace balins::test;

namespace {

Eigen::Vector4d randomPlaneValue(std::mt19937& rng, double d_scale) {
  Eigen::Vector4d x;
  x.head<3>() = randomVector(rng, 1.0).normalized();
  x[3] = std::normal_distribution<double>(0.0, d_scale)(rng);
  return x;
}

// Tangent steps with |dtheta| up to ~2.5 rad (minus inverts plus below pi).
Eigen::Vector3d randomPlaneStep(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d delta(u(rng), u(rng), 5.0 * u(rng));
  delta.head<2>() *= 1.7;
  return delta;
}

}  // namespace

// Rounding: plus and minus are a few trigonometric and normalization steps
// on O(1) values, ~1e-15; 1e-12 allows the d offsets of O(10).
TEST_CASE("plane manifold: plus / minus round trip, unit normals, geodesic step", "[lidar][plane_landmark]") {
  const PlaneManifold m;
  std::mt19937 rng(11);
  std::vector<Eigen::Vector4d> xs;
  for (int k = 0; k < 3; ++k) {  // the axes (where the basis's reference axis switches) and d = 0
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    x[k] = k == 1 ? -1.0 : 1.0;
    xs.push_back(x);
  }
  for (int trial = 0; trial < 200; ++trial) xs.push_back(randomPlaneValue(rng, trial % 3 == 0 ? 0.0 : 10.0));
  for (const Eigen::Vector4d& x : xs) {
    const Eigen::Vector3d delta = randomPlaneStep(rng);
    Eigen::Vector4d y;
    Eigen::Vector3d back;
    m.plus(x.data(), delta.data(), y.data());
    CHECK(std::abs(y.head<3>().norm() - 1.0) < 1e-14);
    // The geodesic: the normal turns by |dtheta|.
    const double angle = std::atan2(x.head<3>().cross(y.head<3>()).norm(), x.head<3>().dot(y.head<3>()));
    CHECK(angle == Approx(delta.head<2>().norm()).epsilon(1e-12));
    m.minus(y.data(), x.data(), back.data());
    CHECK((back - delta).norm() < 1e-12);
    // x [+] (z [-] x) == z for an independent z (not antipodal to x).
    Eigen::Vector4d z = randomPlaneValue(rng, 10.0);
    if (z.head<3>().dot(x.head<3>()) < -0.99) z.head<3>() *= -1.0;
    Eigen::Vector3d dz;
    Eigen::Vector4d z2;
    m.minus(z.data(), x.data(), dz.data());
    m.plus(x.data(), dz.data(), z2.data());
    CHECK((z2 - z).norm() < 1e-12);
  }
  // Small steps (the series branches).
  const Eigen::Vector4d x(0.0, 0.6, 0.8, 2.0);
  const Eigen::Vector3d tiny(1e-10, -2e-10, 1e-9);
  Eigen::Vector4d y;
  Eigen::Vector3d back;
  m.plus(x.data(), tiny.data(), y.data());
  m.minus(y.data(), x.data(), back.data());
  CHECK((back - tiny).norm() < 1e-20 + 1e-6 * tiny.norm());
  Eigen::Vector3d zero;
  m.minus(x.data(), x.data(), zero.data());
  CHECK(zero.norm() == 0.0);
}

// d n' / d dtheta at 0 must be B(n) (the factors' plane Jacobians rely on
// it). Central differences with h = 1e-6: truncation h^2 |n'''| ~ 1e-12,
// rounding 1e-16 / h = 1e-10; 1e-8 fails a swapped or negated column (O(1)).
TEST_CASE("plane manifold: the tangent basis is orthonormal and is the plus Jacobian", "[lidar][plane_landmark]") {
  const PlaneManifold m;
  std::mt19937 rng(12);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector4d x = randomPlaneValue(rng, 5.0);
    const Eigen::Vector3d n = x.head<3>();
    const Eigen::Matrix<double, 3, 2> B = planeTangentBasis(n);
    CHECK((B.transpose() * B - Eigen::Matrix2d::Identity()).norm() < 1e-14);
    CHECK((B.transpose() * n).norm() < 1e-14);
    CHECK(B.col(0).cross(B.col(1)).dot(n) == Approx(1.0).epsilon(1e-14));  // right-handed [b1 b2 n]
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d delta = Eigen::Vector3d::Zero();
      Eigen::Vector4d yp, ym;
      delta[k] = h;
      m.plus(x.data(), delta.data(), yp.data());
      delta[k] = -h;
      m.plus(x.data(), delta.data(), ym.data());
      const Eigen::Vector4d column = (yp - ym) / (2.0 * h);
      Eigen::Vector4d expected = Eigen::Vector4d::Zero();
      if (k < 2) expected.head<3>() = B.col(k);
      if (k == 2) expected[3] = 1.0;
      CHECK((column - expected).norm() < 1e-8);
    }
  }
}

TEST_CASE("plane block: eliminated, on the plane manifold; bad planes rejected", "[lidar][plane_landmark]") {
  Plane plane;
  plane.n = Eigen::Vector3d(0, 0.6, 0.8);
  plane.d = -3.0;
  const auto block = makePlaneBlock(plane, "plane_7");
  CHECK(block->isEliminated());
  CHECK(block->ambientSize() == 4);
  CHECK(block->tangentSize() == 3);
  CHECK(planeFromValues(block->values()).n == plane.n);
  CHECK(planeFromValues(block->values()).d == plane.d);
  Plane bad = plane;
  bad.n *= 1.01;
  CHECK_THROWS_WITH(makePlaneBlock(bad, "plane_8"), Catch::Contains("plane_8") && Catch::Contains("unit normal"));
  bad = plane;
  bad.d = std::nan("");
  CHECK_THROWS_AS(makePlaneBlock(bad), std::invalid_argument);
}

namespace {

// Whitening of the factor tests: 2 cm; residuals O(1), Jacobian entries up
// to |p^w| / sigma ~ 1e3 (plane tilt), so scale_floor 1 is far below them.
constexpr double kSigma = 0.02;
constexpr double kLandmarkNoise = 0.03;
// numeric_jacobian.h: h = 1e-6; truncation h^2 |r'''| ~ 1e-12 (15 m)^3 / sigma ~
// 2e-7 and rounding eps |p^w| / (sigma h) ~ 1e-7 absolute against entries
// ~1e1..1e3: relative < 1e-7. 1e-6 fails a wrong sign or transpose (O(1)).
constexpr double kLandmarkTolerance = 1e-6;

std::vector<const Manifold*> landmarkManifolds() {
  return {poseManifold().get(), poseManifold().get(), scalarManifold().get(), planeManifold().get()};
}

std::vector<const double*> landmarkValues(const Scene& s, int i, const Eigen::Vector4d& plane) {
  return {s.poses[i].data(), s.extrinsic.data(), &s.t_d, plane.data()};
}

// An anchor near the scene's points: their centroid moved by ~0.5 m (a
// factor's anchor is a fixed point; any point must give exact Jacobians).
Eigen::Vector3d anchorNearScene(std::mt19937& rng, const Scene& s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : s.worldPoints()) c += p;
  return c / static_cast<double>(s.points_r.size()) + randomVector(rng, 0.5);
}

// A plane near the scene's points: the TLS fit tilted by ~0.1 rad and moved by ~0.2 m.
Eigen::Vector4d planeNearScene(std::mt19937& rng, const Scene& s) {
  const std::vector<Eigen::Vector3d> pw = s.worldPoints();
  const PlaneFitResult fit = fitPlane(pw.data(), static_cast<int>(pw.size()), PlaneFitMethod::kTotalLeastSquares);
  REQUIRE(fit.ok());
  Eigen::Vector4d x, y;
  setPlaneValues(fit.plane, x.data());
  const Eigen::Vector3d delta = randomVector(rng, 0.1).cwiseProduct(Eigen::Vector3d(1.0, 1.0, 2.0));
  PlaneManifold().plus(x.data(), delta.data(), y.data());
  return y;
}

}  // namespace

TEST_CASE("plane landmark factor: residual is the whitened point-plane distance of eqs. (5), (8)",
          "[lidar][plane_landmark]") {
  std::mt19937 rng(21);
  const Scene s = makeScene(rng, 6, kLandmarkNoise, 5);
  const Eigen::Vector4d plane = planeNearScene(rng, s);
  const Eigen::Vector3d anchor = anchorNearScene(rng, s);
  for (int i = 0; i < 6; ++i) {
    const PlaneLandmarkFactor f(s.points_r[i], s.motions[i], kSigma, anchor);
    double r = 0.0;
    REQUIRE(f.evaluate(landmarkValues(s, i, plane).data(), &r, nullptr));
    const Eigen::Vector3d p_w = pointInWorld(s.poses[i].data(), s.extrinsic.data(), s.t_d, s.motions[i], s.points_r[i]);
    CHECK(r == Approx((plane.head<3>().dot(p_w - anchor) + plane[3]) / kSigma).epsilon(1e-12));
  }
}

TEST_CASE("plane landmark factor: Jacobians match central differences at random states", "[lidar][plane_landmark]") {
  for (unsigned seed : {31u, 32u, 33u, 34u, 35u}) {
    std::mt19937 rng(seed);
    const Scene s = makeScene(rng, 7, kLandmarkNoise, 6);
    const Eigen::Vector4d plane = planeNearScene(rng, s);
    const Eigen::Vector3d anchor = anchorNearScene(rng, s);
    for (int i = 0; i < 7; ++i) {
      const PlaneLandmarkFactor f(s.points_r[i], s.motions[i], kSigma, anchor);
      const JacobianCheck check = checkJacobians(f, landmarkValues(s, i, plane), landmarkManifolds());
      INFO("seed " << seed << ", point " << i << "\n" << check.report());
      CHECK(check.passed(kLandmarkTolerance));
    }
  }
}

TEST_CASE("plane landmark factor: a wrong sign in any block fails the check", "[lidar][plane_landmark]") {
  std::mt19937 rng(36);
  const Scene s = makeScene(rng, 5, kLandmarkNoise, 4);
  const Eigen::Vector4d plane = planeNearScene(rng, s);
  const PlaneLandmarkFactor f(s.points_r[2], s.motions[2], kSigma, anchorNearScene(rng, s));
  struct Flip {
    int block, begin, end;
    const char* what;
  };
  const std::vector<Flip> flips = {{0, 0, 3, "pose position"},      {0, 3, 6, "pose rotation"},
                                   {1, 0, 3, "extrinsic position"}, {1, 3, 6, "extrinsic rotation"},
                                   {2, 0, 1, "time delay"},         {3, 0, 2, "plane normal"},
                                   {3, 2, 3, "plane offset"}};
  for (const Flip& flip : flips) {
    const SignFlippedFactor wrong(f, flip.block, flip.begin, flip.end);
    const JacobianCheck check = checkJacobians(wrong, landmarkValues(s, 2, plane), landmarkManifolds());
    INFO("flipped " << flip.what << "\n" << check.report());
    CHECK(check.blocks[flip.block].relative_error > 0.1);
  }
}

TEST_CASE("plane landmark factor rejects bad input", "[lidar][plane_landmark]") {
  const KeyframeMotion motion;
  const Eigen::Vector3d a = Eigen::Vector3d::Zero();
  CHECK_THROWS_WITH(PlaneLandmarkFactor(Eigen::Vector3d(1, 2, 3), motion, 0.0, a), Catch::Contains("sigma"));
  CHECK_THROWS_AS(PlaneLandmarkFactor(Eigen::Vector3d(1, 2, std::nan("")), motion, 0.02, a), std::invalid_argument);
  CHECK_THROWS_AS(PlaneLandmarkFactor(Eigen::Vector3d(1, 2, 3), motion, 0.02, Eigen::Vector3d::Constant(std::nan(""))),
                  std::invalid_argument);
  KeyframeMotion bad;
  bad.t_d_ref = std::nan("");
  CHECK_THROWS_AS(PlaneLandmarkFactor(Eigen::Vector3d(1, 2, 3), bad, 0.02, a), std::invalid_argument);
}

namespace {

SamePlaneMeasurement measurementOf(const Scene& s) {
  SamePlaneMeasurement m;
  m.query = 3;
  for (std::size_t i = 0; i < s.points_r.size(); ++i) m.points.push_back({static_cast<int>(i), s.points_r[i], 0.0});
  return m;
}

std::vector<const double*> poseValues(const Scene& s) {
  std::vector<const double*> v;
  for (const auto& p : s.poses) v.push_back(p.data());
  return v;
}

}  // namespace

TEST_CASE("buildPlaneLandmark: TLS plane of the points at the states, one factor per point in order",
          "[lidar][plane_landmark]") {
  std::mt19937 rng(41);
  const Scene s = makeScene(rng, 8, kLandmarkNoise, 7);
  const SamePlaneMeasurement m = measurementOf(s);
  const PlaneLandmarkCluster c = buildPlaneLandmark(m, s.motions, poseValues(s), s.extrinsic.data(), s.t_d, kSigma);
  REQUIRE(c.ok());
  REQUIRE(c.factors.size() == 8);
  CHECK(c.sigma == kSigma);
  const std::vector<Eigen::Vector3d> pw = s.worldPoints();
  const PlaneFitResult fit = fitPlane(pw.data(), 8, PlaneFitMethod::kTotalLeastSquares);
  CHECK(c.thickness == Approx(fit.thickness).epsilon(1e-12));
  CHECK(std::abs(c.plane_w.n.dot(fit.plane.n)) == Approx(1.0).epsilon(1e-12));
  Eigen::Vector4d plane;
  // The block value is the plane about the anchor, the points' centroid.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pw) centroid += p;
  CHECK((c.anchor_w - centroid / 8.0).norm() < 1e-12 * centroid.norm());
  CHECK(std::abs(c.blockValue().d) < 1e-12 * centroid.norm());  // the TLS plane passes through the centroid
  setPlaneValues(c.blockValue(), plane.data());
  // sum r_i^2 = N Gamma / sigma^2, and the plane's gradient sum r_i J_plane,i
  // is zero at the TLS plane (rounding: ~1e-16 x |r| |J| x N ~ 1e-11).
  double sum_r2 = 0.0, scale = 0.0;
  Eigen::RowVector3d plane_gradient = Eigen::RowVector3d::Zero();
  for (int i = 0; i < 8; ++i) {
    const std::vector<RowMajorMatrixXd> J = analyticJacobians(*c.factors[i], landmarkValues(s, i, plane));
    double r = 0.0;
    REQUIRE(c.factors[i]->evaluate(landmarkValues(s, i, plane).data(), &r, nullptr));
    // Factor i is point i (its residual at pose i).
    CHECK(r == Approx(c.plane_w.distance(pw[i]) / kSigma).margin(1e-9));
    sum_r2 += r * r;
    plane_gradient += r * J[3];
    scale += std::abs(r) * J[3].norm();
  }
  CHECK(sum_r2 == Approx(8 * fit.thickness / (kSigma * kSigma)).epsilon(1e-10));
  CHECK(plane_gradient.norm() < 1e-12 * scale + 1e-12);
}

TEST_CASE("buildPlaneLandmark: degenerate points give a status, bad sizes throw", "[lidar][plane_landmark]") {
  std::mt19937 rng(42);
  const Scene s = makeScene(rng, 5, kLandmarkNoise, 4);
  const SamePlaneMeasurement m = measurementOf(s);
  auto poses = poseValues(s);
  CHECK_THROWS_WITH(buildPlaneLandmark(m, s.motions, {poses[0]}, s.extrinsic.data(), s.t_d, kSigma),
                    Catch::Contains("query 3") && Catch::Contains("pose values"));
  CHECK_THROWS_AS(buildPlaneLandmark(m, std::vector<KeyframeMotion>(2), poses, s.extrinsic.data(), s.t_d, kSigma),
                  std::invalid_argument);
  CHECK_THROWS_AS(buildPlaneLandmark(m, s.motions, poses, s.extrinsic.data(), s.t_d, -1.0), std::invalid_argument);
  // Collinear points in w (identity states).
  SamePlaneMeasurement line;
  const std::vector<double> identity = poseValue(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  for (int i = 0; i < 5; ++i) line.points.push_back({i, Eigen::Vector3d(1.0 + i, 2.0 * i, 3.0), 0.0});
  const PlaneLandmarkCluster c = buildPlaneLandmark(line, std::vector<KeyframeMotion>(5),
                                                    std::vector<const double*>(5, identity.data()), identity.data(),
                                                    0.0, kSigma);
  CHECK(c.status == PlaneFitStatus::kDegenerate);
  CHECK(c.factors.empty());
}

namespace {

// The 4 corners and the centre of a square of half-side `half` (m) on the
// plane z = 0 of a local frame (in-plane scatter Lambda = 0.8 half^2 I),
// noise `sigma` along its normal, placed so that a sensor at the origin
// sees the centre at `range` (m) with incidence `incidence` (rad); in the
// sensor frame. With uniformly random positions instead, thin patches
// (small lambda_2) form a heavy tail: see the "figures" test case.
std::vector<Eigen::Vector3d> noisyPatch(std::mt19937& rng, double half, double sigma, double range, double incidence) {
  std::normal_distribution<double> off(0.0, sigma);
  const Eigen::Vector3d view(std::sin(incidence), 0.0, std::cos(incidence));
  const double xy[5][2] = {{-half, -half}, {half, -half}, {-half, half}, {half, half}, {0.0, 0.0}};
  std::vector<Eigen::Vector3d> points;
  for (const auto& q : xy) points.push_back(Eigen::Vector3d(q[0], q[1], off(rng)) + range * view);
  return points;
}

}  // namespace

// Monte Carlo of eq. (14)'s data: neighbourhood thicknesses of K = 5 points
// with noise sigma along the normal. K Gamma / sigma^2 ~ chi-square(K - 3)
// (first order), so one measurement's estimate sigma_hat^2 = K/(K-3) mean of
// M thicknesses has relative standard deviation sqrt(2 / ((K - 3) M)) = 0.38
// (M = 7) and the mean over T trials sqrt(2 / ((K - 3) M T)) = 0.0060
// (T = 4000). The TLS thickness is below the vertical least-squares residual
// (whose chi-square is exact) by a relative O(sigma^2 / (K lambda)) = 4e-4
// (lambda = 0.2 m^2, half-side 0.5 m). Tolerance: 4 standard deviations
// plus that bias, 2.5 %; a wrong K/(K-3) (e.g. K/(K-1)) is off by 50 %.
TEST_CASE("sigmaEpsFromNeighbourhoods: unbiased sigma^2 from TLS neighbourhood thicknesses (Monte Carlo)",
          "[lidar][plane_landmark][sigma]") {
  const int K = 5, M = 7, T = 4000;
  const double sigma = 0.02;
  SamePlaneOptions options;
  options.min_sigma_eps = 0.0;
  std::mt19937 rng(51);
  double sum_sigma2 = 0.0;
  for (int t = 0; t < T; ++t) {
    SamePlaneMeasurement m;
    for (int j = 0; j < M; ++j) {
      const std::vector<Eigen::Vector3d> patch = noisyPatch(rng, 0.5, sigma, 10.0, 0.5);
      const PlaneFitResult fit = fitPlane(patch.data(), K, PlaneFitMethod::kTotalLeastSquares);
      REQUIRE(fit.ok());
      m.points.push_back({j, patch[0], fit.thickness});
    }
    m.points.push_back({M, Eigen::Vector3d::Zero(), 0.0});  // the query point: no thickness, not counted
    const double s = sigmaEpsFromNeighbourhoods(m, K, options);
    sum_sigma2 += s * s;
  }
  const double mean = sum_sigma2 / T;
  INFO("mean sigma_hat^2 / sigma^2 = " << mean / (sigma * sigma));
  CHECK(mean / (sigma * sigma) == Approx(1.0).margin(0.025));
}

// The neighbourhood thickness of f2f_association.h is the algebraic fit's
// (A m = -1, origin at the sensor). Per patch, the second-order excess over
// TLS is Gamma^2 (1 + t^T Lambda^-1 t) / h^2 (same_plane_association.h; h the
// sensor's distance from the plane, t the in-plane offset of the sensor
// from the centroid, Lambda the in-plane scatter). Checked on a regular
// patch (4 corners and the centre of a 0.6 m square: Lambda = 0.072 I m^2)
// at 75 deg incidence and 10 m range, where the predicted excess is ~6 %
// (E[Gamma^2] / E[Gamma] = 0.8 sigma^2): the neglected terms are third
// order, relative O(excess, tilt) ~ 0.05, and the
// sampling error of the ratio of the two sums (both per patch, strongly
// correlated) is ~1 %: 15 % tolerance. (Random 5-point patches have a heavy
// tail of thin ones, small lambda_2, where the excess is much larger; the
// figures are printed by the "figures" test case.)
TEST_CASE("algebraic neighbourhood thickness: never below TLS, excess as predicted", "[lidar][plane_landmark][sigma]") {
  const int K = 5, T = 4000;
  const double sigma = 0.02, range = 10.0, incidence = 75.0 * M_PI / 180.0, half = 0.3;
  std::mt19937 rng(52);
  double excess = 0.0, predicted = 0.0, tls = 0.0;
  for (int t = 0; t < T; ++t) {
    const std::vector<Eigen::Vector3d> patch = noisyPatch(rng, half, sigma, range, incidence);
    const PlaneFitResult alg = fitPlane(patch.data(), K, PlaneFitMethod::kAlgebraic, Eigen::Vector3d::Zero());
    const PlaneFitResult fit = fitPlane(patch.data(), K, PlaneFitMethod::kTotalLeastSquares);
    REQUIRE(alg.ok());
    REQUIRE(fit.ok());
    CHECK(alg.thickness >= fit.thickness * (1.0 - 1e-12));
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : patch) c += p;
    c /= K;
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (const auto& p : patch) A += (p - c) * (p - c).transpose() / K;
    const Eigen::Matrix<double, 3, 2> B = planeTangentBasis(fit.plane.n);
    const Eigen::Matrix2d Lambda = B.transpose() * A * B;
    const double h = std::abs(fit.plane.distance(Eigen::Vector3d::Zero()));
    const Eigen::Vector2d offset = B.transpose() * (Eigen::Vector3d::Zero() - c);
    const double gamma = fit.thickness;
    excess += alg.thickness - gamma;
    predicted += gamma * gamma * (1.0 + offset.dot(Lambda.inverse() * offset)) / (h * h);
    tls += gamma;
  }
  INFO("measured excess " << excess / tls << ", predicted " << predicted / tls << " (relative to the TLS Gamma)");
  CHECK(excess / tls > 0.01);  // a real effect at this incidence
  CHECK(excess / predicted == Approx(1.0).margin(0.15));
}

TEST_CASE("sigmaEpsFromNeighbourhoods: fixed mode, floor, query point excluded, bad K",
          "[lidar][plane_landmark][sigma]") {
  SamePlaneMeasurement m;
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  m.points = {{0, o, 4e-4}, {1, o, 2e-4}, {2, o, 9.0}};
  SamePlaneOptions options;
  options.min_sigma_eps = 0.0;
  // mean of the first two = 3e-4; K = 5: sigma^2 = 5/2 * 3e-4.
  CHECK(sigmaEpsFromNeighbourhoods(m, 5, options) == Approx(std::sqrt(2.5 * 3e-4)).epsilon(1e-14));
  options.min_sigma_eps = 0.05;
  CHECK(sigmaEpsFromNeighbourhoods(m, 5, options) == 0.05);
  options.covariance = CovarianceMode::kFixed;
  options.sigma_eps = 0.01;
  CHECK(sigmaEpsFromNeighbourhoods(m, 5, options) == 0.01);
  CHECK_THROWS_WITH(sigmaEpsFromNeighbourhoods(m, 3, options), Catch::Contains("3 neighbours"));
}
