// A factor's second-order term (Factor::hasCurvature, factor.h) in the normal
// equations: H == sum J^T J + rho' C on the dense and the block-sparse
// layouts, with and without an eliminated block, in the damped step, in the
// model's quadratic form and in marginalization.
//
// The toy factors are linear, r = A x + z over the concatenated block values,
// and declare a fixed random PSD curvature C: the expected H is built here
// from A, C and the loss definition, independently of the assembler. Every
// comparison is between two sums of the same O(1..10) terms, so rounding is
// ~1e-14; 1e-10 leaves margin and a missing or transposed C (entries O(1))
// fails by orders of magnitude.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>

#include "solver/linear_solver.h"
#include "solver/loss.h"
#include "solver/marginalization.h"
#include "solver/normal_equations.h"

using namespace balins;

namespace {

constexpr double kTolerance = 1e-10;

// rows x cols standard normal entries. Named apart from the other test files'
// helpers: the unity build compiles several of them as one file.
Eigen::MatrixXd standardNormalMatrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd A(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) A(r, c) = n(rng);
  return A;
}

// r = A [x_0; x_1; ...] + z over Euclidean blocks, with a declared curvature C
// (T x T, PSD, asymmetric in its off-diagonal blocks' values so a transposed
// block is caught: C = L L^T with a random L is symmetric but its (i, j) and
// (j, i) blocks differ for i != j).
class LinearFactorWithCurvature final : public Factor {
 public:
  LinearFactorWithCurvature(Eigen::MatrixXd A, Eigen::VectorXd z, Eigen::MatrixXd C, std::vector<int> sizes)
      : Factor(static_cast<int>(z.size()), std::move(sizes)), A_(std::move(A)), z_(std::move(z)), C_(std::move(C)) {}
  bool evaluate(const double* const* x, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, residualSize());
    r = z_;
    int offset = 0;
    for (int i = 0; i < numBlocks(); ++i) {
      const int n = tangentSizes()[i];
      r += A_.middleCols(offset, n) * Eigen::Map<const Eigen::VectorXd>(x[i], n);
      if (jacobians && jacobians[i])
        Eigen::Map<RowMajorMatrixXd>(jacobians[i], residualSize(), n) = A_.middleCols(offset, n);
      offset += n;
    }
    return true;
  }
  bool hasCurvature() const override { return has_curvature_; }
  bool evaluateWithCurvature(const double* const* x, double* residuals, double** jacobians,
                             double* curvature) const override {
    Eigen::Map<Eigen::MatrixXd>(curvature, C_.rows(), C_.cols()) = C_;
    return evaluate(x, residuals, jacobians);
  }
  void disableCurvature() { has_curvature_ = false; }
  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::MatrixXd& C() const { return C_; }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd z_;
  Eigen::MatrixXd C_;
  bool has_curvature_ = true;
};

struct Toy {
  std::shared_ptr<LinearFactorWithCurvature> factor;
  std::vector<ParameterBlock*> blocks;
  std::shared_ptr<const LossFunction> loss;
};

// Blocks of sizes 2, 1, 6, 3 (e, eliminable) and a fixed 2; four toy factors:
// scalar and 2-row, with and without Huber (residuals beyond its threshold,
// so rho' < 1), one without curvature, one touching the fixed block.
struct Scene {
  Problem problem;
  ParameterBlock *a, *c, *p, *e, *fixed;
  std::vector<Toy> toys;

  explicit Scene(unsigned seed) {
    std::mt19937 rng(seed);
    auto add = [&](int size) {
      return problem.addParameterBlock(ParameterBlock::euclidean(standardNormalMatrix(rng, size, 1).col(0)));
    };
    a = add(2);
    c = add(1);
    p = add(6);
    e = add(3);
    fixed = add(2);
    fixed->setFixed(true);
    auto huber = std::make_shared<HuberLoss>(0.5);
    addToy(rng, 1, {a, e, c}, huber);
    addToy(rng, 2, {p, a, e}, nullptr);
    addToy(rng, 1, {c, fixed, p}, nullptr);
    addToy(rng, 2, {a, c}, huber);
    toys.back().factor->disableCurvature();
  }

