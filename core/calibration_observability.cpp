#include "core/calibration_observability.h"

#include <algorithm>
#include <unordered_set>
#include <vector>

#include <Eigen/Eigenvalues>

#include "solver/normal_equations.h"
#include "solver/pseudo_inverse.h"

namespace balins {
namespace {

// Tangent offsets of `targets` in the reduced system of `eq`, or empty if
// one is not there.
std::vector<int> targetIndices(const NormalEquations& eq, const std::vector<const ParameterBlock*>& targets) {
  std::vector<int> indices;
  for (const ParameterBlock* t : targets) {
    const auto& blocks = eq.orderedBlocks();
    const auto it = std::find(blocks.begin(), blocks.end(), t);
    if (it == blocks.end()) return {};
    const int offset = eq.blockOffsets()[static_cast<std::size_t>(it - blocks.begin())];
    if (offset + t->tangentSize() > eq.reducedSize()) return {};
    for (int k = 0; k < t->tangentSize(); ++k) indices.push_back(offset + k);
  }
  return indices;
}

}  // namespace

bool calibrationEvidence(const Problem& problem, const std::vector<FactorId>& measurements,
                         const std::vector<const ParameterBlock*>& targets, CalibrationEvidence* evidence) {
  std::vector<const FactorEntry*> factors;
  std::unordered_set<const ParameterBlock*> touched;
  for (const FactorId id : measurements) {
    factors.push_back(&problem.factor(id));
    for (const ParameterBlock* b : factors.back()->blocks) touched.insert(b);
  }
  std::vector<ParameterBlock*> variables;
  for (const auto& b : problem.parameterBlocks()) {
    if (!b->isFixed() && touched.count(b.get())) variables.push_back(b.get());
  }
  NormalEquations eq;
  eq.build(factors, variables, /*eliminate=*/true, /*dense_reduced=*/true);
  if (!eq.linearize()) return false;
  Eigen::VectorXd b;
  const Eigen::MatrixXd S = eq.reducedInformation(1e-12, &b);
  const std::vector<int> c = targetIndices(eq, targets);
  if (c.empty()) return false;
  std::vector<int> others;
  for (int i = 0; i < eq.reducedSize(); ++i) {
    if (std::find(c.begin(), c.end(), i) == c.end()) others.push_back(i);
  }
  Eigen::MatrixXd I = S(c, c);
  Eigen::VectorXd g = b(c);
  if (!others.empty()) {
    // Pseudo-inverse: without the priors the gauge (position, yaw) is a
    // null space of S_oo, and so is a bias no window factor constrains.
    const Eigen::MatrixXd S_oo_pinv = pseudoInverse(S(others, others), 1e-12);
    const Eigen::MatrixXd S_oc = S(others, c);
    I -= S_oc.transpose() * S_oo_pinv * S_oc;
    g -= S_oc.transpose() * (S_oo_pinv * b(others));
  }
  if (!I.allFinite() || !g.allFinite()) return false;
  evidence->information = 0.5 * (I + I.transpose());
  evidence->rhs = g;
  return true;
}

Eigen::MatrixXd heldDirectionRows(const CalibrationEvidence& evidence, const Eigen::VectorXd& stds,
                                  const ObservabilityRule& rule) {
  // In guess sigmas: y = S^-1 dx, information S I S, rhs S g.
  const Eigen::MatrixXd scaled = stds.asDiagonal() * evidence.information * stds.asDiagonal();
  const Eigen::VectorXd scaled_rhs = stds.asDiagonal() * evidence.rhs;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
  std::vector<int> held;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    const double ratio = es.eigenvalues()[i];
    // The step along v is (v . S g) / ratio, its std 1 / sqrt(ratio).
    const double projected = es.eigenvectors().col(i).dot(scaled_rhs);
    const bool significant = ratio >= 1.0 && projected * projected / ratio >= rule.correction_chi2;
    if (!(ratio >= rule.min_ratio) && !significant) held.push_back(i);
  }
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(held.size()), stds.size());
  for (std::size_t k = 0; k < held.size(); ++k) {
    rows.row(static_cast<Eigen::Index>(k)) = es.eigenvectors().col(held[k]).transpose() * stds.cwiseInverse().asDiagonal();
  }
  return rows;
}

}  // namespace balins
