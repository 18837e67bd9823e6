// The second-order term of the thickness cost (plane_thickness_curvature.h,
// PlanePointBaOptions::second_order_curvature): the closed-form Hessian of
// Gamma against central differences of its analytic gradient, the PSD
// projection, the factor's r d2r against central differences of its
// gradient J^T r block pair by block pair, and one 8-point cluster compared
// with the plane-landmark formulation (the check of thickness_curvature.py).
#include <catch2/catch.hpp>

#include <random>

#include <Eigen/Eigenvalues>

#include "lidar/plane_landmark_factor.h"
#include "lidar/plane_manifold.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/plane_thickness_curvature.h"
#include "lidar_test_helpers.h"
#include "plane_cluster_scene.h"
#include "solver/numeric_jacobian.h"

using namespace balins;
using namespace balins::test;

namespace {

// N points spread over +-2 m on a random plane through a random centre, noise `noise` along its normal.
std::vector<Eigen::Vector3d> randomCluster(std::mt19937& rng, int N, double noise) {
  const Eigen::Vector3d centre = randomVector(rng, 5.0);
  const Eigen::Vector3d n = randomVector(rng, 1.0).normalized();
  const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  std::uniform_real_distribution<double> along(-2.0, 2.0);
  std::normal_distribution<double> off(0.0, noise);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < N; ++i) p.push_back(centre + along(rng) * t1 + along(rng) * t2 + off(rng) * n);
  return p;
}

Eigen::VectorXd gradientAt(const std::vector<Eigen::Vector3d>& points) {
  ThicknessSecondOrder t;
  REQUIRE(thicknessSecondOrder(points.data(), static_cast<int>(points.size()), &t));
  return t.pointGradient();
}

}  // namespace

// d2Gamma/dp^2 against central differences of the analytic gradient 2/N eps_i n
// (itself checked against differences of Gamma below). h = 1e-6 m: the
// gradient is computed to ~eps |p| / |eps| relative (its eps_i are
// differences of ~10 m coordinates), ~1e-16 x 10 m absolute in eps_i, so the
// rounding of the quotient is ~1e-15 / h = 1e-9 against entries 2/N ~ 0.2;
// truncation h^2 |g'''| with g''' ~ (2/N) / lambda_2 ~ 0.1 is 1e-13.
// Tolerance 1e-7 relative (Frobenius). A wrong sign of the tilt term, a
// lambda_k - lambda_1 for lambda_1 - lambda_k, or w_ik without its eps_i
// u_k part fails by > 1e-3 (the eps_i u_k part is the smallest, relative
// ~sqrt(Gamma / lambda_2) ~ 1e-2 here).
TEST_CASE("thickness Hessian: closed form matches central differences of the gradient", "[lidar][curvature]") {
  std::mt19937 rng(61);
  for (int N = 4; N <= 11; ++N) {
    for (double noise : {0.005, 0.03}) {
      const std::vector<Eigen::Vector3d> p = randomCluster(rng, N, noise);
      ThicknessSecondOrder t;
      REQUIRE(thicknessSecondOrder(p.data(), N, &t));
      const Eigen::MatrixXd H = t.pointHessian(false);
      const double h = 1e-6;
      Eigen::MatrixXd H_fd(3 * N, 3 * N);
      Eigen::VectorXd g_fd(3 * N);
      for (int c = 0; c < 3 * N; ++c) {
        std::vector<Eigen::Vector3d> plus = p, minus = p;
        plus[c / 3][c % 3] += h;
        minus[c / 3][c % 3] -= h;
        H_fd.col(c) = (gradientAt(plus) - gradientAt(minus)) / (2.0 * h);
        const PlaneFitResult fp = fitPlane(plus.data(), N, PlaneFitMethod::kTotalLeastSquares);
        const PlaneFitResult fm = fitPlane(minus.data(), N, PlaneFitMethod::kTotalLeastSquares);
        g_fd[c] = (fp.thickness - fm.thickness) / (2.0 * h);
      }
      INFO("N = " << N << ", noise " << noise);
      CHECK((H - H_fd).norm() <= 1e-7 * H_fd.norm());
      CHECK((H - H.transpose()).norm() <= 1e-14 * H.norm());
      // eq. (12): rounding of Gamma (~1e-16 x 10 m x |eps|) / h against 2/N |eps|.
      CHECK((t.pointGradient() - g_fd).norm() <= 1e-6 * g_fd.norm());
      // lambda_1 of the eigen-solver is accurate to ~eps |A| = eps lambda_3 in absolute terms.
      CHECK(t.gamma == Approx(fitPlane(p.data(), N, PlaneFitMethod::kTotalLeastSquares).thickness)
                           .margin(1e-14 * t.eigenvalues[2]));
    }
  }
}

