// Plane-point BA factor (paper eqs. 8-13 + time delay): finite-difference
// tests of every block at random states with 5..11 keyframes, the paper's
// Jacobian against the exact one, and bad input.
//
// Tolerance: checkJacobians uses central differences with h = 1e-6, so the
// truncation error is O(h^2 |r'''|) ~ 1e-12 x (lever arms ~ 10 m)^3 ~ 1e-9
// and the rounding error eps |r| / h ~ 1e-16 x 1e2 / 1e-6 ~ 1e-8 (|r| ~ 1e2
// here), both far below 1e-6 relative; a wrong sign gives a relative error
// of order 1.
#include <catch2/catch.hpp>

#include <random>

#include <Eigen/Eigenvalues>

#include "lidar/plane_point_ba_factor.h"
#include "lidar/same_plane_association.h"
#include "lidar_test_helpers.h"
#include "plane_cluster_scene.h"
#include "solver/numeric_jacobian.h"

using namespace balins;
using namespace balins::test;

namespace {

constexpr double kTolerance = 1e-6;

PlanePointBaFactor makeFactor(const Scene& s, PlaneFitMethod fit, BaJacobian jacobian, double sigma_gamma) {
  PlanePointBaOptions options;
  options.fit = fit;
  options.jacobian = jacobian;
  return PlanePointBaFactor(s.points_r, s.motions, s.newest, sigma_gamma, options);
}

// Gamma about a plane held constant (the paper's view of eq. 10): its
// derivative is what eqs. (11)-(13) compute.
class FixedPlaneThickness final : public Factor {
 public:
  FixedPlaneThickness(const Scene& s, const Plane& plane, double sigma)
      : Factor(1, [&] {
          std::vector<int> t(s.poses.size() + 1, 6);
          t.push_back(1);
          return t;
        }()),
        scene_(s),
        plane_(plane),
        sigma_(sigma) {}
  bool evaluate(const double* const* x, double* r, double** J) const override {
    const int n = static_cast<int>(scene_.poses.size());
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double e = plane_.distance(pointInWorld(x[i], x[n], x[n + 1][0], scene_.motions[i], scene_.points_r[i]));
      sum += e * e;
    }
    r[0] = sum / n / sigma_;
    return J == nullptr;  // residual only (used for numeric Jacobians)
  }

 private:
  const Scene& scene_;
  Plane plane_;
  double sigma_;
};

// Noise 3 cm and sigma_Gamma 1e-3 m^2: residuals ~1, Jacobians ~1e1..1e2.
constexpr double kNoise = 0.03;
constexpr double kSigmaGamma = 1e-3;

}  // namespace

TEST_CASE("BA factor residual is the whitened plane thickness of eq. (10)", "[lidar][ba_factor]") {
  std::mt19937 rng(3);
  const Scene s = makeScene(rng, 7, kNoise, 6);
  const auto pw = s.worldPoints();
  // Total least squares: Gamma = smallest eigenvalue of the scatter / N.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pw) c += p;
  c /= pw.size();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pw) C += (p - c) * (p - c).transpose();
  C /= pw.size();
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues()[0];
  double r = 0.0;
  const auto tls = makeFactor(s, PlaneFitMethod::kTotalLeastSquares, BaJacobian::kPaper, kSigmaGamma);
  REQUIRE(tls.evaluate(s.values().data(), &r, nullptr));
  CHECK(r == Approx(lambda_min / kSigmaGamma).epsilon(1e-9));

  // Algebraic: Gamma = |A m + 1|^2 / (N |m|^2), A rows p_i - o, m = argmin.
  const Eigen::Vector3d o = s.newestLidarCentre();
  Eigen::MatrixXd A(pw.size(), 3);
  for (std::size_t i = 0; i < pw.size(); ++i) A.row(i) = (pw[i] - o).transpose();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(pw.size());
  const Eigen::Vector3d m = A.colPivHouseholderQr().solve(-ones);
  const double gamma_alg = (A * m + ones).squaredNorm() / (pw.size() * m.squaredNorm());
  const auto alg = makeFactor(s, PlaneFitMethod::kAlgebraic, BaJacobian::kPaper, kSigmaGamma);
  REQUIRE(alg.evaluate(s.values().data(), &r, nullptr));
  CHECK(r == Approx(gamma_alg / kSigmaGamma).epsilon(1e-9));
  // The TLS plane is the thinnest one: the algebraic Gamma cannot be smaller.
  CHECK(gamma_alg >= lambda_min);
}

