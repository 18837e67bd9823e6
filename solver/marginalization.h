// Marginalization of parameter blocks into a linear prior factor.
//
// Given blocks D to drop, the factors touching D are linearized (Jacobians at
// jacobianValues(), residuals at the current values, robust losses with the
// Triggs correction) into
//   H = [H_dd H_dk; H_kd H_kk],  g = [g_d; g_k]   (g = J^T r, the gradient),
// about each block's linearization point x0 (its stored linearization point if
// it has one, else its current value): with d = x [-] x0 the quadratic model
// is F(d) ~ c + g0^T d + 1/2 d^T H d, g0 = g - H (x_cur [-] x0).
// The dropped part is removed by the Schur complement
//   H* = H_kk - H_kd H_dd^+ H_dk,   g* = g0_k - H_kd H_dd^+ g0_d,
// where ^+ is the pseudo-inverse through the eigen-decomposition with the
// relative threshold `rank_threshold` (eigenvalues below threshold * max are
// treated as zero). H* = V S V^T is then factored the same way into the
// square-root prior
//   r(x) = r0 + J (x [-] x0),  J = S^(1/2) V^T,  r0 = S^(-1/2) V^T g*,
// whose cost 1/2 |r|^2 has gradient g* and Hessian H* at x0.
// K, the kept blocks, are the non-fixed blocks other than D touched by those
// factors; fixed blocks are treated as constants.
// Dropped blocks flagged eliminated (landmarks, e.g. the planes a keyframe
// sees) are removed first when no factor touches two of them: each
// landmark's factors are linearized on their own and the landmark removed
// by its own pseudo-inverse (the same relative threshold, against that
// block's largest eigenvalue). H_dd's landmark part is block diagonal, so
// this is the full elimination at O(landmarks) time and memory instead of
// a dense H and a pseudo-inverse of O(landmarks^3) (300 planes: 3.5 ms
// against 1.3 s). Otherwise all dropped blocks go through one pseudo-inverse.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/factor.h"
#include "solver/problem.h"

namespace balins {

class MarginalizationPrior final : public Factor {
 public:
  // blocks: the kept blocks in the prior's order (for their manifolds and
  // sizes); x0: their linearization points (ambient, concatenated);
  // J: rank x sum(tangent sizes); r0: rank.
  MarginalizationPrior(const std::vector<const ParameterBlock*>& blocks, Eigen::VectorXd x0, Eigen::MatrixXd J,
                       Eigen::VectorXd r0, double cost_offset);

  // Cost model: 1/2 |r0 + J (x [-] x0)|^2 + cost_offset, where [-] is each
  // block's manifold minus. The residual is exact for any x; the Jacobian
  // returned is J, i.e. d r / d delta at x = x0, which is exact where the
  // solver differentiates at x0 (the caller gave the kept blocks x0 as their
  // linearization points: first-estimate Jacobians). Away from x0 on a
  // rotation block the true derivative would be J Jr^-1(x [-] x0); J keeps
  // the prior's information as it was marginalized.
  bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;
  std::string typeName() const override { return "marginalization_prior"; }

  const Eigen::MatrixXd& jacobian() const { return J_; }
  const Eigen::VectorXd& residualAtLinearizationPoint() const { return r0_; }
  const Eigen::VectorXd& linearizationPoint() const { return x0_; }
  // c such that 1/2 |r(x0)|^2 + c equals the quadratic model of the dropped
  // factors' cost at x0 minimized over the dropped blocks. It does not change
  // the minimizer; it lets a user (and the tests) compare costs.
  double costOffset() const { return cost_offset_; }

 private:
  std::vector<std::shared_ptr<const Manifold>> manifolds_;
  std::vector<int> ambient_offsets_;
  std::vector<int> tangent_offsets_;
  Eigen::VectorXd x0_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd r0_;
  double cost_offset_;
};

// The square-root form of a quadratic model with Hessian H (symmetric PSD)
// and gradient g: H = V S V^T over the eigenvalues above
// rank_threshold * max, J = S^1/2 V^T, r0 = S^-1/2 V^T g, so that
// 1/2 |r0 + J d|^2 has Hessian H and gradient g at d = 0 (on the range of H).
// J has one row per kept eigenvalue (possibly none).
struct SquareRootForm {
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;
};
SquareRootForm squareRootForm(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, double rank_threshold);

struct MarginalizationOptions {
  // Eigenvalues of H_dd and H* below rank_threshold * (largest eigenvalue) are
  // treated as zero (null space: unobservable directions such as global yaw).
  double rank_threshold = 1e-12;
  // true: marginalize() also updates the problem: removes the factors that
  // touch the dropped blocks and the dropped blocks, and adds the prior over
  // the kept blocks. It never sets or clears linearization points: whether
  // the kept blocks are differentiated at x0 from now on (first-estimate
  // Jacobians) is the caller's policy.
  bool apply_to_problem = true;
  // Factors, among those touching the dropped blocks, whose information the
  // caller will measure again after the marginalization: a sliding window
  // that re-associates its keyframes each solve re-creates the same-plane
  // constraints among the keyframes it keeps. Their information (each
  // dropped landmark they touch minimized out with them alone) is
  // subtracted from the prior, so that it is not counted twice; what stays
  // is what the dropped blocks' own factors add to it. Each must touch kept
  // blocks and dropped landmarks only.
  std::vector<FactorId> remeasured;
};

struct MarginalizationResult {
  std::shared_ptr<MarginalizationPrior> prior;  // null if nothing was kept
  std::vector<ParameterBlock*> kept_blocks;     // the prior's blocks, in problem order
  FactorId prior_id = 0;                        // id in the problem (apply_to_problem)
  int rank = 0;                                 // residual size of the prior
  int num_marginalized_factors = 0;
};

// Marginalizes `drop` (blocks of `problem`). Throws std::invalid_argument if a
// block is not in the problem, and std::runtime_error if a touching factor
// cannot be evaluated.
MarginalizationResult marginalize(Problem& problem, const std::vector<ParameterBlock*>& drop,
                                  const MarginalizationOptions& options = {});

}  // namespace balins
