// The Gauss-Newton normal equations of a set of factors, with Schur
// elimination (solver internal; used by the LM solver and by marginalization).
//
// Unknowns: the given variable blocks' tangent steps, ordered as the reduced
// blocks R (in the given order) followed by the eliminated blocks E.
//
//   [H_rr  H_re] [dx_r]   [b_r]       H = sum_f J_f^T J_f,  b = -sum_f J_f^T r_f
//   [H_er  H_ee] [dx_e] = [b_e]       (robust factors: see "Triggs" below)
//
// A factor with a second-order term (Factor::hasCurvature(), factor.h) adds
// rho'(s) C_f to H beside its J_f^T J_f, in every block H_rr, H_re, H_ee it
// writes, so the Schur complement, quadraticForm() (LM's model cost change),
// denseHessian() and marginalization all see it; b is unchanged.
//
// H_ee is block diagonal (a factor may touch at most one eliminated block), so
// with the damped A_e = H_ee,e + lambda D_e:
//   S     = H_rr + lambda D_r - sum_e H_re,e A_e^-1 H_er,e
//   rhs   = b_r - sum_e H_re,e A_e^-1 b_e
//   S dx_r = rhs,   dx_e = A_e^-1 (b_e - H_er,e dx_r)        (back-substitution)
// S's pattern (H_rr's plus the fill of every e's pair of reduced blocks) is
// built once in build(); linearize() and solveDamped() only write values.
// Dense reduced layout (dense_reduced): H_rr is one n x n column-major array;
// a factor's reduced pairs go to H(off_lo, off_hi) computed from its slots'
// offsets (no per-pair table; pairs touching an eliminated block keep the
// table). Without eliminated blocks S is H_rr itself and solveDamped() hands
// the damping to the solver as a diagonal shift (no copy of H_rr).
//
// Triggs correction (Triggs et al., "Bundle adjustment - a modern synthesis",
// sec. 4.3): for cost 1/2 rho(s), s = |r|^2, the exact gradient is
// rho' J^T r and the Hessian (dropping second derivatives of r) is
// J^T (rho' I + 2 rho'' r r^T) J. Writing J~ = sqrt(rho') (I - alpha r r^T / s) J
// with alpha = 1 - sqrt(1 + 2 s rho'' / rho') gives J~^T J~ equal to that
// Hessian; the gradient is always the exact rho' J^T r.
// Where rho'' > 0 the correction adds curvature and is always applied. Where
// rho'' < 0 (Huber's linear zone, all of Cauchy) it removes curvature along r:
// with 1 + 2 s rho''/rho' clamped at 0 it is exactly 0 in Huber's linear zone,
// so a scalar residual there contributes no curvature at all. Measured on the
// sliding-window benchmark (300 scalar plane-point factors, Huber) that
// stalls LM (cost 1.27e4 after 100 iterations against 115 with the
// first-order weight), so by default the rho'' < 0 case uses the first-order
// weight J~ = sqrt(rho') J (as Ceres does); full_triggs selects the clamped
// correction everywhere.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "solver/block_matrix.h"
#include "solver/linear_solver.h"
#include "solver/problem.h"
#include "solver/thread_pool.h"

namespace balins {

// The robust-loss weights of one factor (see above).
struct RobustWeights {
  double gradient_scale = 1.0;  // rho'
  double sqrt_rho1 = 1.0;       // sqrt(rho')
  double alpha_over_s = 0.0;    // alpha / s
};
// If cost is non-null, 1/2 rho(s) (1/2 s without a loss) is added to it.
RobustWeights robustWeights(const LossFunction* loss, double squared_norm, bool full_triggs = false,
                            double* cost = nullptr);

class NormalEquations {
 public:
  NormalEquations();
  ~NormalEquations();

  // variables: the blocks that move; the others are constants. eliminate:
  // blocks flagged isEliminated() go to E. dense_reduced: S is stored dense.
  // Throws std::invalid_argument if a factor touches two eliminated blocks.
  void build(const std::vector<const FactorEntry*>& factors, const std::vector<ParameterBlock*>& variables,
             bool eliminate, bool dense_reduced);