TEST_CASE("BA factor Jacobians match finite differences at random states, 5..11 keyframes",
          "[lidar][ba_factor]") {
  std::mt19937 rng(17);
  struct Variant {
    PlaneFitMethod fit;
    BaJacobian jacobian;
  };
  // The two exact variants: TLS with the paper's Jacobian (exact by the
  // envelope theorem) and the algebraic fit with the plane terms.
  const std::vector<Variant> exact_variants = {{PlaneFitMethod::kTotalLeastSquares, BaJacobian::kPaper},
                                               {PlaneFitMethod::kTotalLeastSquares, BaJacobian::kWithPlaneTerms},
                                               {PlaneFitMethod::kAlgebraic, BaJacobian::kWithPlaneTerms}};
  for (int N = 5; N <= 11; ++N) {
    for (int trial = 0; trial < 4; ++trial) {
      const int newest = trial % 2 == 0 ? N - 1 : trial % N;  // newest last (as built) and elsewhere
      const Scene s = makeScene(rng, N, kNoise, newest);
      for (const Variant& v : exact_variants) {
        const auto factor = makeFactor(s, v.fit, v.jacobian, kSigmaGamma);
        const JacobianCheck check = checkJacobians(factor, s.values(), s.manifolds());
        INFO("N = " << N << ", " << factor.typeName() << "\n" << check.report());
        CHECK(check.passed(kTolerance));
        REQUIRE(static_cast<int>(check.blocks.size()) == N + 2);
      }
    }
  }
}

TEST_CASE("BA factor: a wrong sign in any block fails the finite-difference check", "[lidar][ba_factor]") {
  std::mt19937 rng(5);
  const Scene s = makeScene(rng, 6, kNoise, 5);
  for (const BaJacobian jac : {BaJacobian::kPaper, BaJacobian::kWithPlaneTerms}) {
    const PlaneFitMethod fit =
        jac == BaJacobian::kPaper ? PlaneFitMethod::kTotalLeastSquares : PlaneFitMethod::kAlgebraic;
    const auto factor = makeFactor(s, fit, jac, kSigmaGamma);
    struct Flip {
      int block, begin, end;
      const char* what;
    };
    const std::vector<Flip> flips = {{0, 0, 3, "pose 0 position"},  {2, 3, 6, "pose 2 rotation"},
                                     {5, 0, 3, "newest position"},  {5, 3, 6, "newest rotation"},
                                     {6, 0, 3, "extrinsic position"}, {6, 3, 6, "extrinsic rotation"},
                                     {7, 0, 1, "time delay"}};
    for (const Flip& f : flips) {
      const SignFlippedFactor wrong(factor, f.block, f.begin, f.end);
      const JacobianCheck check = checkJacobians(wrong, s.values(), s.manifolds());
      INFO(factor.typeName() << ", flipped " << f.what << "\n" << check.report());
      CHECK_FALSE(check.passed(kTolerance));
      CHECK(check.blocks[f.block].relative_error > 0.1);
    }
  }
}

TEST_CASE("paper Jacobian vs exact: they differ by the plane terms only", "[lidar][ba_factor]") {
  std::mt19937 rng(29);
  for (int N = 5; N <= 11; N += 3) {
    const Scene s = makeScene(rng, N, kNoise, N - 1);
    const auto values = s.values();
    const auto manifolds = s.manifolds();

    SECTION("algebraic fit (A m = -1): the plane terms are non-zero") {
      const auto paper = makeFactor(s, PlaneFitMethod::kAlgebraic, BaJacobian::kPaper, kSigmaGamma);
      const auto exact = makeFactor(s, PlaneFitMethod::kAlgebraic, BaJacobian::kWithPlaneTerms, kSigmaGamma);
      Plane plane;
      double gamma = 0.0;
      REQUIRE(paper.planeThickness(values.data(), &gamma, &plane));
      const FixedPlaneThickness fixed(s, plane, kSigmaGamma);

      const auto J_paper = analyticJacobians(paper, values);
      const auto J_exact = analyticJacobians(exact, values);
      const auto N_full = numericJacobians(exact, values, manifolds);
      const auto N_fixed = numericJacobians(fixed, values, manifolds);
      double worst_paper_vs_full = 0.0;
      for (int b = 0; b < N + 2; ++b) {
        const double scale = std::max(N_full[b].norm(), 1.0);
        INFO("N = " << N << ", block " << b);
        // Paper = derivative with the plane held constant (eqs. 11-13).
        CHECK((J_paper[b] - N_fixed[b]).norm() / scale < kTolerance);
        // Exact = total derivative.
        CHECK((J_exact[b] - N_full[b]).norm() / scale < kTolerance);
        // Their difference is the plane-term derivative (refit minus fixed).
        const RowMajorMatrixXd plane_terms = N_full[b] - N_fixed[b];
        CHECK((J_exact[b] - J_paper[b] - plane_terms).norm() / scale < 2 * kTolerance);
        worst_paper_vs_full = std::max(worst_paper_vs_full, (J_paper[b] - N_full[b]).norm() / scale);
      }
      // ... and the paper's Jacobian fails the finite-difference test of
      // the full residual: with 3 cm thick planes the plane terms are
      // several orders above the 1e-6 tolerance.
      INFO("paper vs full finite differences: " << worst_paper_vs_full);
      CHECK(worst_paper_vs_full > 1e3 * kTolerance);
      const JacobianCheck check = checkJacobians(paper, values, manifolds);
      CHECK_FALSE(check.passed(kTolerance));
    }

    SECTION("total least squares: the plane terms vanish (envelope theorem)") {
      const auto paper = makeFactor(s, PlaneFitMethod::kTotalLeastSquares, BaJacobian::kPaper, kSigmaGamma);
      Plane plane;
      double gamma = 0.0;
      REQUIRE(paper.planeThickness(values.data(), &gamma, &plane));
      const FixedPlaneThickness fixed(s, plane, kSigmaGamma);
      const auto N_full = numericJacobians(paper, values, manifolds);
      const auto N_fixed = numericJacobians(fixed, values, manifolds);
      for (int b = 0; b < N + 2; ++b) {
        const double scale = std::max(N_full[b].norm(), 1.0);
        INFO("N = " << N << ", block " << b);
        CHECK((N_full[b] - N_fixed[b]).norm() / scale < kTolerance);
      }
      CHECK(checkJacobians(paper, values, manifolds).passed(kTolerance));
    }
  }
}

