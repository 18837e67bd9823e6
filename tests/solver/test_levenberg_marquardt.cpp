// LM on standard test functions with known minima.
#include <catch2/catch.hpp>

#include <cctype>
#include <cmath>
#include <random>
#include <sstream>

#include "solver/levenberg_marquardt.h"
#include "solver_test_factors.h"

using namespace balins;
using namespace balins::testing;

namespace {

SolverOptions tightOptions() {
  SolverOptions o;
  o.max_iterations = 200;
  o.function_tolerance = 0.0;  // stop on the gradient / step only
  o.gradient_tolerance = 1e-20;
  o.parameter_tolerance = 1e-14;
  return o;
}

// r = [10 (x2 - x1^2), 1 - x1] from (-1.2, 1); cost 1/2 |r|^2 is
// Rosenbrock's function / 2, minimum 0 at (1, 1).
ParameterBlock* addRosenbrock(Problem& problem) {
  auto x = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(-1.2, 1.0)));
  problem.addFactor(std::make_shared<FunctionFactor>(
                        2, 2,
                        [](const double* v, double* r, double* J) {
                          r[0] = 10.0 * (v[1] - v[0] * v[0]);
                          r[1] = 1.0 - v[0];
                          if (J) {
                            J[0] = -20.0 * v[0]; J[1] = 10.0;
                            J[2] = -1.0;         J[3] = 0.0;
                          }
                          return true;
                        },
                        "rosenbrock"),
                    {x});
  return x;
}

}  // namespace

TEST_CASE("LM: Rosenbrock reaches (1, 1)", "[lm]") {
  Problem problem;
  ParameterBlock* x = addRosenbrock(problem);
  const SolverSummary s = solve(problem, tightOptions());
  INFO(s.report());
  // Zero-residual problem with a regular Jacobian at the minimum: Gauss-Newton
  // converges quadratically, so the iterate is at rounding level (1e-8 leaves
  // a wide margin above eps * cond(J) ~ 1e-14).
  CHECK(s.converged());
  CHECK(std::abs(x->values()[0] - 1.0) < 1e-8);
  CHECK(std::abs(x->values()[1] - 1.0) < 1e-8);
  CHECK(s.final_cost < 1e-20);
  CHECK(s.accepted_steps > 0);
}

// The absolute function tolerance ends the solve at the first trial step
// whose cost change is at most that amount, and not before: every earlier
// step changed the cost by more.
TEST_CASE("LM: the absolute function tolerance stops at the first small enough change", "[lm]") {
  Problem tight_problem, loose_problem;
  addRosenbrock(tight_problem);
  addRosenbrock(loose_problem);
  const SolverSummary tight = solve(tight_problem, tightOptions());
  SolverOptions o = tightOptions();
  o.function_tolerance_absolute = 1e-3;
  const SolverSummary loose = solve(loose_problem, o);
  INFO(loose.report());
  REQUIRE(loose.termination == TerminationReason::kFunctionTolerance);
  CHECK(loose.converged());
  CHECK(loose.iterations < tight.iterations);
  REQUIRE_FALSE(loose.iteration_log.empty());
  CHECK(std::abs(loose.iteration_log.back().cost_change) <= 1e-3);
  for (std::size_t i = 0; i + 1 < loose.iteration_log.size(); ++i) {
    CHECK(std::abs(loose.iteration_log[i].cost_change) > 1e-3);
  }
  // Rosenbrock / 2 near (1, 1) is about |x - 1|^2 scaled by its curvature:
  // a cost change of 1e-3 leaves the cost itself small, not at the minimum.
  CHECK(loose.final_cost < 1e-2);
  CHECK(loose.final_cost > tight.final_cost);
  CHECK(std::string(terminationToken(loose.termination)) == "function_tolerance");
  CHECK(std::string(terminationToken(TerminationReason::kMaxIterations)) == "max_iterations");
  CHECK_FALSE(isConverged(TerminationReason::kMaxIterations));
}