  // H and b at the current values (Jacobians at jacobianValues()). Returns
  // false if a factor fails or gives non-finite values; a factor's exception
  // propagates. With a pool of n > 1 threads the factors are split into
  // min(n, factors / 64 + 1) contiguous parts with private accumulators,
  // summed in part order: the result depends on that number of parts, not
  // on the schedule, and differs from one part's only by the rounding of
  // the sums' order. nullptr: the calling thread, one part.
  // If cost is non-null it receives the total cost at these values (the
  // same residual evaluations), so LM needs no separate cost pass.
  bool linearize(ThreadPool* pool = nullptr, double* cost = nullptr);
  // Keeps the current H, b aside (O(1) swaps) before linearizing at a trial
  // point; restoreLinearization() brings them back when the step is rejected.
  void saveLinearization();
  void restoreLinearization();
  // Triggs correction also where rho'' < 0 (see above). Default false.
  void setFullTriggs(bool full) { full_triggs_ = full; }

  // Solves (H + lambda D) dx = b, D = clamp(diag H, min_diag, max_diag),
  // through the Schur complement; dx is in the full order (R then E).
  bool solveDamped(double lambda, double min_diag, double max_diag, ReducedLinearSolver& solver,
                   Eigen::VectorXd* dx, double* time_schur_s = nullptr, double* time_solve_s = nullptr);

  // dx^T H dx with the undamped H.
  double quadraticForm(const Eigen::VectorXd& dx) const;
  // Full H as a dense matrix (tests, marginalization), same order as dx.
  Eigen::MatrixXd denseHessian() const;
  // The information of the reduced blocks with the eliminated ones
  // marginalized out, undamped, as a dense matrix in the reduced order:
  //   S = H_rr - sum_e H_re,e H_ee,e^+ H_er,e,
  // H_ee^+ the pseudo-inverse through the eigen-decomposition with the
  // relative threshold rank_threshold (an eliminated block without
  // information in some direction, such as a plane fitted to nearly
  // collinear points, then contributes nothing along it).
  // reduced_rhs (optional): the matching right-hand side
  //   b_r - sum_e H_re,e H_ee,e^+ b_e,
  // so that S dx_r = reduced_rhs is the Gauss-Newton step of the reduced
  // blocks with the eliminated ones optimized.
  Eigen::MatrixXd reducedInformation(double rank_threshold = 1e-12, Eigen::VectorXd* reduced_rhs = nullptr) const;

  // x_i = x_i [+] dx_i for every variable block.
  void applyStep(const Eigen::VectorXd& dx) const;

  const Eigen::VectorXd& rhs() const { return b_; }  // b = -gradient, full order
  const std::vector<ParameterBlock*>& orderedBlocks() const { return ordered_; }
  const std::vector<int>& blockOffsets() const { return ordered_offsets_; }
  int reducedSize() const { return reduced_size_; }
  int totalSize() const { return total_size_; }
  int numReducedBlocks() const { return num_reduced_; }
  int numEliminatedBlocks() const { return static_cast<int>(ordered_.size()) - num_reduced_; }
  int numResiduals() const { return num_residuals_; }
  const BlockSymmetricMatrix& reducedHessian() const { return h_rr_; }  // undamped H_rr
  // S of the last solveDamped; without eliminated blocks only its pattern
  // (S = H_rr, the damping is passed to the solver as a diagonal shift).
  const BlockSymmetricMatrix& schurMatrix() const { return s_; }
  // Fraction of S's full matrix in its pattern (1 if dense).
  double schurFill() const { return s_.upperFill(); }

 private:
  struct Plan;
  std::unique_ptr<Plan> plan_;
  std::vector<ParameterBlock*> ordered_;
  std::vector<int> ordered_offsets_;
  int num_reduced_ = 0;
  int reduced_size_ = 0;
  int total_size_ = 0;
  int num_residuals_ = 0;
  bool full_triggs_ = false;
  BlockSymmetricMatrix h_rr_;
  BlockSymmetricMatrix s_;
  std::vector<double> h_ee_;   // per e: n_e x n_e column-major
  std::vector<double> h_er_;   // per (e, r): n_e x n_r column-major
  std::vector<double> a_inv_;  // per e: damped inverse of the last solve
  Eigen::VectorXd b_;
  Eigen::VectorXd shift_;      // damping of the last solveDamped without eliminated blocks
  std::vector<double> saved_rr_, saved_ee_, saved_er_;
  Eigen::VectorXd saved_b_;
};

}  // namespace balins