TEST_CASE("thickness Hessian: not defined without a unique plane", "[lidar][curvature]") {
  // Four corners of a square and their mirror images: isotropic in x-y, lambda_1 = lambda_2.
  std::vector<Eigen::Vector3d> p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  ThicknessSecondOrder t;
  CHECK_FALSE(thicknessSecondOrder(p.data(), 6, &t));
  CHECK_FALSE(thicknessSecondOrder(p.data(), 3, &t));
}

// Eigen-decompositions of <= 33-square matrices with entries O(1): ~1e-14.
TEST_CASE("PSD projection: PSD, identity on PSD input, nearest; the factored clamp equals the full one",
          "[lidar][curvature]") {
  std::mt19937 rng(62);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 3 + trial % 9;
    Eigen::MatrixXd L(n, n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) L(r, c) = n01(rng);
    const Eigen::MatrixXd psd = L.leftCols(n - 2) * L.leftCols(n - 2).transpose();  // rank-deficient PSD
    CHECK((projectToPsdCone(psd) - psd).norm() <= 1e-12 * psd.norm());
    const Eigen::MatrixXd indefinite = L + L.transpose();
    const Eigen::MatrixXd P = projectToPsdCone(indefinite);
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues();
    CHECK(ev.minCoeff() >= -1e-12 * ev.cwiseAbs().maxCoeff());
    CHECK((projectToPsdCone(P) - P).norm() <= 1e-12 * P.norm());  // idempotent
    // Nearest in Frobenius: the distance is the norm of the negative eigenvalues.
    const Eigen::VectorXd ev_in = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(indefinite).eigenvalues();
    CHECK((P - indefinite).norm() == Approx(ev_in.cwiseMin(0.0).norm()).epsilon(1e-10));
  }
  // The spectral form's clamp (dropping the nu_k terms) is the clamp of the full matrix.
  for (int N : {4, 5, 8, 11}) {
    const std::vector<Eigen::Vector3d> p = randomCluster(rng, N, 0.02);
    ThicknessSecondOrder t;
    REQUIRE(thicknessSecondOrder(p.data(), N, &t));
    const Eigen::MatrixXd full = projectToPsdCone(t.pointHessian(false));
    const Eigen::MatrixXd spectral = t.pointHessian(true);
    CHECK((full - spectral).norm() <= 1e-12 * full.norm());
    // mu_k, nu_k are eigenvalues of H (the 2 x 2 blocks' closed form).
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(t.pointHessian(false)).eigenvalues();
    for (double v : {t.mu[0], t.mu[1], t.nu[0], t.nu[1]}) CHECK((ev.array() - v).abs().minCoeff() < 1e-12);
  }
}

namespace {

constexpr double kThicknessNoise = 0.03;
constexpr double kThicknessSigmaGamma = 1e-3;

PlanePointBaFactor secondOrderFactor(const Scene& s) {
  PlanePointBaOptions options;
  options.fit = PlaneFitMethod::kTotalLeastSquares;
  options.second_order_curvature = true;
  return PlanePointBaFactor(s.points_r, s.motions, s.newest, kThicknessSigmaGamma, options);
}

// Gradient J^T r of the factor (T = 6N + 7) at the given block values.
Eigen::VectorXd gradientOf(const Factor& f, const std::vector<const double*>& values) {
  const std::vector<RowMajorMatrixXd> J = analyticJacobians(f, values);
  double r = 0.0;
  REQUIRE(f.evaluate(values.data(), &r, nullptr));
  Eigen::VectorXd g(f.tangentDimension());
  int offset = 0;
  for (const RowMajorMatrixXd& Jb : J) {
    g.segment(offset, Jb.cols()) = r * Jb.row(0).transpose();
    offset += static_cast<int>(Jb.cols());
  }
  return g;
}

// sum_i c_i J_i^T, J_i = n^T d p^w_i / d(states) (the landmark factor's
// Jacobian with the plane held at `plane` and sigma 1), mapped to the BA
// factor's tangent order: the chain-rule term sum_i (dGamma/dp_i)^T d p^w_i
// whose derivative is the dropped second derivative of p^w.
Eigen::VectorXd pointJacobianTerm(const Scene& s, const std::vector<const double*>& values,
                                  const Eigen::Vector4d& plane, const std::vector<double>& c) {
  const int N = static_cast<int>(s.poses.size());
  Eigen::VectorXd d = Eigen::VectorXd::Zero(6 * N + 7);
  for (int i = 0; i < N; ++i) {
    const PlaneLandmarkFactor f(s.points_r[i], s.motions[i], 1.0, Eigen::Vector3d::Zero());
    const std::vector<RowMajorMatrixXd> J = analyticJacobians(f, {values[i], values[N], values[N + 1], plane.data()});
    d.segment<6>(6 * i) += c[i] * J[0].row(0).transpose();
    d.segment<6>(6 * N) += c[i] * J[1].row(0).transpose();
    d[6 * N + 6] += c[i] * J[2](0, 0);
  }
  return d;
}

}  // namespace

