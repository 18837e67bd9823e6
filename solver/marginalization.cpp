#include "solver/marginalization.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include <Eigen/Eigenvalues>

#include "solver/normal_equations.h"
#include "solver/pseudo_inverse.h"

namespace balins {

namespace {

std::vector<int> tangentSizesOf(const std::vector<const ParameterBlock*>& blocks) {
  std::vector<int> sizes;
  for (const ParameterBlock* b : blocks) sizes.push_back(b->tangentSize());
  return sizes;
}

// A quadratic model c + g^T d + 1/2 d^T H d.
struct QuadraticModel {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double c = 0.0;
};

// The factors' quadratic model over `variables` (in that order) about the
// blocks' linearization points x0 (their stored one, else the current
// value): with d_cur = x_cur [-] x0, g0 = g - H d_cur and
// c = F - g^T d_cur + 1/2 d_cur^T H d_cur (F the factors' cost).
QuadraticModel modelAtLinearizationPoints(const std::vector<const FactorEntry*>& factors,
                                          const std::vector<ParameterBlock*>& variables) {
  NormalEquations eq;
  eq.build(factors, variables, /*eliminate=*/false, /*dense_reduced=*/true);
  if (!eq.linearize()) throw std::runtime_error("marginalize: a factor touching the dropped blocks failed");
  const Eigen::MatrixXd H = eq.denseHessian();
  const Eigen::VectorXd g = -eq.rhs();
  double factors_cost = 0.0;
  for (const FactorEntry* f : factors) {
    Eigen::VectorXd r(f->factor->residualSize());
    if (!evaluateFactor(*f, r.data(), nullptr))
      throw std::runtime_error("marginalize: factor " + std::to_string(f->id) + " failed");
    double s = r.squaredNorm();
    if (f->loss) {
      double rho[3];
      f->loss->evaluate(s, rho);
      s = rho[0];
    }
    factors_cost += 0.5 * s;
  }
  Eigen::VectorXd d_cur = Eigen::VectorXd::Zero(eq.totalSize());
  const std::vector<ParameterBlock*>& order = eq.orderedBlocks();
  const std::vector<int>& offsets = eq.blockOffsets();
  for (std::size_t i = 0; i < order.size(); ++i)
    if (order[i]->hasLinearizationPoint())
      order[i]->manifold().minus(order[i]->values(), order[i]->linearizationPoint(), d_cur.data() + offsets[i]);
  return {H, g - H * d_cur, factors_cost - g.dot(d_cur) + 0.5 * d_cur.dot(H * d_cur)};
}

// The model over `retained` with every landmark minimized out. The factors
// of one landmark touch it and retained blocks only, so each landmark's
// group is linearized over [retained, landmark] and its landmark removed by
//   H_aa -= H_ae H_ee^+ H_ea,  g_a -= H_ae H_ee^+ g_e,  c -= 1/2 g_e^T H_ee^+ g_e;
// the sum over the groups (and the factors of no landmark) is the full
// elimination of the block-diagonal landmark part, at O(landmarks) cost and
// memory instead of a pseudo-inverse of the whole dropped part.
QuadraticModel modelWithoutLandmarks(const std::vector<const FactorEntry*>& factors,
                                     const std::vector<ParameterBlock*>& retained,
                                     const std::vector<ParameterBlock*>& landmarks, double threshold) {
  std::unordered_map<const ParameterBlock*, std::size_t> group_of;
  for (std::size_t l = 0; l < landmarks.size(); ++l) group_of[landmarks[l]] = l + 1;
  std::vector<std::vector<const FactorEntry*>> groups(landmarks.size() + 1);  // 0: no landmark
  for (const FactorEntry* f : factors) {
    std::size_t group = 0;
    for (const ParameterBlock* b : f->blocks) {
      auto it = group_of.find(b);
      if (it != group_of.end()) group = it->second;
    }
    groups[group].push_back(f);
  }
  QuadraticModel model = modelAtLinearizationPoints(groups[0], retained);
  const int n_a = static_cast<int>(model.g.size());
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    if (groups[l + 1].empty()) continue;
    std::vector<ParameterBlock*> variables = retained;
    variables.push_back(landmarks[l]);
    const QuadraticModel m = modelAtLinearizationPoints(groups[l + 1], variables);
    const int ne = landmarks[l]->tangentSize();
    const Eigen::MatrixXd inv = pseudoInverse(m.H.bottomRightCorner(ne, ne), threshold);
    const Eigen::MatrixXd W = m.H.topRightCorner(n_a, ne) * inv;
    model.H += m.H.topLeftCorner(n_a, n_a) - W * m.H.bottomLeftCorner(ne, n_a);
    model.g += m.g.head(n_a) - W * m.g.tail(ne);
    model.c += m.c - 0.5 * m.g.tail(ne).dot(inv * m.g.tail(ne));
  }
  return model;
}

// The dropped blocks flagged eliminated (landmarks) that can go first: all
// of them if no factor touches two, else none.
std::vector<ParameterBlock*> landmarksToEliminateFirst(const std::vector<ParameterBlock*>& dropped,
                                                       const std::vector<const FactorEntry*>& factors) {
  std::unordered_set<const ParameterBlock*> landmarks;
  for (ParameterBlock* b : dropped)
    if (b->isEliminated()) landmarks.insert(b);
  for (const FactorEntry* f : factors) {
    const auto count =
        std::count_if(f->blocks.begin(), f->blocks.end(), [&](const ParameterBlock* b) { return landmarks.count(b); });
    if (count > 1) return {};
  }
  std::vector<ParameterBlock*> ordered;
  for (ParameterBlock* b : dropped)
    if (landmarks.count(b)) ordered.push_back(b);
  return ordered;
}

// The model of the `ids` among `factors` over `kept`, the landmarks they
// touch minimized out with them alone.
QuadraticModel remeasuredModel(const std::vector<const FactorEntry*>& factors, const std::vector<FactorId>& ids,
                               const std::vector<ParameterBlock*>& kept, const std::vector<ParameterBlock*>& landmarks,
                               double threshold) {
  const std::unordered_set<FactorId> wanted(ids.begin(), ids.end());
  const std::unordered_set<const ParameterBlock*> kept_set(kept.begin(), kept.end());
  const std::unordered_set<const ParameterBlock*> landmark_set(landmarks.begin(), landmarks.end());
  std::vector<const FactorEntry*> chosen;
  for (const FactorEntry* f : factors) {
    if (!wanted.count(f->id)) continue;
    for (const ParameterBlock* b : f->blocks) {
      if (!b->isFixed() && !kept_set.count(b) && !landmark_set.count(b)) {
        throw std::invalid_argument("marginalize: remeasured factor " + std::to_string(f->id) + " touches block '" +
                                    b->name() + "', neither kept nor a dropped landmark");
      }
    }
    chosen.push_back(f);
  }
  if (chosen.size() != wanted.size()) {
    throw std::invalid_argument("marginalize: a remeasured factor does not touch the dropped blocks");
  }
  return modelWithoutLandmarks(chosen, kept, landmarks, threshold);
}

}  // namespace

