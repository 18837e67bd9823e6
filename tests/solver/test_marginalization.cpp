// Marginalization: exact on linear-Gaussian problems; on a nonlinear problem
// the prior reproduces the marginal cost and its gradient at the
// linearization point.
#include <catch2/catch.hpp>

#include <random>

#include "solver/levenberg_marquardt.h"
#include "solver/marginalization.h"
#include "solver/numeric_jacobian.h"
#include "solver_test_factors.h"

using namespace balins;
using namespace balins::testing;

namespace {

// r x c standard normal entries.
Eigen::MatrixXd randomMatrix(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = n(rng);
  return m;
}

SolverOptions tight() {
  SolverOptions o;
  o.max_iterations = 100;
  o.function_tolerance = 0.0;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-15;
  return o;
}

// Chain of 6 Euclidean 2-vectors with random linear factors: a unary factor on
// x0, pairs (i, i+1), and (0, 2), (1, 3), (2, 4) for fill.
struct LinearChain {
  Problem problem;
  std::vector<ParameterBlock*> x;
  explicit LinearChain(unsigned seed) {
    std::mt19937 rng(seed);
    auto randm = [&](int r, int c) { return randomMatrix(rng, r, c); };
    for (int i = 0; i < 6; ++i)
      x.push_back(problem.addParameterBlock(ParameterBlock::euclidean(randm(2, 1), "x" + std::to_string(i))));
    problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{randm(2, 2)}, randm(2, 1)), {x[0]});
    std::vector<std::pair<int, int>> pairs{{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {0, 2}, {1, 3}, {2, 4}};
    for (auto [a, b] : pairs)
      problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{randm(3, 2), randm(3, 2)}, randm(3, 1)),
                        {x[a], x[b]});
  }
};

}  // namespace

// Linear-Gaussian: marginalization is exact block elimination, so the reduced
// problem has the same minimizer and (with the prior's cost offset) the same
// minimum. Differences are rounding on a system of condition ~1e3: 1e-9.
TEST_CASE("marginalization of a linear-Gaussian problem is exact", "[marginalization]") {
  LinearChain full(21);
  const SolverSummary s_full = solve(full.problem, tight());
  REQUIRE(s_full.converged());

  for (bool fej_shift : {false, true}) {
    LinearChain reduced(21);
    if (fej_shift) {
      // A kept block with a linearization point away from its value: the
      // gradient shift g0 = g - H (x [-] x0) must keep the prior exact.
      reduced.x[2]->setLinearizationPoint(Eigen::Vector2d(0.7, -1.3).eval().data());
    }
    const MarginalizationResult m = marginalize(reduced.problem, {reduced.x[0], reduced.x[1]});
    REQUIRE(m.prior);
    CHECK(m.kept_blocks == std::vector<ParameterBlock*>{reduced.x[2], reduced.x[3]});
    CHECK(m.rank == 4);
    CHECK(m.num_marginalized_factors == 5);
    CHECK(reduced.problem.numParameterBlocks() == 4);
    // Linearization points are the caller's policy: marginalize() sets none.
    CHECK_FALSE(reduced.x[3]->hasLinearizationPoint());
    const SolverSummary s = solve(reduced.problem, tight());
    INFO(s.report());
    REQUIRE(s.converged());
    for (int i = 2; i < 6; ++i) {
      INFO("block " << i << " fej_shift " << fej_shift);
      CHECK((reduced.x[i]->vector() - full.x[i]->vector()).norm() <= 1e-9 * (1.0 + full.x[i]->vector().norm()));
    }
    CHECK(std::abs(s.final_cost + m.prior->costOffset() - s_full.final_cost) <= 1e-9 * s_full.final_cost);
  }
}