  void addToy(std::mt19937& rng, int m, std::vector<ParameterBlock*> blocks, std::shared_ptr<const LossFunction> loss) {
    std::vector<int> sizes;
    int t = 0;
    for (ParameterBlock* b : blocks) {
      sizes.push_back(b->tangentSize());
      t += b->tangentSize();
    }
    const Eigen::MatrixXd L = standardNormalMatrix(rng, t, t);
    // Residuals of size ~5: beyond Huber's 0.5, rho' ~ 0.1.
    auto f = std::make_shared<LinearFactorWithCurvature>(
        standardNormalMatrix(rng, m, t), 5.0 * standardNormalMatrix(rng, m, 1).col(0), L * L.transpose(), sizes);
    problem.addFactor(f, blocks, loss);
    toys.push_back({f, blocks, loss});
  }

  std::vector<const FactorEntry*> entries() const {
    std::vector<const FactorEntry*> v;
    for (const FactorEntry& f : problem.factors()) v.push_back(&f);
    return v;
  }
  std::vector<ParameterBlock*> variables() const { return {a, c, p, e}; }
};

// rho'(s) and the Gauss-Newton weight matrix of the Triggs correction as the
// assembler's default applies it (normal_equations.h): Huber's linear zone
// has rho'' < 0, so the first-order weight rho' J^T J is used.
double rhoPrime(const LossFunction* loss, double s) {
  if (!loss) return 1.0;
  double rho[3];
  loss->evaluate(s, rho);
  return rho[1];
}

// Expected H over `order` (the assembler's block order): sum rho' (J^T J + C)
// over the variable slots, constant blocks dropped.
Eigen::MatrixXd expectedHessian(const Scene& s, const std::vector<ParameterBlock*>& order) {
  std::map<const ParameterBlock*, int> offset;
  int n = 0;
  for (ParameterBlock* b : order) {
    offset[b] = n;
    n += b->tangentSize();
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (const Toy& toy : s.toys) {
    std::vector<const double*> x;
    for (ParameterBlock* b : toy.blocks) x.push_back(b->values());
    Eigen::VectorXd r(toy.factor->residualSize());
    REQUIRE(toy.factor->evaluate(x.data(), r.data(), nullptr));
    const double w = rhoPrime(toy.loss.get(), r.squaredNorm());
    Eigen::MatrixXd M = toy.factor->A().transpose() * toy.factor->A();
    if (toy.factor->hasCurvature()) M += toy.factor->C();
    int ti = 0;
    for (ParameterBlock* bi : toy.blocks) {
      int tj = 0;
      for (ParameterBlock* bj : toy.blocks) {
        if (offset.count(bi) && offset.count(bj))
          H.block(offset[bi], offset[bj], bi->tangentSize(), bj->tangentSize()) +=
              w * M.block(ti, tj, bi->tangentSize(), bj->tangentSize());
        tj += bj->tangentSize();
      }
      ti += bi->tangentSize();
    }
  }
  return H;
}

}  // namespace

