// Schur elimination of landmarks gives the same step and the same solution as
// the full system, with the dense and the CHOLMOD solvers.
#include <catch2/catch.hpp>

#include <map>
#include <random>

#include "solver/levenberg_marquardt.h"
#include "solver/linear_solver.h"
#include "solver/normal_equations.h"
#include "solver_test_factors.h"

using namespace balins;
using namespace balins::testing;

namespace {

// A small bundle adjustment: 6 poses on a circle, 40 landmarks, each seen from
// 3-6 poses (sigma 0.05 m), two relative-pose factors, the first pose fixed
// (gauge). Initial values perturbed from the truth.
struct SmallBA {
  Problem problem;
  std::vector<ParameterBlock*> poses, landmarks;

  explicit SmallBA(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_int_distribution<int> pick(0, 5);
    std::vector<Eigen::Vector3d> p_true;
    std::vector<Eigen::Quaterniond> q_true;
    for (int i = 0; i < 6; ++i) {
      const double a = 0.5 * i;
      p_true.emplace_back(3 * std::cos(a), 3 * std::sin(a), 0.2 * i);
      q_true.push_back(quatExp(Eigen::Vector3d(0.05 * i, -0.03 * i, a)));
      const Eigen::Vector3d dp(0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng));
      const Eigen::Vector3d dphi(0.02 * n(rng), 0.02 * n(rng), 0.02 * n(rng));
      poses.push_back(problem.addParameterBlock(
          ParameterBlock::pose(p_true[i] + (i ? dp : Eigen::Vector3d::Zero()),
                               q_true[i] * quatExp(i ? dphi : Eigen::Vector3d::Zero()), "pose" + std::to_string(i))));
    }
    poses[0]->setFixed(true);
    for (int j = 0; j < 40; ++j) {
      const Eigen::Vector3d l(4 * n(rng), 4 * n(rng), 2 * n(rng));
      auto lb = problem.addParameterBlock(ParameterBlock::euclidean(l + 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng))));
      lb->setEliminated(true);
      landmarks.push_back(lb);
      std::vector<int> seen;
      const int count = 3 + (j % 4);
      while (static_cast<int>(seen.size()) < count) {
        const int i = pick(rng);
        if (std::find(seen.begin(), seen.end(), i) == seen.end()) seen.push_back(i);
      }
      for (int i : seen) {
        const Eigen::Vector3d z = q_true[i].conjugate() * (l - p_true[i]) + 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng));
        problem.addFactor(std::make_shared<PointObservationFactor>(z, 0.05), {poses[i], lb});
      }
    }
    for (int i : {1, 3}) {
      const Eigen::Vector3d dp = q_true[i].conjugate() * (p_true[i + 1] - p_true[i]);
      problem.addFactor(std::make_shared<RelativePoseFactor>(dp, q_true[i].conjugate() * q_true[i + 1], 0.1),
                        {poses[i], poses[i + 1]});
    }
  }

  std::vector<ParameterBlock*> freeBlocks() const {
    std::vector<ParameterBlock*> v;
    for (const auto& b : problem.parameterBlocks())
      if (!b->isFixed()) v.push_back(b.get());
    return v;
  }
  std::vector<const FactorEntry*> factorPtrs() const {
    std::vector<const FactorEntry*> v;
    for (const auto& f : problem.factors()) v.push_back(&f);
    return v;
  }
  Eigen::VectorXd stackedValues() const {
    std::vector<double> v;
    for (const auto& b : problem.parameterBlocks()) v.insert(v.end(), b->values(), b->values() + b->ambientSize());
    return Eigen::Map<Eigen::VectorXd>(v.data(), v.size());
  }
};

// The damped step per block (keyed by block) from one NormalEquations solve.
std::map<const ParameterBlock*, Eigen::VectorXd> stepByBlock(SmallBA& ba, bool eliminate, bool dense,
                                                             ReducedLinearSolver& solver, double lambda) {
  NormalEquations eq;
  eq.build(ba.factorPtrs(), ba.freeBlocks(), eliminate, dense);
  solver.analyze(eq.schurMatrix());
  REQUIRE(eq.linearize());
  Eigen::VectorXd dx;
  REQUIRE(eq.solveDamped(lambda, 1e-6, 1e32, solver, &dx));
  std::map<const ParameterBlock*, Eigen::VectorXd> out;
  for (std::size_t i = 0; i < eq.orderedBlocks().size(); ++i)
    out[eq.orderedBlocks()[i]] = dx.segment(eq.blockOffsets()[i], eq.orderedBlocks()[i]->tangentSize());
  return out;
}