SquareRootForm squareRootForm(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, double rank_threshold) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (H + H.transpose()));
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double limit = rank_threshold * std::max(ev.size() ? ev.maxCoeff() : 0.0, 0.0);
  std::vector<int> keep;
  for (int i = 0; i < ev.size(); ++i)
    if (ev[i] > limit && ev[i] > 0.0) keep.push_back(i);
  SquareRootForm root;
  root.J.resize(static_cast<Eigen::Index>(keep.size()), H.cols());
  root.r0.resize(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const double s = std::sqrt(ev[keep[k]]);
    const Eigen::VectorXd v = es.eigenvectors().col(keep[k]);
    root.J.row(static_cast<Eigen::Index>(k)) = s * v.transpose();
    root.r0[static_cast<Eigen::Index>(k)] = v.dot(g) / s;
  }
  return root;
}

MarginalizationPrior::MarginalizationPrior(const std::vector<const ParameterBlock*>& blocks, Eigen::VectorXd x0,
                                           Eigen::MatrixXd J, Eigen::VectorXd r0, double cost_offset)
    : Factor(static_cast<int>(r0.size()), tangentSizesOf(blocks)),
      x0_(std::move(x0)),
      J_(std::move(J)),
      r0_(std::move(r0)),
      cost_offset_(cost_offset) {
  int ambient = 0;
  int tangent = 0;
  for (const ParameterBlock* b : blocks) {
    manifolds_.push_back(b->manifoldPtr());
    ambient_offsets_.push_back(ambient);
    tangent_offsets_.push_back(tangent);
    ambient += b->ambientSize();
    tangent += b->tangentSize();
  }
  if (x0_.size() != ambient || J_.cols() != tangent || J_.rows() != r0_.size())
    throw std::invalid_argument("MarginalizationPrior: sizes of x0 / J / r0 do not match the blocks");
}

// Cost model (see the header): 1/2 |r0 + J (x [-] x0)|^2 (+ costOffset(),
// which the solver never needs). r is exact for any x; the Jacobian is J,
// the derivative at x = x0, where first-estimate Jacobians evaluate it.
bool MarginalizationPrior::evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const int n = numBlocks();
  Eigen::VectorXd delta(J_.cols());
  for (int i = 0; i < n; ++i)
    manifolds_[i]->minus(parameters[i], x0_.data() + ambient_offsets_[i], delta.data() + tangent_offsets_[i]);
  Eigen::Map<Eigen::VectorXd> r(residuals, residualSize());
  r = r0_ + J_ * delta;
  if (jacobians) {
    for (int i = 0; i < n; ++i) {
      if (!jacobians[i]) continue;
      Eigen::Map<RowMajorMatrixXd> Ji(jacobians[i], residualSize(), tangentSizes()[i]);
      Ji = J_.middleCols(tangent_offsets_[i], tangentSizes()[i]);
    }
  }
  return r.allFinite();
}

