// Levenberg-Marquardt on a Problem (docs/design.md, "Solver").
//
// Each iteration:
//   1. linearize: H = sum J^T W J, b = -sum J^T W r over all factors (robust
//      losses through the Triggs correction, fixed blocks dropped), into a
//      block-sparse symmetric matrix whose pattern is built once per
//      structure change. Small reduced systems (kAutomatic: up to
//      dense_max_size unknowns, or up to 4 x dense_max_size with a Schur
//      fill >= dense_min_fill; kDense always) use the dense layout instead:
//      one n x n column-major array whose upper triangle the factors write
//      straight into from their blocks' offsets (a scalar residual as column
//      axpys of its single Jacobian row), factored by an in-place LLT with
//      the damping passed as a diagonal shift. A BA-LINS window (172
//      unknowns, ~300 factors over 5-11 states) is effectively dense, so this
//      is its path;
//   2. damp: H_ii += lambda * clamp(H_ii, min_diagonal, max_diagonal);
//   3. eliminate the blocks marked `eliminated` by Schur complement, solve the
//      reduced system (dense LLT / LDLT fallback, or CHOLMOD), back-substitute;
//   4. model cost change  L(0) - L(dx) = dx^T b - 1/2 dx^T H dx  (undamped H,
//      the exact quadratic model); gain ratio rho = (F(x) - F(x [+] dx)) / that;
//   5. rho > 0: accept, lambda *= max(1/3, 1 - (2 rho - 1)^3), nu = 2 (Nielsen);
//      otherwise (or a non-finite / failed step) reject: restore the values,
//      lambda *= nu, nu *= 2.
// Stops on: |dF| <= max(function_tolerance * F, function_tolerance_absolute)
// for a trial step, accepted or not
// (Ceres tests every candidate the same way), max |g| <= gradient_tolerance,
// |dx| <= parameter_tolerance * (|x| + parameter_tolerance), max_iterations,
// lambda > max_lambda, or a failed first evaluation.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "solver/problem.h"
#include "solver/thread_pool.h"

