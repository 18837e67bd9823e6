#include "solver/levenberg_marquardt.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include "solver/linear_solver.h"
#include "solver/normal_equations.h"
#include "solver/thread_pool.h"

namespace balins {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// What the cached pattern depends on: the problem's structure version and the
// fixed / eliminated flags of every block.
std::vector<char> structureFlags(const Problem& problem) {
  std::vector<char> flags;
  flags.reserve(problem.parameterBlocks().size());
  for (const auto& b : problem.parameterBlocks())
    flags.push_back(static_cast<char>((b->isFixed() ? 1 : 0) | (b->isEliminated() ? 2 : 0)));
  return flags;
}

// The cost change below which a trial step ends the solve.
double functionTolerance(const SolverOptions& o, double cost) {
  return std::max(o.function_tolerance * cost, o.function_tolerance_absolute);
}

double ambientNorm(const std::vector<ParameterBlock*>& blocks) {
  double s = 0.0;
  for (const ParameterBlock* b : blocks) s += b->vector().squaredNorm();
  return std::sqrt(s);
}

}  // namespace

struct Solver::Impl {
  const Problem* problem = nullptr;
  std::uint64_t structure_version = ~std::uint64_t{0};
  std::vector<char> flags;
  LinearSolverType solver_type = LinearSolverType::kAutomatic;
  NormalEquations equations;
  std::unique_ptr<ReducedLinearSolver> linear_solver;
  std::vector<const FactorEntry*> factor_ptrs;
  std::vector<ParameterBlock*> variables;
  std::unique_ptr<ThreadPool> pool;  // assembly workers; none for num_threads = 1
};