TEST_CASE("LM: Powell's singular function reaches 0", "[lm]") {
  // r = [x1 + 10 x2, sqrt5 (x3 - x4), (x2 - 2 x3)^2, sqrt10 (x1 - x4)^2], start (3, -1, 0, 1).
  Problem problem;
  auto x = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector4d(3, -1, 0, 1)));
  problem.addFactor(std::make_shared<FunctionFactor>(
                        4, 4,
                        [](const double* v, double* r, double* J) {
                          const double s5 = std::sqrt(5.0), s10 = std::sqrt(10.0);
                          r[0] = v[0] + 10 * v[1];
                          r[1] = s5 * (v[2] - v[3]);
                          r[2] = (v[1] - 2 * v[2]) * (v[1] - 2 * v[2]);
                          r[3] = s10 * (v[0] - v[3]) * (v[0] - v[3]);
                          if (J) {
                            const double a = 2 * (v[1] - 2 * v[2]), b = 2 * s10 * (v[0] - v[3]);
                            const double rows[16] = {1, 10, 0, 0, 0, 0, s5, -s5, 0, a, -2 * a, 0, b, 0, 0, -b};
                            std::copy(rows, rows + 16, J);
                          }
                          return true;
                        },
                        "powell"),
                    {x});
  const SolverSummary s = solve(problem, tightOptions());
  INFO(s.report());
  // The Jacobian is singular at the minimum, so convergence is only linear
  // (the quartic terms halve per step). The cost is quartic in x along the
  // singular directions: cost < 1e-20 bounds |x| by about (1e-20)^(1/4) = 1e-5.
  CHECK(s.final_cost < 1e-20);
  CHECK(x->vector().cwiseAbs().maxCoeff() < 1e-4);
}

TEST_CASE("LM: exponential curve fit recovers the parameters", "[lm]") {
  // y = exp(m t + c). Noise-free data: the minimum is the true (m, c) with cost 0.
  const double m_true = 0.3, c_true = 0.1;
  std::vector<double> t, y;
  for (int i = 0; i < 50; ++i) {
    t.push_back(0.1 * i);
    y.push_back(std::exp(m_true * t.back() + c_true));
  }
  Problem problem;
  auto mc = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(0.0, 0.0)));
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double ti = t[i], yi = y[i];
    problem.addFactor(std::make_shared<FunctionFactor>(
                          1, 2,
                          [ti, yi](const double* v, double* r, double* J) {
                            const double e = std::exp(v[0] * ti + v[1]);
                            r[0] = yi - e;
                            if (J) { J[0] = -ti * e; J[1] = -e; }
                            return true;
                          },
                          "exp_curve"),
                      {mc});
  }
  const SolverSummary s = solve(problem, tightOptions());
  INFO(s.report());
  CHECK(s.converged());
  // Zero-residual, regular problem: quadratic convergence to rounding level.
  CHECK(std::abs(mc->values()[0] - m_true) < 1e-9);
  CHECK(std::abs(mc->values()[1] - c_true) < 1e-9);
}