TEST_CASE("curvature: H = J^T J + rho' C on the dense and block-sparse layouts, with and without elimination",
          "[curvature]") {
  for (unsigned seed : {1u, 2u, 3u}) {
    Scene s(seed);
    s.e->setEliminated(true);
    for (const bool eliminate : {false, true}) {
      for (const bool dense : {false, true}) {
        INFO("seed " << seed << ", eliminate " << eliminate << ", dense " << dense);
        NormalEquations eq;
        eq.build(s.entries(), s.variables(), eliminate, dense);
        REQUIRE(eq.numEliminatedBlocks() == (eliminate ? 1 : 0));
        REQUIRE(eq.linearize());
        const Eigen::MatrixXd H = eq.denseHessian();
        const Eigen::MatrixXd expected = expectedHessian(s, eq.orderedBlocks());
        CHECK((H - expected).norm() <= kTolerance * expected.norm());

        // The damped step solves (H + lambda D) dx = b with the same H.
        const double lambda = 1e-2;
        Eigen::VectorXd dx;
        auto solver = makeDenseSolver();
        solver->analyze(eq.schurMatrix());
        REQUIRE(eq.solveDamped(lambda, 1e-6, 1e32, *solver, &dx));
        Eigen::MatrixXd A = expected;
        for (int k = 0; k < A.rows(); ++k) A(k, k) += lambda * std::min(std::max(expected(k, k), 1e-6), 1e32);
        const Eigen::VectorXd dx_expected = A.ldlt().solve(eq.rhs());
        CHECK((dx - dx_expected).norm() <= 1e-8 * dx_expected.norm());  // cond(A) ~ 1e2..1e3 times rounding
        // LM's model cost change uses this quadratic form.
        CHECK(eq.quadraticForm(dx) == Approx(dx.dot(expected * dx)).epsilon(1e-10));
      }
    }
  }
}

TEST_CASE("curvature: the gradient is unchanged, and a factor without curvature adds none", "[curvature]") {
  Scene with(4), without(4);
  for (Toy& t : without.toys) t.factor->disableCurvature();
  NormalEquations eq_with, eq_without;
  eq_with.build(with.entries(), with.variables(), false, false);
  eq_without.build(without.entries(), without.variables(), false, false);
  REQUIRE(eq_with.linearize());
  REQUIRE(eq_without.linearize());
  CHECK((eq_with.rhs() - eq_without.rhs()).norm() <= kTolerance * eq_without.rhs().norm());
  const Eigen::MatrixXd dH = eq_with.denseHessian() - eq_without.denseHessian();
  CHECK(dH.norm() > 1.0);  // the curvature is there (entries O(1..10) scaled by rho' >= 0.05)
  CHECK((eq_without.denseHessian() - expectedHessian(without, eq_without.orderedBlocks())).norm() <=
        kTolerance * eq_without.denseHessian().norm());
}

TEST_CASE("curvature: marginalization's prior carries the Schur complement of J^T J + rho' C", "[curvature]") {
  // Drop a; the factors touching it are toys 0, 1, 3, the kept blocks c, p, e
  // (problem order).
  auto schurOntoKept = [](Scene& s) {
    s.toys.erase(s.toys.begin() + 2);  // (only in the expectation: it does not touch a)
    const Eigen::MatrixXd H = expectedHessian(s, {s.c, s.p, s.e, s.a});
    const int nk = 1 + 6 + 3, nd = 2;
    return Eigen::MatrixXd(H.topLeftCorner(nk, nk) - H.topRightCorner(nk, nd) *
                                                         H.bottomRightCorner(nd, nd).inverse() *
                                                         H.bottomLeftCorner(nd, nk));
  };
  Scene s(5), expectation(5), without_curvature(5);
  for (Toy& t : without_curvature.toys) t.factor->disableCurvature();
  const Eigen::MatrixXd S = schurOntoKept(expectation);
  const Eigen::MatrixXd S_gauss_newton = schurOntoKept(without_curvature);
  MarginalizationOptions mo;
  mo.apply_to_problem = false;
  const MarginalizationResult r = marginalize(s.problem, {s.a}, mo);
  REQUIRE(r.prior);
  REQUIRE(r.kept_blocks == std::vector<ParameterBlock*>({s.c, s.p, s.e}));
  REQUIRE(r.rank == 10);
  const Eigen::MatrixXd prior_H = r.prior->jacobian().transpose() * r.prior->jacobian();
  // Eigen-decomposition round trip of a 10 x 10 SPD matrix: ~1e-13 relative.
  CHECK((prior_H - S).norm() <= 1e-9 * S.norm());
  CHECK((prior_H - S_gauss_newton).norm() > 0.1 * S.norm());
}