Solver::Solver(SolverOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {}
Solver::~Solver() = default;

SolverSummary Solver::solve(Problem& problem) {
  const auto t_start = Clock::now();
  SolverSummary summary;
  summary.num_threads = options_.pool ? options_.pool->numThreads() : std::max(1, options_.num_threads);
  Impl& impl = *impl_;
  // The pool lives as long as the solver (a new one only when num_threads
  // changes), so solves do not start threads.
  if (options_.pool || summary.num_threads == 1) {
    impl.pool.reset();
  } else if (!impl.pool || impl.pool->numThreads() != summary.num_threads) {
    impl.pool = std::make_unique<ThreadPool>(summary.num_threads);
  }
  ThreadPool* const pool = options_.pool ? options_.pool : impl.pool.get();

  // ---- structure (cached while the problem's structure is unchanged) ----
  const auto t_structure = Clock::now();
  std::vector<char> flags = structureFlags(problem);
  if (impl.problem != &problem || impl.structure_version != problem.structureVersion() || impl.flags != flags ||
      impl.solver_type != options_.linear_solver || !impl.linear_solver) {
    impl.problem = &problem;
    impl.structure_version = problem.structureVersion();
    impl.flags = std::move(flags);
    impl.solver_type = options_.linear_solver;
    impl.variables.clear();
    for (const auto& b : problem.parameterBlocks())
      if (!b->isFixed()) impl.variables.push_back(b.get());
    impl.factor_ptrs.clear();
    for (const FactorEntry& f : problem.factors()) impl.factor_ptrs.push_back(&f);
    // First a sparse pattern to measure size and fill, then pick the solver.
    int reduced = 0;
    for (const ParameterBlock* b : impl.variables)
      if (!b->isEliminated()) reduced += b->tangentSize();
    bool use_dense = true;
    switch (options_.linear_solver) {
      case LinearSolverType::kDense: use_dense = true; break;
      case LinearSolverType::kCholmod: use_dense = false; break;
      case LinearSolverType::kAutomatic: {
        if (!cholmodAvailable() || reduced <= options_.dense_max_size) {
          use_dense = true;
        } else {
          impl.equations.build(impl.factor_ptrs, impl.variables, true, false);
          use_dense = impl.equations.schurFill() >= options_.dense_min_fill && reduced <= 4 * options_.dense_max_size;
        }
        break;
      }
    }
    impl.equations.build(impl.factor_ptrs, impl.variables, true, use_dense);
    impl.linear_solver = use_dense ? makeDenseSolver() : makeCholmodSolver();
    impl.linear_solver->analyze(impl.equations.schurMatrix());
  }
  NormalEquations& eq = impl.equations;
  eq.setFullTriggs(options_.full_triggs);
  ReducedLinearSolver& linear_solver = *impl.linear_solver;
  summary.time_structure_s = secondsSince(t_structure);
  summary.linear_solver = linear_solver.name();
  summary.num_parameter_blocks = static_cast<int>(impl.variables.size());
  summary.num_eliminated_blocks = eq.numEliminatedBlocks();
  summary.num_factors = problem.numFactors();
  summary.num_residuals = eq.numResiduals();
  summary.reduced_size = eq.reducedSize();

  auto finish = [&](TerminationReason reason) {
    summary.termination = reason;
    summary.time_total_s = secondsSince(t_start);
    if (options_.verbose) std::cout << summary.briefReport() << "\n";
    return summary;
  };

  // The cost comes out of the same residual evaluations as H and b: each
  // trial point is linearized right away (into fresh buffers; the previous H,
  // b are kept aside and swapped back if the step is rejected). This saves
  // the separate cost pass per iteration at the price of wasted Jacobians on
  // rejected steps, which are the minority in LM.
  double cost = 0.0;
  auto t_eval = Clock::now();
  const bool initial_ok = eq.totalSize() > 0 && eq.linearize(pool, &cost);
  summary.time_evaluate_s += secondsSince(t_eval);
  if (eq.totalSize() == 0 || problem.numFactors() == 0) {
    if (!problem.evaluateCost(&cost)) return finish(TerminationReason::kInitialCostFailed);
    summary.initial_cost = summary.final_cost = cost;
    return finish(TerminationReason::kNoParameters);
  }
  if (!initial_ok) return finish(TerminationReason::kInitialCostFailed);
  summary.initial_cost = summary.final_cost = cost;

  double lambda = options_.initial_lambda;
  double nu = 2.0;
  bool exact_curvature = false;  // see SolverOptions::exact_robust_curvature_below
  Eigen::VectorXd dx;
  TerminationReason reason = TerminationReason::kMaxIterations;
  const std::vector<ParameterBlock*>& blocks = eq.orderedBlocks();
  for (int iter = 0; iter < options_.max_iterations; ++iter) {
    const auto t_iter = Clock::now();
    IterationSummary it;
    it.iteration = iter + 1;
    it.lambda = lambda;
    it.gradient_max_norm = eq.rhs().cwiseAbs().maxCoeff();
    if (it.gradient_max_norm <= options_.gradient_tolerance) {
      reason = TerminationReason::kGradientTolerance;
      break;
    }
    bool step_ok = eq.solveDamped(lambda, options_.min_diagonal, options_.max_diagonal, linear_solver, &dx,
                                  &summary.time_schur_s, &summary.time_linear_solve_s);
    double new_cost = cost;
    double model_change = 0.0;
    bool relinearized = false;
    if (step_ok) {
      it.step_norm = dx.norm();
      const double x_norm = ambientNorm(blocks);
      if (it.step_norm <= options_.parameter_tolerance * (x_norm + options_.parameter_tolerance)) {
        reason = TerminationReason::kParameterTolerance;
        break;
      }
      // Exact change of the undamped quadratic model L(dx) = F + g^T dx + 1/2 dx^T H dx, g = -b.
      model_change = dx.dot(eq.rhs()) - 0.5 * eq.quadraticForm(dx);
      for (ParameterBlock* b : blocks) b->backup();
      eq.applyStep(dx);
      eq.saveLinearization();
      relinearized = true;
      eq.setFullTriggs(options_.full_triggs || exact_curvature);
      t_eval = Clock::now();
      step_ok = eq.linearize(pool, &new_cost);
      summary.time_evaluate_s += secondsSince(t_eval);
    }
    const double actual_change = step_ok ? cost - new_cost : 0.0;
    it.cost_change = actual_change;
    it.relative_decrease = (step_ok && model_change > 0.0) ? actual_change / model_change : 0.0;
    if (step_ok && model_change > 0.0 && it.relative_decrease > 0.0) {
      // Accept (Nielsen): lambda *= max(1/3, 1 - (2 rho - 1)^3), nu = 2.
      it.accepted = true;
      ++summary.accepted_steps;
      const double t = 2.0 * it.relative_decrease - 1.0;
      lambda *= std::max(1.0 / 3.0, 1.0 - t * t * t);
      lambda = std::max(lambda, 1e-300);
      nu = 2.0;
      const double old_cost = cost;
      cost = new_cost;
      it.cost = cost;
      it.time_s = secondsSince(t_iter);
      summary.iteration_log.push_back(it);
      ++summary.iterations;
      if (options_.verbose) std::cout << "iter " << it.iteration << " cost " << cost << " lambda " << lambda << "\n";
      if (std::abs(old_cost - cost) <= functionTolerance(options_, old_cost)) {
        reason = TerminationReason::kFunctionTolerance;
        break;
      }
      if (!exact_curvature && old_cost - cost < options_.exact_robust_curvature_below * old_cost) {
        // The next trial point is linearized with the exact robust curvature.
        exact_curvature = true;
        summary.exact_curvature_from_iteration = iter + 2;
      }
    } else {
      // Reject: values and the linearization at x come back.
      if (relinearized) {
        for (ParameterBlock* b : blocks) b->restore();
        eq.restoreLinearization();
      }
      ++summary.rejected_steps;
      it.cost = cost;
      lambda *= nu;
      nu *= 2.0;
      it.time_s = secondsSince(t_iter);
      summary.iteration_log.push_back(it);
      ++summary.iterations;
      // A rejected trial whose cost differs from F by no more than the
      // function tolerance also ends the solve (as Ceres tests every
      // candidate): at the minimum the trial costs differ from F by
      // round-off only, and more damping cannot make them lower.
      if (step_ok && std::isfinite(new_cost) && std::abs(actual_change) <= functionTolerance(options_, cost)) {
        reason = TerminationReason::kFunctionTolerance;
        break;
      }
      if (lambda > options_.max_lambda) {
        reason = TerminationReason::kLambdaTooLarge;
        break;
      }
    }
  }
  summary.final_cost = cost;
  return finish(reason);
}

SolverSummary solve(Problem& problem, const SolverOptions& options) {
  Solver solver(options);
  return solver.solve(problem);
}

}  // namespace balins