double relativeDifference(const std::map<const ParameterBlock*, Eigen::VectorXd>& a,
                          const std::map<const ParameterBlock*, Eigen::VectorXd>& b) {
  double diff = 0.0, norm = 0.0;
  for (const auto& kv : a) {
    diff += (kv.second - b.at(kv.first)).squaredNorm();
    norm += b.at(kv.first).squaredNorm();
  }
  return std::sqrt(diff / norm);
}

std::vector<std::pair<const char*, std::unique_ptr<ReducedLinearSolver>>> solvers() {
  std::vector<std::pair<const char*, std::unique_ptr<ReducedLinearSolver>>> v;
  v.emplace_back("dense", makeDenseSolver());
#ifdef BALINS_WITH_CHOLMOD
  v.emplace_back("cholmod", makeCholmodSolver());
#endif
  return v;
}

}  // namespace

// Tolerance: both sides solve the same SPD system (the Schur complement is an
// exact block elimination); their difference is rounding, ~cond(H) * eps.
// cond(H) of this problem is ~1e4 (landmark sigma 0.05 m, lever arms of a
// few m, lambda 1e-4), so 1e-9 leaves three orders of margin.
TEST_CASE("Schur: the eliminated step equals the full-system step", "[schur]") {
  SmallBA ba(7);
  auto dense_full = makeDenseSolver();
  const auto reference = stepByBlock(ba, false, true, *dense_full, 1e-4);
  for (auto& named : solvers()) {
    const bool dense_layout = std::string(named.first) == "dense";
    const auto schur = stepByBlock(ba, true, dense_layout, *named.second, 1e-4);
    const auto full = stepByBlock(ba, false, dense_layout, *named.second, 1e-4);
    INFO(named.first);
    CHECK(relativeDifference(schur, reference) < 1e-9);
    CHECK(relativeDifference(full, reference) < 1e-9);
  }
}

TEST_CASE("Schur: the dense layout with a sparse-pattern solver and the sparse layout agree", "[schur]") {
  SmallBA ba(8);
  auto dense = makeDenseSolver();
  const auto a = stepByBlock(ba, true, true, *dense, 1e-3);
  const auto b = stepByBlock(ba, true, false, *dense, 1e-3);
  CHECK(relativeDifference(b, a) < 1e-12);  // same arithmetic up to summation order
}

TEST_CASE("Schur: LM with elimination reaches the same solution as without", "[schur]") {
  SolverOptions options;
  options.max_iterations = 100;
  options.function_tolerance = 0.0;
  options.gradient_tolerance = 1e-13;
  options.parameter_tolerance = 1e-13;
  std::vector<LinearSolverType> types{LinearSolverType::kDense};
  if (cholmodAvailable()) types.push_back(LinearSolverType::kCholmod);
  SmallBA reference(9);
  for (ParameterBlock* l : reference.landmarks) l->setEliminated(false);
  options.linear_solver = LinearSolverType::kDense;
  const SolverSummary s_ref = solve(reference.problem, options);
  INFO(s_ref.report());
  REQUIRE(s_ref.converged());
  const Eigen::VectorXd x_ref = reference.stackedValues();
  for (LinearSolverType type : types) {
    for (bool eliminate : {true, false}) {
      SmallBA ba(9);
      for (ParameterBlock* l : ba.landmarks) l->setEliminated(eliminate);
      options.linear_solver = type;
      const SolverSummary s = solve(ba.problem, options);
      INFO(s.report());
      CHECK(s.converged());
      CHECK(s.num_eliminated_blocks == (eliminate ? 40 : 0));
      // Converged to the gradient tolerance 1e-13 on a problem with H >= ~1
      // (whitened by sigma 0.05): |x - x*| <= |g| / lambda_min(H) << 1e-9 |x|.
      CHECK((ba.stackedValues() - x_ref).norm() <= 1e-9 * x_ref.norm());
      CHECK(std::abs(s.final_cost - s_ref.final_cost) <= 1e-9 * s_ref.final_cost);
    }
  }
}