TEST_CASE("marginalization: the prior factor's Jacobian is J at the linearization point", "[marginalization]") {
  // On a pose block the residual r0 + J (x [-] x0) has derivative J Jr^-1(x [-] x0);
  // at x0 that is J, which is where the solver evaluates it (FEJ).
  auto pose = ParameterBlock::pose(Eigen::Vector3d(1, 2, 3), quatExp(Eigen::Vector3d(0.3, -0.2, 0.5)));
  auto v = ParameterBlock::euclidean(Eigen::Vector3d(0.1, 0.2, 0.3));
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd J(9, 9);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) J(i, j) = n(rng);
  Eigen::VectorXd x0(10);
  x0 << pose->vector(), v->vector();
  const MarginalizationPrior prior({pose.get(), v.get()}, x0, J, Eigen::VectorXd::Ones(9), 0.0);
  const JacobianCheck check = checkJacobians(prior, {pose.get(), v.get()});
  INFO(check.report());
  CHECK(check.passed(1e-6));
  // Away from x0 on the rotation the returned J is (by design) not the derivative.
  const double d[6] = {0, 0, 0, 0.4, 0.2, -0.3};
  pose->plus(d);
  CHECK_FALSE(checkJacobians(prior, {pose.get(), v.get()}).passed(1e-6));
}

namespace {

// Nonlinear problem: 3 poses, 8 landmarks, point observations; pose0 and
// landmark 0 are marginalized.
struct NonlinearScene {
  Problem problem;
  std::vector<ParameterBlock*> poses, landmarks;
  explicit NonlinearScene(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 3; ++i)
      poses.push_back(problem.addParameterBlock(ParameterBlock::pose(
          Eigen::Vector3d(i, 0.3 * n(rng), 0.1 * n(rng)), quatExp(Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 0.4 * i)))));
    for (int j = 0; j < 8; ++j) {
      landmarks.push_back(problem.addParameterBlock(
          ParameterBlock::euclidean(Eigen::Vector3d(3 * n(rng), 3 * n(rng), 1 + n(rng)))));
      for (int i = 0; i < 3; ++i) {
        if ((i + j) % 4 == 3) continue;
        const Eigen::Vector3d z(n(rng), n(rng), n(rng));
        problem.addFactor(std::make_shared<PointObservationFactor>(z, 0.5), {poses[i], landmarks[j]});
      }
    }
    problem.addFactor(std::make_shared<RelativePoseFactor>(Eigen::Vector3d(1, 0, 0), Eigen::Quaterniond::Identity(), 0.3),
                      {poses[0], poses[1]});
  }
};

// phi(x_k) = min over the dropped blocks of the cost of the factors touching
// them, with the kept blocks held at their current values.
double marginalCost(Problem& problem, const std::vector<FactorId>& factors, const std::vector<ParameterBlock*>& drop) {
  std::vector<bool> was_fixed;
  for (const auto& b : problem.parameterBlocks()) {
    was_fixed.push_back(b->isFixed());
    if (std::find(drop.begin(), drop.end(), b.get()) == drop.end()) b->setFixed(true);
  }
  const SolverSummary s = solve(problem, tight());
  REQUIRE(s.termination != TerminationReason::kInitialCostFailed);
  for (std::size_t i = 0; i < was_fixed.size(); ++i) problem.parameterBlocks()[i]->setFixed(was_fixed[i]);
  double c = 0.0;
  for (FactorId id : factors) c += 0.5 * problem.squaredResidualNorm(id);
  return c;
}

}  // namespace