// d(J^T r)/dx = J^T J + r d2r + (dropped): the dropped term is the
// derivative of sum_i (d(1/2 r^2)/dp_i)^T dp^w_i / dx with the point
// gradients frozen, computed here from the landmark factor's (separately
// checked) Jacobians, so the comparison is exact, block pair by block pair.
// h = 1e-6: the gradient (~1e2) is computed to ~1e-13 relative (eps_i from
// ~10 m coordinates, |eps| ~ 3 cm), so rounding / h ~ 1e-5 absolute; entries of
// J^T J + r d2r are ~1e2..1e4; truncation h^2 |g'''| (lever arms 10 m) ~1e-7.
// Tolerance 1e-5 relative per pair (floor 1e-4 of the whole matrix's norm
// for pairs that are nearly zero). A sign error in r d2r (comparable to
// J^T J here) or a transposed pair fails by O(1); leaving out the dropped
// term alone fails by 0.1-0.4 in the worst block pair (0.2-1 % of the whole
// matrix: Gauss-Newton-small, but not zero).
TEST_CASE("BA factor second-order term: J^T J + r d2r matches central differences of J^T r",
          "[lidar][curvature]") {
  for (unsigned seed : {71u, 72u, 73u}) {
    std::mt19937 rng(seed);
    const int N = 5 + static_cast<int>(seed % 3) * 3;  // 5, 8, 11
    const Scene s = makeScene(rng, N, kThicknessNoise, N - 1);
    const PlanePointBaFactor factor = secondOrderFactor(s);
    const std::vector<const double*> values = s.values();
    const std::vector<const Manifold*> manifolds = s.manifolds();
    Eigen::MatrixXd C;
    REQUIRE(factor.thicknessCurvature(values.data(), false, &C));
    const Eigen::VectorXd g0 = gradientOf(factor, values);
    Eigen::RowVectorXd J(factor.tangentDimension());
    double r = 0.0;
    {
      const std::vector<RowMajorMatrixXd> Jb = analyticJacobians(factor, values);
      int o = 0;
      for (const auto& b : Jb) {
        J.segment(o, b.cols()) = b.row(0);
        o += static_cast<int>(b.cols());
      }
      REQUIRE(factor.evaluate(values.data(), &r, nullptr));
    }
    const Eigen::MatrixXd model = J.transpose() * J + C;
    // Frozen point gradients: c_i = r / sigma_Gamma * 2/N eps_i at the TLS plane.
    Plane plane;
    double gamma = 0.0;
    REQUIRE(factor.planeThickness(values.data(), &gamma, &plane));
    Eigen::Vector4d plane_value;
    setPlaneValues(plane, plane_value.data());
    const std::vector<Eigen::Vector3d> pw = s.worldPoints();
    std::vector<double> c(N);
    for (int i = 0; i < N; ++i) c[i] = r / kThicknessSigmaGamma * 2.0 / N * plane.distance(pw[i]);

    const double h = 1e-6;
    Eigen::MatrixXd fd(model.rows(), model.cols()), fd_without_drop(model.rows(), model.cols());
    int col = 0;
    for (int b = 0; b < N + 2; ++b) {
      const Manifold& m = *manifolds[b];
      std::vector<double> shifted(m.ambientSize());
      std::vector<const double*> moved = values;
      moved[b] = shifted.data();
      for (int k = 0; k < m.tangentSize(); ++k, ++col) {
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(m.tangentSize());
        Eigen::VectorXd side[2], drop[2];
        for (int sgn = 0; sgn < 2; ++sgn) {
          delta[k] = sgn == 0 ? h : -h;
          m.plus(values[b], delta.data(), shifted.data());
          side[sgn] = gradientOf(factor, moved);
          drop[sgn] = pointJacobianTerm(s, moved, plane_value, c);
        }
        fd.col(col) = (side[0] - side[1] - (drop[0] - drop[1])) / (2.0 * h);
        fd_without_drop.col(col) = (side[0] - side[1]) / (2.0 * h);
      }
    }
    std::vector<int> offsets, sizes;
    for (int b = 0, o = 0; b < N + 2; o += factor.tangentSizes()[b], ++b) {
      offsets.push_back(o);
      sizes.push_back(factor.tangentSizes()[b]);
    }
    const double floor = 1e-4 * model.norm();
    double worst = 0.0, worst_without_drop = 0.0;
    for (int a = 0; a < N + 2; ++a) {
      for (int b = 0; b < N + 2; ++b) {
        const Eigen::MatrixXd ref = model.block(offsets[a], offsets[b], sizes[a], sizes[b]);
        const double scale = std::max(ref.norm(), floor);
        const double e = (fd.block(offsets[a], offsets[b], sizes[a], sizes[b]) - ref).norm() / scale;
        const double e0 = (fd_without_drop.block(offsets[a], offsets[b], sizes[a], sizes[b]) - ref).norm() / scale;
        INFO("seed " << seed << ", N = " << N << ", blocks " << a << ", " << b);
        CHECK(e < 1e-5);
        worst = std::max(worst, e);
        worst_without_drop = std::max(worst_without_drop, e0);
      }
    }
    INFO("worst pair error " << worst << "; without the dropped term " << worst_without_drop);
    CHECK(worst_without_drop > 1e-3);  // the dropped term is real, only small
    // The curvature's sign matters: -C is far from the differences.
    CHECK((fd - (J.transpose() * J - C)).norm() > 0.1 * model.norm());
    // The projected term (what the solver gets) is PSD and close to C where C is PSD.
    Eigen::MatrixXd C_psd;
    REQUIRE(factor.thicknessCurvature(values.data(), true, &C_psd));
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(C_psd).eigenvalues();
    CHECK(ev.minCoeff() >= -1e-12 * ev.maxCoeff());
  }
}