namespace balins {

enum class LinearSolverType {
  kAutomatic,  // dense up to dense_max_size reduced unknowns (4x that with a fill >= dense_min_fill), else CHOLMOD
  kDense,      // dense LLT with LDLT fallback
  kCholmod,    // CHOLMOD supernodal / simplicial Cholesky (analysis once per structure)
};

struct SolverOptions {
  int max_iterations = 50;               // LM iterations (accepted + rejected)
  double function_tolerance = 1e-10;     // stop when |F_old - F_trial| <= tol * F_old (any trial step)
  // ... or <= this absolute amount (cost units; 0: off). With whitened
  // residuals the cost is 1/2 chi^2, so this is a statistical scale: a step
  // that lowers it by c moves the estimate by about sqrt(2 c) of its
  // standard deviation (Mahalanobis length of a Gauss-Newton step).
  double function_tolerance_absolute = 0.0;
  double gradient_tolerance = 1e-12;     // stop when max_i |g_i| <= tol (g = J^T r in tangent space)
  double parameter_tolerance = 1e-10;    // stop when |dx| <= tol * (|x| + tol)
  double initial_lambda = 1e-4;          // initial damping factor
  double max_lambda = 1e32;              // give up when lambda grows beyond this
  double min_diagonal = 1e-6;            // damping uses lambda * clamp(H_ii, min_diagonal, max_diagonal)
  double max_diagonal = 1e32;
  LinearSolverType linear_solver = LinearSolverType::kAutomatic;
  int dense_max_size = 1000;             // kAutomatic: dense up to this many reduced unknowns ...
  double dense_min_fill = 0.25;          // ... or up to 4x as many when the reduced matrix is at least this full
  // Assembly threads: the Solver keeps a ThreadPool of this many from its
  // first solve on (thread_pool.h); 1 = the calling thread only, no thread
  // created. The result depends on the number (the assembly's sums are
  // added in parts, normal_equations.h), never on the schedule.
  int num_threads = 1;
  // A pool to use instead (not owned; it must outlive the solves): lets a
  // caller share one pool between the solver and its other parallel work.
  // Overrides num_threads when set.
  ThreadPool* pool = nullptr;
  bool full_triggs = false;              // Triggs correction also where rho'' < 0 (normal_equations.h)
  // Switch to the full Triggs correction (the exact Gauss-Newton curvature of
  // the robust cost) once an accepted step lowers the cost by less than this
  // fraction; 0 = never (the default). Why: the first-order weight
  // sqrt(rho') J (Ceres' choice, the default here) over-states the curvature
  // of residuals in a loss's outer zone (Huber's linear zone has none along
  // r), so near the minimum LM converges only linearly; the full correction
  // from the start removes that curvature while the outer-zone set is still
  // changing, and then needs more damped steps. Switching once the steps
  // become small keeps the robust start and ends Newton-like (iteration
  // counts on bench_solver's window: docs/measurements.md).
  double exact_robust_curvature_below = 0.0;
  bool verbose = false;                  // print one summary row per iteration to stdout
};

enum class TerminationReason {
  kNotRun,
  kFunctionTolerance,
  kGradientTolerance,
  kParameterTolerance,
  kMaxIterations,
  kLambdaTooLarge,      // no acceptable step even with maximal damping
  kInitialCostFailed,   // some factor could not be evaluated at the initial values
  kNoParameters,        // nothing to optimize (every block fixed, or no factors)
};
const char* toString(TerminationReason reason);
// One word for tables and CSV files: "function_tolerance", "max_iterations", ...
const char* terminationToken(TerminationReason reason);
// Ended on a tolerance (function, gradient or parameter): converged.
bool isConverged(TerminationReason reason);

struct IterationSummary {
  int iteration = 0;
  double cost = 0.0;               // cost after this iteration (the accepted value)
  double cost_change = 0.0;        // F_old - F_new of the trial step (0 if non-finite)
  double gradient_max_norm = 0.0;  // max |g| at the start of the iteration
  double step_norm = 0.0;          // |dx|
  double relative_decrease = 0.0;  // gain ratio rho
  double lambda = 0.0;             // damping used for this step
  bool accepted = false;
  double time_s = 0.0;             // wall time of the iteration
};

struct SolverSummary {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;
  int accepted_steps = 0;
  int rejected_steps = 0;
  TerminationReason termination = TerminationReason::kNotRun;
  std::string linear_solver;       // "dense", "cholmod"
  int num_parameter_blocks = 0;    // free (not fixed) blocks
  int num_eliminated_blocks = 0;
  int num_factors = 0;
  int num_residuals = 0;
  int reduced_size = 0;            // unknowns of the reduced (Schur) system
  int num_threads = 1;
  // First iteration linearized with the full Triggs correction after the
  // SolverOptions::exact_robust_curvature_below switch (0: no switch).
  int exact_curvature_from_iteration = 0;
  // Time per phase (s).
  double time_structure_s = 0.0;   // pattern, ordering, symbolic analysis
  double time_evaluate_s = 0.0;    // factor evaluation, cost and Hessian assembly (trial points included)
  double time_schur_s = 0.0;       // damping, Schur complement, back-substitution
  double time_linear_solve_s = 0.0;
  double time_cost_s = 0.0;        // separate cost evaluations (only for a problem with nothing to optimize)
  double time_total_s = 0.0;
  std::vector<IterationSummary> iteration_log;

  bool converged() const;  // terminated on a tolerance
  // Ceres-like report: one row per iteration, then totals and the reason.
  std::string report() const;
  // One line: "cost a -> b, N iterations (acc/rej), reason, time".
  std::string briefReport() const;
};
std::ostream& operator<<(std::ostream& os, const SolverSummary& summary);

// A solver keeps the Hessian pattern and the CHOLMOD symbolic factorization
// between solves while the problem's structure (structureVersion() and the
// blocks' fixed / eliminated flags) does not change. Not thread-safe.
class Solver {
 public:
  explicit Solver(SolverOptions options = {});
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  const SolverOptions& options() const { return options_; }
  SolverOptions& mutableOptions() { return options_; }

  // Minimizes the problem's cost; the blocks hold the result. Throws
  // std::invalid_argument on a structural error (two eliminated blocks in one
  // factor), never on a numerical one (those end in a termination reason).
  SolverSummary solve(Problem& problem);

 private:
  SolverOptions options_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot convenience: Solver(options).solve(problem).
SolverSummary solve(Problem& problem, const SolverOptions& options = {});

}  // namespace balins