TEST_CASE("marginalization of a nonlinear problem: prior cost and gradient at the linearization point",
          "[marginalization]") {
  NonlinearScene scene(31);
  const std::vector<ParameterBlock*> drop{scene.poses[0], scene.landmarks[0]};
  std::vector<FactorId> touching;
  for (const FactorEntry& f : scene.problem.factors())
    if (std::find_first_of(f.blocks.begin(), f.blocks.end(), drop.begin(), drop.end()) != f.blocks.end())
      touching.push_back(f.id);
  // Put the dropped blocks at their conditional optimum, so phi(x0) is the
  // cost of the touching factors now.
  const double phi0 = marginalCost(scene.problem, touching, drop);

  MarginalizationOptions mo;
  mo.apply_to_problem = false;
  const MarginalizationResult m = marginalize(scene.problem, drop, mo);
  REQUIRE(m.prior);
  std::vector<const double*> values;
  for (ParameterBlock* b : m.kept_blocks) values.push_back(b->values());
  Eigen::VectorXd r(m.prior->residualSize());
  REQUIRE(m.prior->evaluate(values.data(), r.data(), nullptr));
  // At the conditional optimum the quadratic model is exact in value.
  CHECK(0.5 * r.squaredNorm() + m.prior->costOffset() == Approx(phi0).epsilon(1e-10));

  // Gradient: prior J^T r0 vs central differences of phi on the kept blocks'
  // manifolds. h = 1e-4: truncation O(h^2 phi''') ~ 1e-8 relative; phi is
  // solved to a gradient of 1e-14, so its error is far below that. 1e-5.
  const Eigen::VectorXd g_prior = m.prior->jacobian().transpose() * m.prior->residualAtLinearizationPoint();
  Eigen::VectorXd g_fd(g_prior.size());
  const double h = 1e-4;
  int k = 0;
  for (ParameterBlock* b : m.kept_blocks) {
    for (int t = 0; t < b->tangentSize(); ++t, ++k) {
      const Eigen::VectorXd x_kept = b->vector();
      std::vector<Eigen::VectorXd> d_backup;
      for (ParameterBlock* d : drop) d_backup.push_back(d->vector());
      Eigen::VectorXd step = Eigen::VectorXd::Zero(b->tangentSize());
      step[t] = h;
      b->plus(step.data());
      const double plus = marginalCost(scene.problem, touching, drop);
      b->setValues(x_kept.data());
      step[t] = -h;
      b->plus(step.data());
      const double minus = marginalCost(scene.problem, touching, drop);
      b->setValues(x_kept.data());
      for (std::size_t i = 0; i < drop.size(); ++i) drop[i]->setValues(d_backup[i].data());
      g_fd[k] = (plus - minus) / (2 * h);
    }
  }
  INFO("prior gradient " << g_prior.transpose() << "\nnumeric " << g_fd.transpose());
  CHECK((g_prior - g_fd).norm() <= 1e-5 * g_fd.norm());
}

TEST_CASE("marginalization: rank threshold drops an unobservable direction", "[marginalization]") {
  // Only a relative factor between a and b (no absolute information): the
  // marginal on b of dropping a is flat, rank 0, so no prior is produced.
  Problem problem;
  auto a = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(1, 2)));
  auto b = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(0, 0)));
  problem.addFactor(std::make_shared<LinearFactor>(
                        std::vector<Eigen::MatrixXd>{Eigen::Matrix2d::Identity(), -Eigen::Matrix2d::Identity()},
                        Eigen::Vector2d(0.5, 0.5)),
                    {a, b});
  const MarginalizationResult m = marginalize(problem, {a});
  CHECK(m.rank == 0);
  CHECK_FALSE(m.prior);
  CHECK(problem.numFactors() == 0);
  CHECK_THROWS_WITH(marginalize(problem, {a}), Catch::Contains("not in the problem"));
}

namespace {

// 4 poses and 60 landmarks (3-vectors), each seen from every pose
// (sigma 0.05 m), and a relative-pose factor between poses 0 and 1 (a
// factor of no landmark); values off the truth so the gradient is not zero;
// pose 2 with a linearization point away from its value (the model's shift
// to x0 goes through the landmark groups too).
struct LandmarkScene {
  Problem problem;
  std::vector<ParameterBlock*> poses, landmarks;
  LandmarkScene(unsigned seed, bool flag_eliminated) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<Eigen::Vector3d> p;
    std::vector<Eigen::Quaterniond> q;
    for (int i = 0; i < 4; ++i) {
      p.emplace_back(1.5 * i, 0.3 * n(rng), 0.1 * n(rng));
      q.push_back(quatExp(Eigen::Vector3d(0.05 * n(rng), 0.05 * n(rng), 0.3 * i)));
      poses.push_back(problem.addParameterBlock(ParameterBlock::pose(
          p[i] + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng)), q[i], "pose" + std::to_string(i))));
    }
    for (int j = 0; j < 60; ++j) {
      const Eigen::Vector3d l(6 * n(rng), 6 * n(rng), 3 * n(rng));
      auto lb = problem.addParameterBlock(ParameterBlock::euclidean(l + 0.1 * Eigen::Vector3d(n(rng), n(rng), n(rng))));
      lb->setEliminated(flag_eliminated);
      landmarks.push_back(lb);
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d z = q[i].conjugate() * (l - p[i]) + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng));
        problem.addFactor(std::make_shared<PointObservationFactor>(z, 0.05), {poses[i], lb});
      }
    }
    problem.addFactor(
        std::make_shared<RelativePoseFactor>(q[0].conjugate() * (p[1] - p[0]), q[0].conjugate() * q[1], 0.1),
        {poses[0], poses[1]});
    const double step[6] = {0.01, -0.02, 0.005, 0.002, 0.001, -0.003};
    poses[2]->setLinearizationPoint();
    poses[2]->plus(step);
  }
};

}  // namespace