TEST_CASE("BA factor rejects bad construction input", "[lidar][ba_factor]") {
  const std::vector<Eigen::Vector3d> pts(5, Eigen::Vector3d(1, 2, 3));
  const std::vector<KeyframeMotion> motions(5);
  CHECK_THROWS_AS(PlanePointBaFactor(std::vector<Eigen::Vector3d>(2), std::vector<KeyframeMotion>(2), 0, 1.0),
                  std::invalid_argument);
  CHECK_THROWS_AS(PlanePointBaFactor(pts, std::vector<KeyframeMotion>(4), 0, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(PlanePointBaFactor(pts, motions, 5, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(PlanePointBaFactor(pts, motions, 0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(PlanePointBaFactor(pts, motions, 0, std::nan("")), std::invalid_argument);
  auto bad = pts;
  bad[2].x() = std::nan("");
  CHECK_THROWS_AS(PlanePointBaFactor(bad, motions, 0, 1.0), std::invalid_argument);
}

TEST_CASE("BA factor on degenerate points returns false, never NaN", "[lidar][ba_factor]") {
  // All keyframes at the identity; points collinear, then all repeated.
  const std::vector<double> identity = poseValue(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  const int N = 5;
  std::vector<const double*> values(N, identity.data());
  values.push_back(identity.data());
  const double t_d = 0.0;
  values.push_back(&t_d);
  std::vector<Eigen::Vector3d> collinear, repeated;
  for (int i = 0; i < N; ++i) {
    collinear.emplace_back(5.0 + i, 1.0 + 2.0 * i, 3.0);
    repeated.emplace_back(5.0, 1.0, 3.0);
  }
  for (const auto& pts : {collinear, repeated}) {
    for (const PlaneFitMethod fit : {PlaneFitMethod::kAlgebraic, PlaneFitMethod::kTotalLeastSquares}) {
      PlanePointBaOptions options;
      options.fit = fit;
      options.jacobian = BaJacobian::kWithPlaneTerms;
      const PlanePointBaFactor factor(pts, std::vector<KeyframeMotion>(N), N - 1, 1e-3, options);
      double r = 0.0;
      std::vector<double> J(6 * (N + 1) + 1, 0.0);
      std::vector<double*> jac;
      for (int i = 0; i <= N; ++i) jac.push_back(J.data() + 6 * i);
      jac.push_back(J.data() + 6 * (N + 1));
      CHECK_FALSE(factor.evaluate(values.data(), &r, jac.data()));
    }
  }
}

TEST_CASE("makePlanePointBaFactor takes the measurement's points, newest last, and its sigma", "[lidar][ba_factor]") {
  std::mt19937 rng(41);
  const Scene s = makeScene(rng, 6, kNoise, 5);
  SamePlaneMeasurement m;
  for (int i = 0; i < 6; ++i) m.points.push_back({i, s.points_r[i], 0.0});
  m.sigma_gamma = kSigmaGamma;
  const auto factor = makePlanePointBaFactor(m, s.motions);
  REQUIRE(factor->numBlocks() == 8);
  CHECK(factor->tangentSizes() == std::vector<int>{6, 6, 6, 6, 6, 6, 6, 1});
  CHECK(factor->sigmaGamma() == kSigmaGamma);
  const auto direct = makeFactor(s, PlaneFitMethod::kTotalLeastSquares, BaJacobian::kPaper, kSigmaGamma);  // the defaults
  double r1 = 0, r2 = 0;
  REQUIRE(factor->evaluate(s.values().data(), &r1, nullptr));
  REQUIRE(direct.evaluate(s.values().data(), &r2, nullptr));
  CHECK(r1 == r2);
}