MarginalizationResult marginalize(Problem& problem, const std::vector<ParameterBlock*>& drop,
                                  const MarginalizationOptions& options) {
  MarginalizationResult result;
  std::unordered_set<const ParameterBlock*> drop_set;
  for (ParameterBlock* b : drop) {
    if (!problem.hasParameterBlock(b))
      throw std::invalid_argument("marginalize: block '" + (b ? b->name() : std::string()) +
                                  "' is not in the problem");
    drop_set.insert(b);
  }
  // Factors touching a dropped block, and the kept blocks they reach.
  std::vector<const FactorEntry*> factors;
  std::vector<FactorId> factor_ids;
  std::unordered_set<const ParameterBlock*> kept_set;
  for (const FactorEntry& f : problem.factors()) {
    const bool touches =
        std::any_of(f.blocks.begin(), f.blocks.end(), [&](const ParameterBlock* b) { return drop_set.count(b) != 0; });
    if (!touches) continue;
    factors.push_back(&f);
    factor_ids.push_back(f.id);
    for (const ParameterBlock* b : f.blocks)
      if (!drop_set.count(b) && !b->isFixed()) kept_set.insert(b);
  }
  std::vector<ParameterBlock*> kept, dropped;
  for (const auto& b : problem.parameterBlocks()) {
    if (kept_set.count(b.get())) kept.push_back(b.get());
    if (drop_set.count(b.get()) && !b->isFixed()) dropped.push_back(b.get());
  }
  // Dropped landmarks go first (modelWithoutLandmarks), the other dropped blocks after them.
  const std::vector<ParameterBlock*> landmarks = landmarksToEliminateFirst(dropped, factors);
  {
    const std::unordered_set<const ParameterBlock*> landmark_set(landmarks.begin(), landmarks.end());
    std::vector<ParameterBlock*> others;
    for (ParameterBlock* b : dropped)
      if (!landmark_set.count(b)) others.push_back(b);
    dropped = std::move(others);
  }
  result.kept_blocks = kept;
  result.num_marginalized_factors = static_cast<int>(factors.size());

  if (!kept.empty()) {
    // The quadratic model over [kept, dropped] about the linearization
    // points, the landmarks already minimized out; then the Schur
    // complement onto the kept blocks (they come first in the order).
    std::vector<ParameterBlock*> variables = kept;
    variables.insert(variables.end(), dropped.begin(), dropped.end());
    const QuadraticModel model = modelWithoutLandmarks(factors, variables, landmarks, options.rank_threshold);
    int nk = 0;
    for (const ParameterBlock* b : kept) nk += b->tangentSize();
    const int nd = static_cast<int>(model.g.size()) - nk;
    const Eigen::MatrixXd Hdd_inv = pseudoInverse(model.H.bottomRightCorner(nd, nd), options.rank_threshold);
    const Eigen::MatrixXd Hkd = model.H.topRightCorner(nk, nd);
    Eigen::MatrixXd Hs = model.H.topLeftCorner(nk, nk) - Hkd * Hdd_inv * Hkd.transpose();
    Eigen::VectorXd gs = model.g.head(nk) - Hkd * (Hdd_inv * model.g.tail(nd));
    double marginal_at_x0 = model.c - 0.5 * model.g.tail(nd).dot(Hdd_inv * model.g.tail(nd));
    if (!options.remeasured.empty()) {
      // The remeasured factors' own model over the kept blocks; the
      // difference is positive semi-definite (a marginal's information
      // only grows with more factors), up to rounding, which the
      // square-root form's eigenvalue threshold drops.
      const QuadraticModel again = remeasuredModel(factors, options.remeasured, kept, landmarks, options.rank_threshold);
      Hs -= again.H;
      gs -= again.g;
      marginal_at_x0 -= again.c;
    }
    Hs = 0.5 * (Hs + Hs.transpose());

    SquareRootForm root = squareRootForm(Hs, gs, options.rank_threshold);
    result.rank = static_cast<int>(root.r0.size());
    if (result.rank > 0) {
      Eigen::MatrixXd& J = root.J;
      Eigen::VectorXd& r0 = root.r0;
      // x0: each kept block's linearization point, else its current value.
      int ambient = 0;
      for (const ParameterBlock* b : kept) ambient += b->ambientSize();
      Eigen::VectorXd x0(ambient);
      int a = 0;
      std::vector<const ParameterBlock*> kept_const;
      for (const ParameterBlock* b : kept) {
        std::copy(b->jacobianValues(), b->jacobianValues() + b->ambientSize(), x0.data() + a);
        a += b->ambientSize();
        kept_const.push_back(b);
      }
      const double offset = marginal_at_x0 - 0.5 * r0.squaredNorm();
      result.prior = std::make_shared<MarginalizationPrior>(kept_const, std::move(x0), std::move(J), std::move(r0),
                                                             offset);
    }
  }

  if (options.apply_to_problem) {
    problem.removeFactors(factor_ids);
    for (ParameterBlock* b : drop) problem.removeParameterBlock(b);
    if (result.prior) result.prior_id = problem.addFactor(result.prior, kept);
  }
  return result;
}

}  // namespace balins