// Eliminating the landmarks block by block is the same Schur complement as
// the one pseudo-inverse of H_dd: the two priors agree to rounding on a
// system of condition ~1e4 (1e-9 relative).
TEST_CASE("marginalization: landmarks flagged eliminated go first, with the same prior", "[marginalization]") {
  LandmarkScene with(31, true), without(31, false);
  auto dropOf = [](LandmarkScene& s) {
    std::vector<ParameterBlock*> drop = {s.poses[0]};
    drop.insert(drop.end(), s.landmarks.begin(), s.landmarks.end());
    return drop;
  };
  MarginalizationOptions mo;
  mo.apply_to_problem = false;
  const MarginalizationResult a = marginalize(with.problem, dropOf(with), mo);
  const MarginalizationResult b = marginalize(without.problem, dropOf(without), mo);
  REQUIRE(a.prior);
  REQUIRE(b.prior);
  // Poses 1..3 (18) minus the 6-dof gauge (nothing fixes the world frame).
  REQUIRE(a.rank == 12);
  REQUIRE(b.rank == 12);
  const Eigen::MatrixXd Ha = a.prior->jacobian().transpose() * a.prior->jacobian();
  const Eigen::MatrixXd Hb = b.prior->jacobian().transpose() * b.prior->jacobian();
  const Eigen::VectorXd ga = a.prior->jacobian().transpose() * a.prior->residualAtLinearizationPoint();
  const Eigen::VectorXd gb = b.prior->jacobian().transpose() * b.prior->residualAtLinearizationPoint();
  CHECK((Ha - Hb).norm() <= 1e-9 * Hb.norm());
  CHECK((ga - gb).norm() <= 1e-9 * gb.norm());
  CHECK(a.prior->costOffset() + 0.5 * a.prior->residualAtLinearizationPoint().squaredNorm() ==
        Approx(b.prior->costOffset() + 0.5 * b.prior->residualAtLinearizationPoint().squaredNorm()).epsilon(1e-9));
}

namespace {

Eigen::MatrixXd schurOnto(const Eigen::MatrixXd& H, int nk) {
  const int nd = static_cast<int>(H.rows()) - nk;
  return H.topLeftCorner(nk, nk) -
         H.topRightCorner(nk, nd) * H.bottomRightCorner(nd, nd).ldlt().solve(H.bottomLeftCorner(nd, nk));
}

Eigen::VectorXd schurRhs(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int nk) {
  const int nd = static_cast<int>(H.rows()) - nk;
  return g.head(nk) - H.topRightCorner(nk, nd) * H.bottomRightCorner(nd, nd).ldlt().solve(g.tail(nd));
}

}  // namespace