TEST_CASE("Schur: a factor over two eliminated blocks is a clear error", "[schur]") {
  Problem problem;
  auto a = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector3d::Zero()));
  auto b = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector3d::Zero()));
  a->setEliminated(true);
  b->setEliminated(true);
  problem.addFactor(std::make_shared<LinearFactor>(
                        std::vector<Eigen::MatrixXd>{Eigen::Matrix3d::Identity(), -Eigen::Matrix3d::Identity()},
                        Eigen::Vector3d::Ones()),
                    {a, b});
  CHECK_THROWS_WITH(solve(problem), Catch::Contains("touches two eliminated blocks"));
}

// reducedInformation is the Schur complement of the full H onto the reduced
// blocks: H_rr - H_re H_ee^-1 H_er from the dense H (every landmark is seen
// from >= 3 poses, so H_ee is invertible). Rounding tolerance as above.
TEST_CASE("Schur: reducedInformation equals the dense Schur complement, its rhs the reduced step", "[schur]") {
  SmallBA ba(10);
  NormalEquations eq;
  eq.build(ba.factorPtrs(), ba.freeBlocks(), /*eliminate=*/true, /*dense_reduced=*/true);
  REQUIRE(eq.linearize());
  const Eigen::MatrixXd H = eq.denseHessian();
  const int r = eq.reducedSize();
  const int e = eq.totalSize() - r;
  REQUIRE(e == 3 * 40);
  const Eigen::MatrixXd H_ee = H.bottomRightCorner(e, e);
  const Eigen::MatrixXd S_ref =
      H.topLeftCorner(r, r) - H.topRightCorner(r, e) * H_ee.ldlt().solve(H.bottomLeftCorner(e, r));
  Eigen::VectorXd rhs;
  const Eigen::MatrixXd S = eq.reducedInformation(1e-12, &rhs);
  CHECK((S - S_ref).norm() <= 1e-9 * S_ref.norm());
  // The reduced right-hand side gives the reduced part of the full
  // Gauss-Newton step H dx = b.
  const Eigen::VectorXd dx_full = H.ldlt().solve(eq.rhs());
  const Eigen::VectorXd dx_reduced = S.ldlt().solve(rhs);
  CHECK((dx_reduced - dx_full.head(r)).norm() <= 1e-9 * dx_full.head(r).norm());
}

// An eliminated block that a rank-1 factor alone touches has a null
// direction in H_ee; the pseudo-inverse drops it (an inverse would fail),
// and the reduced information is what is left to the pose.
TEST_CASE("Schur: reducedInformation drops an eliminated block's null directions", "[schur]") {
  Problem problem;
  auto x = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d::Zero()));
  auto l = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d::Zero()));
  l->setEliminated(true);
  // r1 = [1 0] x + [1 0] l - 1: x_0 + l_0 (l_1 unseen); r2 = x - 0 (weight 2).
  Eigen::MatrixXd row(1, 2);
  row << 1.0, 0.0;
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{row, row}, Eigen::VectorXd::Ones(1)),
                    {x, l});
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{2.0 * Eigen::Matrix2d::Identity()},
                                                   Eigen::Vector2d::Zero()),
                    {x});
  NormalEquations eq;
  std::vector<const FactorEntry*> factors;
  for (const auto& f : problem.factors()) factors.push_back(&f);
  eq.build(factors, {x, l}, true, true);
  REQUIRE(eq.linearize());
  // H_xx = diag(1 + 4, 4), H_xl = diag(1, 0), H_ll = diag(1, 0):
  // S = H_xx - H_xl H_ll^+ H_lx = diag(4, 4): l_0 absorbs r1 entirely.
  const Eigen::MatrixXd S = eq.reducedInformation();
  REQUIRE(S.rows() == 2);
  CHECK(S(0, 0) == Approx(4.0).epsilon(1e-12));
  CHECK(S(1, 1) == Approx(4.0).epsilon(1e-12));
  CHECK(std::abs(S(0, 1)) < 1e-12);
}
