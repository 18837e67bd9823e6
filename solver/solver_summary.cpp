// Printing of SolverSummary (declared in levenberg_marquardt.h).
#include <cstdarg>
#include <cstdio>
#include <ostream>
#include <string>

#include "solver/levenberg_marquardt.h"

namespace balins {

const char* toString(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kNotRun: return "not run";
    case TerminationReason::kFunctionTolerance: return "function tolerance reached";
    case TerminationReason::kGradientTolerance: return "gradient tolerance reached";
    case TerminationReason::kParameterTolerance: return "parameter tolerance reached";
    case TerminationReason::kMaxIterations: return "maximum number of iterations";
    case TerminationReason::kLambdaTooLarge: return "no acceptable step (damping too large)";
    case TerminationReason::kInitialCostFailed: return "a factor could not be evaluated";
    case TerminationReason::kNoParameters: return "nothing to optimize";
  }
  return "unknown";
}

const char* terminationToken(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kNotRun: return "not_run";
    case TerminationReason::kFunctionTolerance: return "function_tolerance";
    case TerminationReason::kGradientTolerance: return "gradient_tolerance";
    case TerminationReason::kParameterTolerance: return "parameter_tolerance";
    case TerminationReason::kMaxIterations: return "max_iterations";
    case TerminationReason::kLambdaTooLarge: return "lambda_too_large";
    case TerminationReason::kInitialCostFailed: return "initial_cost_failed";
    case TerminationReason::kNoParameters: return "no_parameters";
  }
  return "unknown";
}

bool isConverged(TerminationReason reason) {
  return reason == TerminationReason::kFunctionTolerance || reason == TerminationReason::kGradientTolerance ||
         reason == TerminationReason::kParameterTolerance;
}

bool SolverSummary::converged() const { return isConverged(termination); }

namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  return buffer;
}

}  // namespace

std::string SolverSummary::briefReport() const {
  return format("cost %.6e -> %.6e, %d iterations (%d accepted, %d rejected), %s, %.3f ms", initial_cost,
                final_cost, iterations, accepted_steps, rejected_steps, toString(termination), time_total_s * 1e3);
}

std::string SolverSummary::report() const {
  std::string out;
  out += format("%4s %14s %12s %10s %10s %10s %10s %4s %10s\n", "iter", "cost", "cost_change", "|gradient|",
                "|step|", "tr_ratio", "lambda", "acc", "iter_ms");
  out += format("%4d %14.6e\n", 0, initial_cost);
  for (const IterationSummary& it : iteration_log) {
    out += format("%4d %14.6e %12.4e %10.3e %10.3e %10.3e %10.3e %4s %10.3f\n", it.iteration, it.cost, it.cost_change,
                  it.gradient_max_norm, it.step_norm, it.relative_decrease, it.lambda, it.accepted ? "yes" : "no",
                  it.time_s * 1e3);
  }
  out += "\n";
  out += format("%-24s %s\n", "linear solver", linear_solver.c_str());
  out += format("%-24s %d (%d eliminated)\n", "parameter blocks", num_parameter_blocks, num_eliminated_blocks);
  out += format("%-24s %d factors, %d residuals\n", "factors", num_factors, num_residuals);
  out += format("%-24s %d\n", "reduced system size", reduced_size);
  out += format("%-24s %d\n", "threads", num_threads);
  out += format("%-24s %.6e\n", "initial cost", initial_cost);
  out += format("%-24s %.6e\n", "final cost", final_cost);
  out += format("%-24s %d (%d accepted, %d rejected)\n", "iterations", iterations, accepted_steps, rejected_steps);
  out += format("%-24s %10.3f ms\n", "time structure", time_structure_s * 1e3);
  out += format("%-24s %10.3f ms\n", "time evaluate+assemble", time_evaluate_s * 1e3);
  out += format("%-24s %10.3f ms\n", "time Schur+damping", time_schur_s * 1e3);
  out += format("%-24s %10.3f ms\n", "time linear solve", time_linear_solve_s * 1e3);
  out += format("%-24s %10.3f ms\n", "time cost", time_cost_s * 1e3);
  out += format("%-24s %10.3f ms\n", "time total", time_total_s * 1e3);
  out += format("%-24s %s\n", "termination", toString(termination));
  return out;
}

std::ostream& operator<<(std::ostream& os, const SolverSummary& summary) { return os << summary.report(); }

}  // namespace balins