// Kept a (2), dropped d (2) and a landmark l (3, eliminated). Factors:
// f_dl on (d, l), f_al on (a, l) (the one measured again), f_ad on (a, d).
// With f_al remeasured the prior is the Schur complement of all factors
// onto a minus that of f_al alone (l minimized out): adding f_al back to
// the prior gives exactly the marginal of the whole problem, no more.
TEST_CASE("marginalization: remeasured factors are not counted twice", "[marginalization]") {
  std::mt19937 rng(5);
  auto randm = [&](int r, int c) { return randomMatrix(rng, r, c); };
  Problem problem;
  auto a = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(0.3, -0.2)));
  auto d = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(0.1, 0.4)));
  auto l = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector3d(-0.5, 0.2, 0.7)));
  l->setEliminated(true);
  const Eigen::MatrixXd A_dl_d = randm(4, 2), A_dl_l = randm(4, 3), A_al_a = randm(5, 2), A_al_l = randm(5, 3);
  const Eigen::MatrixXd A_ad_a = randm(2, 2), A_ad_d = randm(2, 2);
  const Eigen::VectorXd c_dl = randm(4, 1), c_al = randm(5, 1), c_ad = randm(2, 1);
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{A_dl_d, A_dl_l}, c_dl), {d, l});
  const FactorId f_al =
      problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{A_al_a, A_al_l}, c_al), {a, l});
  const FactorId f_ad =
      problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{A_ad_a, A_ad_d}, c_ad), {a, d});

  // The dense model over [a, d, l]: H = A^T A, g = A^T r at the values.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(11, 7);
  A.block(0, 2, 4, 2) = A_dl_d;
  A.block(0, 4, 4, 3) = A_dl_l;
  A.block(4, 0, 5, 2) = A_al_a;
  A.block(4, 4, 5, 3) = A_al_l;
  A.block(9, 0, 2, 2) = A_ad_a;
  A.block(9, 2, 2, 2) = A_ad_d;
  Eigen::VectorXd x(7);
  x << a->vector(), d->vector(), l->vector();
  Eigen::VectorXd c(11);
  c << c_dl, c_al, c_ad;
  const Eigen::VectorXd r = A * x - c;
  const Eigen::MatrixXd H = A.transpose() * A;
  const Eigen::VectorXd g = A.transpose() * r;
  // f_al alone over [a, l] (5 rows: l does not absorb it all).
  Eigen::MatrixXd A2(5, 5);
  A2 << A_al_a, A_al_l;
  Eigen::VectorXd x2(5);
  x2 << a->vector(), l->vector();
  const Eigen::MatrixXd H2 = A2.transpose() * A2;
  const Eigen::VectorXd g2 = A2.transpose() * (A2 * x2 - c_al);
  const Eigen::MatrixXd expected_H = schurOnto(H, 2) - schurOnto(H2, 2);
  const Eigen::VectorXd expected_g = schurRhs(H, g, 2) - schurRhs(H2, g2, 2);

  MarginalizationOptions mo;
  mo.apply_to_problem = false;
  mo.remeasured = {f_al};
  const MarginalizationResult m = marginalize(problem, {d, l}, mo);
  REQUIRE(m.prior);
  const Eigen::MatrixXd& J = m.prior->jacobian();
  const Eigen::MatrixXd Hp = J.transpose() * J;
  const Eigen::VectorXd gp = J.transpose() * m.prior->residualAtLinearizationPoint();
  // Rounding of 7x7 dense eliminations with O(1) entries.
  CHECK((Hp - expected_H).norm() <= 1e-9 * expected_H.norm());
  CHECK((gp - expected_g).norm() <= 1e-9 * (expected_g.norm() + 1.0));
  // Without the option the prior is the whole marginal, larger by f_al's.
  mo.remeasured.clear();
  const MarginalizationResult whole = marginalize(problem, {d, l}, mo);
  const Eigen::MatrixXd Hw = whole.prior->jacobian().transpose() * whole.prior->jacobian();
  CHECK((Hw - schurOnto(H, 2)).norm() <= 1e-9 * Hw.norm());
  CHECK((Hw - Hp - schurOnto(H2, 2)).norm() <= 1e-9 * Hw.norm());
  REQUIRE(schurOnto(H2, 2).norm() > 1e-3 * Hw.norm());  // the subtraction is not empty

  // A remeasured factor must touch kept blocks and dropped landmarks only.
  mo.remeasured = {f_ad};
  CHECK_THROWS_WITH(marginalize(problem, {d, l}, mo), Catch::Contains("neither kept nor a dropped landmark"));
}