TEST_CASE("LM: noisy curve fit ends at a stationary point of the cost", "[lm]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<double> t, y;
  for (int i = 0; i < 60; ++i) {
    t.push_back(0.08 * i);
    y.push_back(std::exp(0.3 * t.back() + 0.1) + noise(rng));
  }
  Problem problem;
  auto mc = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(0.0, 0.0)));
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double ti = t[i], yi = y[i];
    problem.addFactor(std::make_shared<FunctionFactor>(
                          1, 2,
                          [ti, yi](const double* v, double* r, double* J) {
                            const double e = std::exp(v[0] * ti + v[1]);
                            r[0] = yi - e;
                            if (J) { J[0] = -ti * e; J[1] = -e; }
                            return true;
                          },
                          "exp_curve"),
                      {mc});
  }
  const SolverSummary s = solve(problem, tightOptions());
  INFO(s.report());
  CHECK(s.converged());
  // Independent check: the gradient sum_i r_i dr_i/d(m, c), computed here in
  // closed form, vanishes at the solution (relative to the size of its terms).
  double gm = 0.0, gc = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double e = std::exp(mc->values()[0] * t[i] + mc->values()[1]);
    const double r = y[i] - e;
    gm += r * (-t[i] * e);
    gc += r * (-e);
    scale += std::abs(r * e) * (1.0 + t[i]);
  }
  CHECK(std::abs(gm) < 1e-9 * scale);
  CHECK(std::abs(gc) < 1e-9 * scale);
  // A perturbation in any direction increases the cost (a minimum, not a saddle).
  const double c0 = problem.cost();
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(1e-3, 0), Eigen::Vector2d(-1e-3, 0), Eigen::Vector2d(0, 1e-3),
                                  Eigen::Vector2d(0, -1e-3)}) {
    auto backup = mc->vector().eval();
    mc->plus(d.data());
    CHECK(problem.cost() > c0);
    mc->setValues(backup.data());
  }
}

TEST_CASE("LM: a step into a region where the factor fails is rejected, then LM recovers", "[lm]") {
  // r = log(x) - log(2), undefined for x <= 0; from x = 10 the Gauss-Newton
  // step is -r / (1/x) = -16, which lands at x = -6 and must be rejected.
  Problem problem;
  auto x = problem.addParameterBlock(ParameterBlock::scalar(10.0));
  problem.addFactor(std::make_shared<FunctionFactor>(
                        1, 1,
                        [](const double* v, double* r, double* J) {
                          if (!(v[0] > 0.0)) return false;
                          r[0] = std::log(v[0]) - std::log(2.0);
                          if (J) J[0] = 1.0 / v[0];
                          return true;
                        },
                        "log"),
                    {x});
  SolverOptions o = tightOptions();
  o.initial_lambda = 1e-12;
  const SolverSummary s = solve(problem, o);
  INFO(s.report());
  CHECK(s.rejected_steps >= 1);
  CHECK_FALSE(s.iteration_log.front().accepted);
  CHECK(std::abs(x->values()[0] - 2.0) < 1e-9);
}

TEST_CASE("LM: fixed blocks do not move; summary report has one row per iteration", "[lm]") {
  Problem problem;
  auto a = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(1.0, 1.0)));
  auto b = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::Vector2d(5.0, -3.0)));
  b->setFixed(true);
  // r = a - b: with b fixed the minimum is a = b.
  problem.addFactor(std::make_shared<LinearFactor>(
                        std::vector<Eigen::MatrixXd>{Eigen::Matrix2d::Identity(), -Eigen::Matrix2d::Identity()},
                        Eigen::Vector2d::Zero()),
                    {a, b});
  const SolverSummary s = solve(problem, tightOptions());
  CHECK(b->values()[0] == 5.0);
  CHECK(b->values()[1] == -3.0);
  CHECK(std::abs(a->values()[0] - 5.0) < 1e-12);
  CHECK(std::abs(a->values()[1] + 3.0) < 1e-12);
  const std::string report = s.report();
  std::istringstream lines(report);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line))
    if (line.size() > 5 && std::isdigit(static_cast<unsigned char>(line[3])) && line[4] == ' ') ++rows;
  // header row "0 initial" plus one row per iteration
  CHECK(rows == s.iterations + 1);
  CHECK(report.find("termination") != std::string::npos);
  CHECK(s.num_parameter_blocks == 1);
}

TEST_CASE("LM: nothing to optimize", "[lm]") {
  Problem problem;
  auto a = problem.addParameterBlock(ParameterBlock::scalar(1.0));
  a->setFixed(true);
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(1, 1)},
                                                   Eigen::VectorXd::Zero(1)),
                    {a});
  const SolverSummary s = solve(problem);
  CHECK(s.termination == TerminationReason::kNoParameters);
  CHECK(s.final_cost == 0.5);
}