TEST_CASE("BA factor second-order term: option, evaluateWithCurvature and the algebraic fit's rejection",
          "[lidar][curvature]") {
  std::mt19937 rng(74);
  const Scene s = makeScene(rng, 7, kThicknessNoise, 6);
  const PlanePointBaFactor factor = secondOrderFactor(s);
  CHECK(factor.hasCurvature());
  CHECK(factor.typeName() == "lidar_plane_point_ba_total_least_squares_paper_second_order");
  const int T = factor.tangentDimension();
  REQUIRE(T == 6 * 7 + 7);
  std::vector<double> C(T * T, -1.0), J(T, 0.0);
  std::vector<double*> jac;
  for (int b = 0, o = 0; b < factor.numBlocks(); o += factor.tangentSizes()[b], ++b) jac.push_back(J.data() + o);
  double r = 0.0, r_plain = 0.0;
  REQUIRE(factor.evaluateWithCurvature(s.values().data(), &r, jac.data(), C.data()));
  REQUIRE(factor.evaluate(s.values().data(), &r_plain, nullptr));
  CHECK(r == r_plain);
  Eigen::MatrixXd C_psd;
  REQUIRE(factor.thicknessCurvature(s.values().data(), true, &C_psd));
  CHECK((Eigen::Map<Eigen::MatrixXd>(C.data(), T, T) - C_psd).norm() == 0.0);
  // The factor's Jacobians are unchanged by the option (and still exact).
  CHECK(checkJacobians(factor, s.values(), s.manifolds()).passed(1e-6));

  PlanePointBaOptions algebraic;
  algebraic.fit = PlaneFitMethod::kAlgebraic;
  algebraic.second_order_curvature = true;
  CHECK_THROWS_WITH(PlanePointBaFactor(s.points_r, s.motions, s.newest, kThicknessSigmaGamma, algebraic),
                    Catch::Contains("second_order_curvature needs fit = total_least_squares"));
  PlanePointBaOptions plain;
  plain.fit = PlaneFitMethod::kTotalLeastSquares;
  const PlanePointBaFactor gauss_newton(s.points_r, s.motions, s.newest, kThicknessSigmaGamma, plain);
  CHECK_FALSE(gauss_newton.hasCurvature());
}

// The check of thickness_curvature.py on one cluster: N = 8 points over
// +-2 m, noise 2 cm, each point moved along the plane normal by its own
// keyframe's position (identity rotations and extrinsic, no motion: the
// point offsets are the pose positions along n).
//  (b) The Gauss-Newton Schur complement of the per-point residuals onto the
//      offsets (plane eliminated) against the Hessian of min over the plane of
//      1/2 sum r_i^2 = N Gamma / (2 sigma^2): the Schur complement of the
//      exact Hessian equals it; Gauss-Newton drops r_i d2r_i/dtheta^2 =
//      -(eps_i - d) eps_i / sigma^2, so it has lambda_k where the exact one
//      has lambda_k - lambda_1: relative gap ~lambda_1 / lambda_2 (~2e-4).
//      Central differences of Gamma with h = 1e-4 m: truncation h^2 |Gamma''''|
//      ~ 1e-8 / lambda_2 relative, rounding eps Gamma / h^2 ~ 1e-11 against
//      2/N: far below the gap. Tolerance 3 lambda_1 / lambda_2.
//  (a) the thickness cost's curvature r d2r over the same offsets: N - 3
//      positive eigenvalues, 2 (tilts) negative ~ -2 lambda_1 / (N (lambda_k
//      - lambda_1)) relative to 2/N, one zero (the common offset); the
//      projected term keeps N - 3 full eigenvalues and two at the relative
//      size sqrt(lambda_1 / lambda_k) of the tilt-shear coupling (the
//      eps_i u_k part of w_ik) that the full-space clamp keeps; J^T J has rank 1.
TEST_CASE("one cluster: (b)'s Schur complement is the Hessian of N Gamma; (a)'s curvature has rank N - 3",
          "[lidar][curvature]") {
  const int N = 8;
  const double noise = 0.02;
  std::mt19937 rng(81);
  std::uniform_real_distribution<double> along(-2.0, 2.0);
  std::normal_distribution<double> off(0.0, noise);
  std::vector<Eigen::Vector3d> p_w;
  for (int i = 0; i < N; ++i) p_w.emplace_back(along(rng), along(rng), off(rng));
  const PlaneFitResult fit = fitPlane(p_w.data(), N, PlaneFitMethod::kTotalLeastSquares);
  REQUIRE(fit.ok());
  const Eigen::Vector3d n = fit.plane.n;
  ThicknessSecondOrder t;
  REQUIRE(thicknessSecondOrder(p_w.data(), N, &t));
  const double gap = t.eigenvalues[0] / t.eigenvalues[1];

  // Hessian of N Gamma / (2 sigma^2) along the normal offsets, by central differences of Gamma.
  const double sigma = noise;
  auto gammaAt = [&](const Eigen::VectorXd& z) {
    std::vector<Eigen::Vector3d> q = p_w;
    for (int i = 0; i < N; ++i) q[i] += z[i] * n;
    return fitPlane(q.data(), N, PlaneFitMethod::kTotalLeastSquares).thickness;
  };
  const double h = 1e-4;
  Eigen::MatrixXd H_true(N, N);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      Eigen::VectorXd ei = Eigen::VectorXd::Unit(N, i) * h, ej = Eigen::VectorXd::Unit(N, j) * h;
      H_true(i, j) = (gammaAt(ei + ej) - gammaAt(ei - ej) - gammaAt(ej - ei) + gammaAt(-ei - ej)) / (4 * h * h);
    }
  }
  H_true *= N / (2.0 * sigma * sigma);

  // (b): landmark factors at identity states; offsets = pose positions along n.
  const std::vector<double> identity = poseValue(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  const double t_d = 0.0;
  Eigen::Vector4d plane;
  setPlaneValues(fit.plane, plane.data());
  Eigen::MatrixXd Jz = Eigen::MatrixXd::Zero(N, N), Jplane(N, 3);
  for (int i = 0; i < N; ++i) {
    const PlaneLandmarkFactor f(p_w[i], KeyframeMotion{}, sigma, Eigen::Vector3d::Zero());
    const std::vector<RowMajorMatrixXd> J =
        analyticJacobians(f, {identity.data(), identity.data(), &t_d, plane.data()});
    Jz(i, i) = J[0].leftCols<3>().row(0).dot(n);
    Jplane.row(i) = J[3].row(0);
  }
  const Eigen::MatrixXd Hzz = Jz.transpose() * Jz, Hzp = Jz.transpose() * Jplane, Hpp = Jplane.transpose() * Jplane;
  const Eigen::MatrixXd schur = Hzz - Hzp * Hpp.inverse() * Hzp.transpose();
  INFO("lambda_1 / lambda_2 = " << gap << ", |S_b - H| / |H| = " << (schur - H_true).norm() / H_true.norm());
  CHECK((schur - H_true).norm() <= 3.0 * gap * H_true.norm());
  CHECK((schur - H_true).norm() > 0.0);

  // (a): the thickness factor over the same states (points given in r = b = w).
  std::vector<const double*> values(N, identity.data());
  values.push_back(identity.data());
  values.push_back(&t_d);
  PlanePointBaOptions options;
  options.fit = PlaneFitMethod::kTotalLeastSquares;
  options.second_order_curvature = true;
  const double sigma_gamma = std::sqrt(2.0) * sigma * sigma;  // eq. (7): Sigma = 2 sigma^4
  const PlanePointBaFactor thickness(p_w, std::vector<KeyframeMotion>(N), N - 1, sigma_gamma, options);
  Eigen::MatrixXd C, C_psd;
  REQUIRE(thickness.thicknessCurvature(values.data(), false, &C));
  REQUIRE(thickness.thicknessCurvature(values.data(), true, &C_psd));
  const int T = thickness.tangentDimension();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(T, N);  // pose i position along n
  for (int i = 0; i < N; ++i) S.block<3, 1>(6 * i, i) = n;
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S.transpose() * C * S).eigenvalues();
  const Eigen::VectorXd ev_psd =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S.transpose() * C_psd * S).eigenvalues();
  double r = 0.0;
  REQUIRE(thickness.evaluate(values.data(), &r, nullptr));
  const double full = 2.0 / N * r / sigma_gamma;  // r d2r along a free normal offset
  INFO("r d2r eigenvalues / (2/N r / sigma_Gamma): " << (ev / full).transpose());
  INFO("projected: " << (ev_psd / full).transpose());
  for (int k = 3; k < N; ++k) CHECK(ev[k] == Approx(full).epsilon(1e-9));  // N - 3 free offsets
  CHECK(std::abs(ev[2]) < 1e-12 * full);                                   // the common offset
  for (int k = 0; k < 2; ++k) {                                            // the tilts: slightly negative
    CHECK(ev[k] < 0.0);
    CHECK(-ev[k] <= 2.0 * gap * full);
  }
  for (int k = 3; k < N; ++k) CHECK(ev_psd[k] == Approx(full).epsilon(1e-9));
  CHECK(std::abs(ev_psd[0]) < 1e-12 * full);
  for (int k = 1; k < 3; ++k) CHECK(ev_psd[k] <= 3.0 * std::sqrt(gap) * full);
  // J^T J of the thickness residual along the offsets: rank 1.
  const std::vector<RowMajorMatrixXd> Jb = analyticJacobians(thickness, values);
  Eigen::RowVectorXd Jrow(T);
  for (int b = 0, o = 0; b < N + 2; o += static_cast<int>(Jb[b].cols()), ++b)
    Jrow.segment(o, Jb[b].cols()) = Jb[b].row(0);
  const Eigen::VectorXd ev_gn =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S.transpose() * Jrow.transpose() * Jrow * S).eigenvalues();
  CHECK(ev_gn[N - 2] < 1e-12 * ev_gn[N - 1]);
  const double trace_ratio = (S.transpose() * (Jrow.transpose() * Jrow + C) * S).trace() / ev_gn.sum();
  INFO("trace (J^T J + r d2r) / trace J^T J = " << trace_ratio << " (thickness_curvature.py: 3.5 for seed 1)");
  CHECK(trace_ratio > 2.0);
}
