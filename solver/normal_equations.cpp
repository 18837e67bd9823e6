#include "solver/normal_equations.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "solver/pseudo_inverse.h"

namespace balins {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using Stride = Eigen::OuterStride<>;
using JacobianMap = Eigen::Map<RowMajorMatrixXd>;
using BlockMap = Eigen::Map<Eigen::MatrixXd, 0, Stride>;

enum Target : int { kRR = 0, kEE = 1, kER = 2 };

// D += Ja^T Jb for row-major m x NA / m x NB Jacobians into a column-major
// block with outer stride `stride`. Fixed NA / NB (the common tangent sizes
// 1, 3, 6, 9) let Eigen unroll and vectorize the small products; the kernel is
// chosen once per pair when the pattern is built.
using PairKernel = void (*)(const double* Ja, const double* Jb, int m, int na, int nb, double* D, int stride);

template <int NA, int NB>
void addJtJ(const double* Ja, const double* Jb, int m, int na, int nb, double* D, int stride) {
  using MA = Eigen::Matrix<double, Eigen::Dynamic, NA, (NA == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;
  using MB = Eigen::Matrix<double, Eigen::Dynamic, NB, (NB == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;
  Eigen::Map<const MA> A(Ja, m, na);
  Eigen::Map<const MB> B(Jb, m, nb);
  if constexpr (NA == 1 && NB != 1) {
    // A 1 x nb block: Eigen stores a compile-time row vector row-major, so an
    // OuterStride map of it would be contiguous; in the column-major target
    // consecutive entries are `stride` apart (the dense layout, where a
    // 1-dof block such as the time delay precedes a larger one).
    Eigen::Map<Eigen::Matrix<double, NB, 1>, 0, Eigen::InnerStride<>> Dt(D, nb, Eigen::InnerStride<>(stride));
    if (m == 1) {
      Eigen::Map<const Eigen::Matrix<double, NB, 1>> b(Jb, nb);
      Dt += Ja[0] * b;
    } else {
      Dt.noalias() += B.transpose() * A;
    }
    return;
  }
  Eigen::Map<Eigen::Matrix<double, NA, NB>, 0, Stride> Dm(D, na, nb, Stride(stride));
  if (m == 1 && NA != Eigen::Dynamic && NB != Eigen::Dynamic) {
    // Scalar residual (plane-point factors): an outer product of two rows.
    Eigen::Map<const Eigen::Matrix<double, 1, NA>> a(Ja, 1, na);
    Eigen::Map<const Eigen::Matrix<double, 1, NB>> b(Jb, 1, nb);
    Dm.noalias() += a.transpose() * b;
    return;
  }
  Dm.noalias() += A.transpose().lazyProduct(B);
}

template <int NA>
PairKernel kernelForB(int nb) {
  switch (nb) {
    case 1: return &addJtJ<NA, 1>;
    case 3: return &addJtJ<NA, 3>;
    case 6: return &addJtJ<NA, 6>;
    case 9: return &addJtJ<NA, 9>;
    default: return &addJtJ<NA, Eigen::Dynamic>;
  }
}

PairKernel pairKernel(int na, int nb) {
  switch (na) {
    case 1: return kernelForB<1>(nb);
    case 3: return kernelForB<3>(nb);
    case 6: return kernelForB<6>(nb);
    case 9: return kernelForB<9>(nb);
    default: return kernelForB<Eigen::Dynamic>(nb);
  }
}

// Dense reduced layout, scalar residual (m = 1, the plane-point factors):
// D += a^T b for the rows a (1 x na) and b (1 x nb), D column-major with outer
// stride `stride`: nb column updates D(:, c) += b_c a, each a fixed-size
// axpy for the common na (1, 3, 6, 9). Cheaper than the general kernel's
// product set-up for a 6 x 6 outer product, and inlined in the factor loop.
template <int NA>
inline void addOuterDense(const double* a, const double* b, int na, int nb, double* D, int stride) {
  using Col = Eigen::Matrix<double, NA, 1>;
  Eigen::Map<const Col> av(a, na);
  for (int c = 0; c < nb; ++c) {
    Eigen::Map<Col> d(D + static_cast<long>(c) * stride, na);
    d += b[c] * av;
  }
}

inline void addOuter(const double* a, const double* b, int na, int nb, double* D, int stride) {
  switch (na) {
    case 1:
      for (int c = 0; c < nb; ++c) D[static_cast<long>(c) * stride] += b[c] * a[0];
      return;
    case 3: addOuterDense<3>(a, b, na, nb, D, stride); return;
    case 6: addOuterDense<6>(a, b, na, nb, D, stride); return;
    case 9: addOuterDense<9>(a, b, na, nb, D, stride); return;
    default: addOuterDense<Eigen::Dynamic>(a, b, na, nb, D, stride); return;
  }
}

// D += scale * C(row0 .. row0+na, col0 .. col0+nb) for a factor's
// column-major t x t curvature C (factor.h) into a column-major block with
// outer stride `stride`: the second-order term beside J_a^T J_b.
void addCurvatureBlock(const double* C, int t, int row0, int col0, int na, int nb, double scale, double* D,
                       int stride) {
  for (int c = 0; c < nb; ++c) {
    const double* src = C + static_cast<long>(col0 + c) * t + row0;
    double* dst = D + static_cast<long>(c) * stride;
    for (int r = 0; r < na; ++r) dst[r] += scale * src[r];
  }
}

}  // namespace

RobustWeights robustWeights(const LossFunction* loss, double squared_norm, bool full_triggs, double* cost) {
  RobustWeights w;
  if (!loss) {
    if (cost) *cost += 0.5 * squared_norm;
    return w;
  }
  double rho[3];
  loss->evaluate(squared_norm, rho);
  if (cost) *cost += 0.5 * rho[0];
  w.gradient_scale = rho[1];
  if (!(rho[1] > 0.0)) {
    // A loss with rho' <= 0 has no Gauss-Newton curvature: gradient only.
    w.sqrt_rho1 = 0.0;
    return w;
  }
  w.sqrt_rho1 = std::sqrt(rho[1]);
  if (squared_norm > 0.0 && (rho[2] > 0.0 || full_triggs)) {
    const double D = std::max(0.0, 1.0 + 2.0 * squared_norm * rho[2] / rho[1]);
    const double alpha = 1.0 - std::sqrt(D);
    w.alpha_over_s = alpha / squared_norm;
  }
  return w;
}

struct NormalEquations::Plan {
  struct Slot {
    int variable = -1;     // index in ordered_, -1 for a constant block
    int tangent = 0;
    int jac_offset = 0;    // in the factor's Jacobian scratch
    int b_offset = 0;      // tangent offset in the full order
    int tangent_offset = 0;  // offset in the factor's concatenated tangent (its curvature's rows)
  };
  struct Pair {
    int a = 0, b = 0;      // slots; the contribution is J_a^T J_b
    int target = kRR;
    long offset = 0;
    int stride = 0;
    PairKernel kernel = nullptr;
  };
  struct FactorPlan {
    const FactorEntry* entry = nullptr;
    int slot_begin = 0, num_slots = 0;
    int pair_begin = 0, num_pairs = 0;
    int residuals = 0;
    int jacobian_size = 0;  // doubles of all its variable slots' Jacobians (contiguous)
    int curvature_size = 0;  // T of its T x T curvature (factor.h), 0 without one
  };
  struct Elim {
    int size = 0;
    int offset = 0;        // tangent offset in the full order
    long ee_offset = 0;    // in h_ee_ / a_inv_
    int er_begin = 0, er_end = 0;
    int schur_begin = 0;
  };
  struct ErBlock {
    int r = 0;             // reduced block index
    long offset = 0;       // in h_er_
  };

  std::vector<FactorPlan> factors;
  std::vector<Slot> slots;
  std::vector<Pair> pairs;
  std::vector<Elim> elims;
  std::vector<ErBlock> er;
  std::vector<long> schur_dest;
  // Dense reduced layout: reduced-reduced contributions go straight to
  // H(off_lo, off_hi) from the slots' offsets (no pair table); dense_n is the
  // outer stride of the n x n array.
  bool dense_rr = false;
  int num_reduced = 0;
  int dense_n = 0;
  int max_jacobian = 0;
  int max_residuals = 0;
  int max_slots = 0;
  int max_w = 0;

  // Accumulator pointers (the members, or a thread's private copies).
  struct Targets {
    double* rr;
    double* ee;
    double* er;
    double* b;
  };
  struct Scratch {
    std::vector<double> residuals, jacobians, curvature;
    std::vector<double*> jacobian_ptrs;
  };

  bool accumulate(const FactorPlan& fp, const Targets& t, Scratch& scratch, bool full_triggs, double* cost) const;
};

NormalEquations::NormalEquations() : plan_(std::make_unique<Plan>()) {}
NormalEquations::~NormalEquations() = default;

void NormalEquations::build(const std::vector<const FactorEntry*>& factors,
                            const std::vector<ParameterBlock*>& variables, bool eliminate, bool dense_reduced) {
  plan_ = std::make_unique<Plan>();
  Plan& plan = *plan_;
  ordered_.clear();
  for (ParameterBlock* b : variables)
    if (!(eliminate && b->isEliminated())) ordered_.push_back(b);
  num_reduced_ = static_cast<int>(ordered_.size());
  for (ParameterBlock* b : variables)
    if (eliminate && b->isEliminated()) ordered_.push_back(b);
  std::unordered_map<const ParameterBlock*, int> index;
  index.reserve(ordered_.size() * 2);
  ordered_offsets_.resize(ordered_.size());
  std::vector<int> reduced_sizes;
  int acc = 0;
  for (std::size_t i = 0; i < ordered_.size(); ++i) {
    index[ordered_[i]] = static_cast<int>(i);
    ordered_offsets_[i] = acc;
    acc += ordered_[i]->tangentSize();
    if (static_cast<int>(i) < num_reduced_) reduced_sizes.push_back(ordered_[i]->tangentSize());
    if (static_cast<int>(i) + 1 == num_reduced_) reduced_size_ = acc;
  }
  if (num_reduced_ == 0) reduced_size_ = 0;
  total_size_ = acc;
  const int num_elim = static_cast<int>(ordered_.size()) - num_reduced_;

  // Slots and the structural checks.
  std::vector<std::vector<int>> rows_of_col(num_reduced_);
  std::vector<std::vector<int>> er_sets(num_elim);
  num_residuals_ = 0;
  plan.factors.reserve(factors.size());
  {
    std::size_t num_slots = 0;
    for (const FactorEntry* f : factors) num_slots += f->blocks.size();
    plan.slots.reserve(num_slots);
  }
  for (const FactorEntry* f : factors) {
    Plan::FactorPlan fp;
    fp.entry = f;
    fp.slot_begin = static_cast<int>(plan.slots.size());
    fp.num_slots = f->factor->numBlocks();
    fp.residuals = f->factor->residualSize();
    num_residuals_ += fp.residuals;
    int jac = 0;
    int elim_slot = -1;
    int tangent_acc = 0;
    for (int s = 0; s < fp.num_slots; ++s) {
      Plan::Slot slot;
      slot.tangent = f->blocks[s]->tangentSize();
      slot.tangent_offset = tangent_acc;
      tangent_acc += slot.tangent;
      auto it = index.find(f->blocks[s]);
      if (it != index.end()) {
        slot.variable = it->second;
        slot.b_offset = ordered_offsets_[it->second];
        slot.jac_offset = jac;
        jac += fp.residuals * slot.tangent;
        if (slot.variable >= num_reduced_) {
          if (elim_slot >= 0)
            throw std::invalid_argument("NormalEquations: factor " + std::to_string(f->id) + " (" +
                                        f->factor->typeName() +
                                        ") touches two eliminated blocks; Schur elimination needs a block-"
                                        "diagonal H_ee");
          elim_slot = s;
        }
      }
      plan.slots.push_back(slot);
    }
    fp.jacobian_size = jac;
    if (f->factor->hasCurvature()) fp.curvature_size = tangent_acc;
    plan.max_jacobian = std::max(plan.max_jacobian, jac);
    plan.max_residuals = std::max(plan.max_residuals, fp.residuals);
    plan.max_slots = std::max(plan.max_slots, fp.num_slots);
    for (int s = 0; s < fp.num_slots; ++s) {
      const int vs = plan.slots[fp.slot_begin + s].variable;
      if (vs < 0 || vs >= num_reduced_) continue;
      for (int u = s; u < fp.num_slots; ++u) {
        const int vu = plan.slots[fp.slot_begin + u].variable;
        if (vu < 0 || vu >= num_reduced_) continue;
        if (!dense_reduced) rows_of_col[std::max(vs, vu)].push_back(std::min(vs, vu));
      }
      if (elim_slot >= 0) er_sets[plan.slots[fp.slot_begin + elim_slot].variable - num_reduced_].push_back(vs);
    }
    plan.factors.push_back(fp);
  }

  // Eliminated blocks: H_ee, H_er storage and the Schur fill.
  long ee_acc = 0;
  long er_acc = 0;
  plan.elims.resize(num_elim);
  for (int e = 0; e < num_elim; ++e) {
    std::vector<int>& rs = er_sets[e];
    std::sort(rs.begin(), rs.end());
    rs.erase(std::unique(rs.begin(), rs.end()), rs.end());
    Plan::Elim& el = plan.elims[e];
    el.size = ordered_[num_reduced_ + e]->tangentSize();
    el.offset = ordered_offsets_[num_reduced_ + e];
    el.ee_offset = ee_acc;
    ee_acc += static_cast<long>(el.size) * el.size;
    el.er_begin = static_cast<int>(plan.er.size());
    int w = 0;
    for (int r : rs) {
      plan.er.push_back({r, er_acc});
      er_acc += static_cast<long>(el.size) * reduced_sizes[r];
      w += el.size * reduced_sizes[r];
    }
    plan.max_w = std::max(plan.max_w, w);
    el.er_end = static_cast<int>(plan.er.size());
    for (std::size_t k = 0; k < rs.size(); ++k)
      if (!dense_reduced)
        for (std::size_t l = k; l < rs.size(); ++l) rows_of_col[rs[l]].push_back(rs[k]);
  }
  // Without eliminated blocks S is H_rr itself (solveDamped passes the
  // damping as a shift): s_ keeps only the pattern, saving an n x n array
  // (fresh pages cost ~0.3 ms per 172 x 172 array on the benchmark machine).
  if (dense_reduced) {
    s_.initDense(reduced_sizes, num_elim > 0);
  } else {
    s_.initSparse(reduced_sizes, std::move(rows_of_col), num_elim > 0);
  }
  h_rr_ = s_;
  h_rr_.resizeValues();
  h_ee_.assign(ee_acc, 0.0);
  a_inv_.assign(ee_acc, 0.0);
  h_er_.assign(er_acc, 0.0);
  b_.setZero(total_size_);

  // Schur destinations (k <= l over each e's sorted reduced blocks).
  for (int e = 0; e < num_elim; ++e) {
    Plan::Elim& el = plan.elims[e];
    el.schur_begin = static_cast<int>(plan.schur_dest.size());
    for (int k = el.er_begin; k < el.er_end; ++k)
      for (int l = k; l < el.er_end; ++l) plan.schur_dest.push_back(s_.blockValueOffset(plan.er[k].r, plan.er[l].r));
  }

  // Pair destinations of every factor (in the dense layout only the pairs
  // that touch an eliminated block; reduced pairs are addressed directly).
  plan.dense_rr = dense_reduced;
  plan.num_reduced = num_reduced_;
  plan.dense_n = reduced_size_;
  std::size_t num_pairs = 0;
  for (const Plan::FactorPlan& fp : plan.factors) {
    int free_slots = 0, elim_slots = 0;
    for (int s = 0; s < fp.num_slots; ++s) {
      const int v = plan.slots[fp.slot_begin + s].variable;
      free_slots += v >= 0 ? 1 : 0;
      elim_slots += v >= num_reduced_ ? 1 : 0;
    }
    num_pairs += dense_reduced ? static_cast<std::size_t>(elim_slots) * free_slots
                               : static_cast<std::size_t>(free_slots) * (free_slots + 1) / 2;
  }
  plan.pairs.reserve(num_pairs);
  for (Plan::FactorPlan& fp : plan.factors) {
    fp.pair_begin = static_cast<int>(plan.pairs.size());
    for (int s = 0; s < fp.num_slots; ++s) {
      const Plan::Slot& ss = plan.slots[fp.slot_begin + s];
      if (ss.variable < 0) continue;
      for (int u = s; u < fp.num_slots; ++u) {
        const Plan::Slot& su = plan.slots[fp.slot_begin + u];
        if (su.variable < 0) continue;
        Plan::Pair p;
        const bool s_elim = ss.variable >= num_reduced_;
        const bool u_elim = su.variable >= num_reduced_;
        if (s_elim && u_elim) {  // s == u: the diagonal block of e
          const Plan::Elim& el = plan.elims[ss.variable - num_reduced_];
          p = {s, u, kEE, el.ee_offset, el.size, nullptr};
        } else if (s_elim || u_elim) {
          const int se = s_elim ? s : u;
          const int sr = s_elim ? u : s;
          const Plan::Elim& el = plan.elims[plan.slots[fp.slot_begin + se].variable - num_reduced_];
          const int r = plan.slots[fp.slot_begin + sr].variable;
          auto it = std::lower_bound(plan.er.begin() + el.er_begin, plan.er.begin() + el.er_end, r,
                                     [](const Plan::ErBlock& eb, int v) { return eb.r < v; });
          p = {se, sr, kER, it->offset, el.size, nullptr};
        } else if (dense_reduced) {
          continue;  // accumulate() writes it from the slot offsets
        } else {
          const int a = ss.variable <= su.variable ? s : u;
          const int b = ss.variable <= su.variable ? u : s;
          const int ia = plan.slots[fp.slot_begin + a].variable;
          const int ib = plan.slots[fp.slot_begin + b].variable;
          p = {a, b, kRR, s_.blockValueOffset(ia, ib), s_.stride(ia), nullptr};
        }
        p.kernel = pairKernel(plan.slots[fp.slot_begin + p.a].tangent, plan.slots[fp.slot_begin + p.b].tangent);
        plan.pairs.push_back(p);
      }
    }
    fp.num_pairs = static_cast<int>(plan.pairs.size()) - fp.pair_begin;
  }
}

bool NormalEquations::Plan::accumulate(const FactorPlan& fp, const Targets& t, Scratch& scratch,
                                       bool full_triggs, double* cost) const {
  const int m = fp.residuals;
  double* r = scratch.residuals.data();
  double* jac = scratch.jacobians.data();
  double** ptrs = scratch.jacobian_ptrs.data();
  for (int s = 0; s < fp.num_slots; ++s) {
    const Slot& slot = slots[fp.slot_begin + s];
    ptrs[s] = slot.variable >= 0 ? jac + slot.jac_offset : nullptr;
  }
  double* C = nullptr;  // the factor's second-order term (factor.h), added as rho' C beside J^T J
  if (fp.curvature_size > 0) {
    scratch.curvature.resize(static_cast<std::size_t>(fp.curvature_size) * fp.curvature_size);
    C = scratch.curvature.data();
  }
  if (!evaluateFactor(*fp.entry, r, ptrs, C)) return false;
  Eigen::Map<const Eigen::VectorXd> rv(r, m);
  const double sq = rv.squaredNorm();
  const RobustWeights w = robustWeights(fp.entry->loss.get(), sq, full_triggs, cost);
  const double c_scale = std::max(w.gradient_scale, 0.0);  // rho' (a loss with rho' <= 0 adds no curvature)
  if (m == 1) {
    // Scalar residual: the variable slots' Jacobians form one contiguous
    // row g; b -= rho' r g, and the Triggs-corrected row is
    // sqrt(rho') (1 - alpha) g (r r^T / s = 1).
    const double gscale = w.gradient_scale * r[0];
    for (int s = 0; s < fp.num_slots; ++s) {
      const Slot& slot = slots[fp.slot_begin + s];
      if (slot.variable < 0) continue;
      const double* g = ptrs[s];
      double* bs = t.b + slot.b_offset;
      for (int k = 0; k < slot.tangent; ++k) bs[k] -= gscale * g[k];
    }
    if (fp.entry->loss) {
      const double scale = w.sqrt_rho1 * (1.0 - w.alpha_over_s * sq);
      Eigen::Map<Eigen::VectorXd>(jac, fp.jacobian_size) *= scale;
    }
  } else {
    for (int s = 0; s < fp.num_slots; ++s) {
      const Slot& slot = slots[fp.slot_begin + s];
      if (slot.variable < 0) continue;
      JacobianMap J(ptrs[s], m, slot.tangent);
      Eigen::Map<Eigen::VectorXd> bs(t.b + slot.b_offset, slot.tangent);
      bs.noalias() -= w.gradient_scale * (J.transpose() * rv);
      if (fp.entry->loss) {
        // J~ = sqrt(rho') (J - alpha/s r (r^T J)).
        if (w.alpha_over_s != 0.0) {
          const Eigen::RowVectorXd rtJ = rv.transpose() * J;
          J.noalias() -= w.alpha_over_s * rv * rtJ;
        }
        J *= w.sqrt_rho1;
      }
    }
  }
  double* bases[3] = {t.rr, t.ee, t.er};
  for (int k = 0; k < fp.num_pairs; ++k) {
    const Pair& p = pairs[fp.pair_begin + k];
    p.kernel(ptrs[p.a], ptrs[p.b], m, slots[fp.slot_begin + p.a].tangent, slots[fp.slot_begin + p.b].tangent,
             bases[p.target] + p.offset, p.stride);
    if (C) {
      const Slot& sa = slots[fp.slot_begin + p.a];
      const Slot& sb = slots[fp.slot_begin + p.b];
      addCurvatureBlock(C, fp.curvature_size, sa.tangent_offset, sb.tangent_offset, sa.tangent, sb.tangent, c_scale,
                        bases[p.target] + p.offset, p.stride);
    }
  }
  if (dense_rr) {
    // Reduced pairs into the dense upper triangle: block (lo, hi) at
    // hi * n + lo with lo <= hi the slots' scalar offsets (the reduced
    // offsets equal the full-order ones, R comes first).
    const int n = dense_n;
    for (int s = 0; s < fp.num_slots; ++s) {
      const Slot& ss = slots[fp.slot_begin + s];
      if (ss.variable < 0 || ss.variable >= num_reduced) continue;
      for (int u = s; u < fp.num_slots; ++u) {
        const Slot& su = slots[fp.slot_begin + u];
        if (su.variable < 0 || su.variable >= num_reduced) continue;
        const bool s_first = ss.b_offset <= su.b_offset;
        const Slot& lo = s_first ? ss : su;
        const Slot& hi = s_first ? su : ss;
        const double* J_lo = ptrs[s_first ? s : u];
        const double* J_hi = ptrs[s_first ? u : s];
        double* D = t.rr + static_cast<long>(hi.b_offset) * n + lo.b_offset;
        if (m == 1) {
          addOuter(J_lo, J_hi, lo.tangent, hi.tangent, D, n);
        } else {
          pairKernel(lo.tangent, hi.tangent)(J_lo, J_hi, m, lo.tangent, hi.tangent, D, n);
        }
        if (C) addCurvatureBlock(C, fp.curvature_size, lo.tangent_offset, hi.tangent_offset, lo.tangent, hi.tangent,
                                 c_scale, D, n);
      }
    }
  }
  return true;
}

bool NormalEquations::linearize(ThreadPool* pool, double* cost) {
  Plan& plan = *plan_;
  h_rr_.setZero();
  std::fill(h_ee_.begin(), h_ee_.end(), 0.0);
  std::fill(h_er_.begin(), h_er_.end(), 0.0);
  b_.setZero(total_size_);
  auto makeScratch = [&plan]() {
    Plan::Scratch s;
    s.residuals.resize(std::max(plan.max_residuals, 1));
    s.jacobians.resize(std::max(plan.max_jacobian, 1));
    s.jacobian_ptrs.resize(std::max(plan.max_slots, 1));
    return s;
  };
  const int n_factors = static_cast<int>(plan.factors.size());
  // At least 64 factors a part: below that a part's private accumulators
  // cost more than its share of the evaluations saves.
  const int parts = std::max(1, std::min(pool ? pool->numThreads() : 1, n_factors / 64 + 1));
  if (parts == 1) {
    Plan::Scratch scratch = makeScratch();
    const Plan::Targets t{h_rr_.values(), h_ee_.data(), h_er_.data(), b_.data()};
    double total_cost = 0.0;
    for (const Plan::FactorPlan& fp : plan.factors)
      if (!plan.accumulate(fp, t, scratch, full_triggs_, &total_cost)) return false;
    if (!std::isfinite(total_cost)) return false;
    if (cost) *cost = total_cost;
    return true;
  }
  // The factors in `parts` contiguous ranges (partRange: fixed by the count
  // and the number of parts, whichever thread runs a part). Part 0 writes the
  // members, the others private accumulators added to them in part order:
  // the sums, so H, b and the cost, depend on the number of parts only.
  struct Private {
    std::vector<double> rr, ee, er, b;
  };
  std::vector<Private> priv(parts - 1);
  std::vector<char> ok(parts, 1);
  std::vector<double> costs(parts, 0.0);
  pool->parallelFor(static_cast<std::size_t>(parts), [&](std::size_t part) {
    Plan::Scratch scratch = makeScratch();
    Plan::Targets t{h_rr_.values(), h_ee_.data(), h_er_.data(), b_.data()};
    if (part > 0) {
      Private& p = priv[part - 1];
      p.rr.assign(h_rr_.numValues(), 0.0);
      p.ee.assign(h_ee_.size(), 0.0);
      p.er.assign(h_er_.size(), 0.0);
      p.b.assign(total_size_, 0.0);
      t = {p.rr.data(), p.ee.data(), p.er.data(), p.b.data()};
    }
    const IndexRange range = partRange(plan.factors.size(), part, static_cast<std::size_t>(parts));
    for (std::size_t i = range.begin; i < range.end; ++i)
      if (!plan.accumulate(plan.factors[i], t, scratch, full_triggs_, &costs[part])) {
        ok[part] = 0;
        return;
      }
  });
  for (char o : ok)
    if (!o) return false;
  double total_cost = 0.0;
  for (double c : costs) total_cost += c;
  if (!std::isfinite(total_cost)) return false;
  if (cost) *cost = total_cost;
  for (const Private& p : priv) {
    double* rr = h_rr_.values();
    for (std::size_t i = 0; i < p.rr.size(); ++i) rr[i] += p.rr[i];
    for (std::size_t i = 0; i < p.ee.size(); ++i) h_ee_[i] += p.ee[i];
    for (std::size_t i = 0; i < p.er.size(); ++i) h_er_[i] += p.er[i];
    for (int i = 0; i < total_size_; ++i) b_[i] += p.b[i];
  }
  return true;
}

void NormalEquations::saveLinearization() {
  h_rr_.swapValues(&saved_rr_);
  h_ee_.swap(saved_ee_);
  h_er_.swap(saved_er_);
  b_.swap(saved_b_);
  // The live buffers must have the right sizes for the next linearize().
  if (h_rr_.numValues() != saved_rr_.size()) h_rr_.resizeValues();
  h_ee_.resize(saved_ee_.size());
  h_er_.resize(saved_er_.size());
  b_.resize(saved_b_.size());
}

void NormalEquations::restoreLinearization() {
  h_rr_.swapValues(&saved_rr_);
  h_ee_.swap(saved_ee_);
  h_er_.swap(saved_er_);
  b_.swap(saved_b_);
}

bool NormalEquations::solveDamped(double lambda, double min_diag, double max_diag, ReducedLinearSolver& solver,
                                  Eigen::VectorXd* dx, double* time_schur_s, double* time_solve_s) {
  const Plan& plan = *plan_;
  const auto t0 = Clock::now();
  auto damp = [&](double h) { return lambda * std::min(std::max(h, min_diag), max_diag); };
  if (plan.elims.empty()) {
    // Nothing to eliminate: S = H_rr, the damping goes to the solver as a
    // diagonal shift (no copy of H_rr; the dense solver factors in the
    // unused lower triangle of H_rr and restores its diagonal).
    shift_.resize(reduced_size_);
    for (int t = 0; t < reduced_size_; ++t) shift_[t] = damp(h_rr_.values()[h_rr_.diagonalIndex(t)]);
    dx->resize(total_size_);
    bool ok = true;
    if (reduced_size_ > 0) ok = solver.solveShiftedInPlace(h_rr_, shift_, b_, dx);
    if (time_solve_s) *time_solve_s += secondsSince(t0);
    return ok && dx->allFinite();
  }
  // S = H_rr + lambda D_r, rhs = b_r.
  std::copy(h_rr_.values(), h_rr_.values() + h_rr_.numValues(), s_.values());
  for (int t = 0; t < reduced_size_; ++t) s_.values()[s_.diagonalIndex(t)] += damp(h_rr_.values()[h_rr_.diagonalIndex(t)]);
  Eigen::VectorXd rhs = b_.head(reduced_size_);
  std::vector<double> w_buffer(std::max(plan.max_w, 1));
  Eigen::MatrixXd A;
  for (const Plan::Elim& el : plan.elims) {
    const int ne = el.size;
    A = Eigen::Map<const Eigen::MatrixXd>(h_ee_.data() + el.ee_offset, ne, ne);
    for (int k = 0; k < ne; ++k) A(k, k) += damp(A(k, k));
    Eigen::LLT<Eigen::MatrixXd> llt(A);
    if (llt.info() != Eigen::Success) return false;
    Eigen::Map<Eigen::MatrixXd> A_inv(a_inv_.data() + el.ee_offset, ne, ne);
    A_inv = llt.solve(Eigen::MatrixXd::Identity(ne, ne));
    const Eigen::Map<const Eigen::VectorXd> b_e(b_.data() + el.offset, ne);
    // W_k = A^-1 H_er,k; rhs_k -= W_k^T b_e.
    int w_acc = 0;
    for (int k = el.er_begin; k < el.er_end; ++k) {
      const int r = plan.er[k].r;
      const int nr = s_.blockSize(r);
      Eigen::Map<const Eigen::MatrixXd> H_er(h_er_.data() + plan.er[k].offset, ne, nr);
      Eigen::Map<Eigen::MatrixXd> W(w_buffer.data() + w_acc, ne, nr);
      W.noalias() = A_inv.lazyProduct(H_er);
      rhs.segment(s_.blockOffset(r), nr).noalias() -= W.transpose() * b_e;
      w_acc += ne * nr;
    }
    // S_kl -= H_er,k^T W_l for k <= l.
    int dest = el.schur_begin;
    int wk_acc = 0;
    for (int k = el.er_begin; k < el.er_end; ++k) {
      const int rk = plan.er[k].r;
      const int nk = s_.blockSize(rk);
      Eigen::Map<const Eigen::MatrixXd> H_k(h_er_.data() + plan.er[k].offset, ne, nk);
      int wl_acc = wk_acc;
      for (int l = k; l < el.er_end; ++l) {
        const int rl = plan.er[l].r;
        const int nl = s_.blockSize(rl);
        Eigen::Map<const Eigen::MatrixXd> W_l(w_buffer.data() + wl_acc, ne, nl);
        BlockMap S_kl(s_.values() + plan.schur_dest[dest++], nk, nl, Stride(s_.stride(rk)));
        S_kl.noalias() -= H_k.transpose().lazyProduct(W_l);
        wl_acc += ne * nl;
      }
      wk_acc += ne * nk;
    }
  }
  const auto t1 = Clock::now();
  Eigen::VectorXd dx_r;
  if (reduced_size_ > 0) {
    if (!solver.solve(s_, rhs, &dx_r)) return false;
  }
  const auto t2 = Clock::now();
  dx->resize(total_size_);
  dx->head(reduced_size_) = dx_r;
  for (const Plan::Elim& el : plan.elims) {
    const int ne = el.size;
    Eigen::VectorXd v = b_.segment(el.offset, ne);
    for (int k = el.er_begin; k < el.er_end; ++k) {
      const int r = plan.er[k].r;
      const int nr = s_.blockSize(r);
      Eigen::Map<const Eigen::MatrixXd> H_er(h_er_.data() + plan.er[k].offset, ne, nr);
      v.noalias() -= H_er * dx_r.segment(s_.blockOffset(r), nr);
    }
    Eigen::Map<const Eigen::MatrixXd> A_inv(a_inv_.data() + el.ee_offset, ne, ne);
    dx->segment(el.offset, ne).noalias() = A_inv * v;
  }
  if (time_schur_s) *time_schur_s += std::chrono::duration<double>(t1 - t0).count() + secondsSince(t2);
  if (time_solve_s) *time_solve_s += std::chrono::duration<double>(t2 - t1).count();
  return dx->allFinite();
}

double NormalEquations::quadraticForm(const Eigen::VectorXd& dx) const {
  const Plan& plan = *plan_;
  const Eigen::VectorXd dx_r = dx.head(reduced_size_);
  Eigen::VectorXd Hx;
  h_rr_.multiply(dx_r, &Hx);
  double q = dx_r.dot(Hx);
  for (const Plan::Elim& el : plan.elims) {
    const int ne = el.size;
    const Eigen::VectorXd dx_e = dx.segment(el.offset, ne);
    Eigen::Map<const Eigen::MatrixXd> H_ee(h_ee_.data() + el.ee_offset, ne, ne);
    q += dx_e.dot(H_ee * dx_e);
    for (int k = el.er_begin; k < el.er_end; ++k) {
      const int r = plan.er[k].r;
      const int nr = h_rr_.blockSize(r);
      Eigen::Map<const Eigen::MatrixXd> H_er(h_er_.data() + plan.er[k].offset, ne, nr);
      q += 2.0 * dx_e.dot(H_er * dx_r.segment(h_rr_.blockOffset(r), nr));
    }
  }
  return q;
}

Eigen::MatrixXd NormalEquations::denseHessian() const {
  const Plan& plan = *plan_;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(total_size_, total_size_);
  H.topLeftCorner(reduced_size_, reduced_size_) = h_rr_.toDense();
  for (const Plan::Elim& el : plan.elims) {
    const int ne = el.size;
    H.block(el.offset, el.offset, ne, ne) = Eigen::Map<const Eigen::MatrixXd>(h_ee_.data() + el.ee_offset, ne, ne);
    for (int k = el.er_begin; k < el.er_end; ++k) {
      const int r = plan.er[k].r;
      const int nr = h_rr_.blockSize(r);
      const int orr = h_rr_.blockOffset(r);
      Eigen::Map<const Eigen::MatrixXd> H_er(h_er_.data() + plan.er[k].offset, ne, nr);
      H.block(el.offset, orr, ne, nr) = H_er;
      H.block(orr, el.offset, nr, ne) = H_er.transpose();
    }
  }
  return H;
}

Eigen::MatrixXd NormalEquations::reducedInformation(double rank_threshold, Eigen::VectorXd* reduced_rhs) const {
  const Plan& plan = *plan_;
  Eigen::MatrixXd S = h_rr_.toDense();
  if (reduced_rhs) *reduced_rhs = b_.head(reduced_size_);
  for (const Plan::Elim& el : plan.elims) {
    const int ne = el.size;
    const Eigen::Map<const Eigen::MatrixXd> H_ee(h_ee_.data() + el.ee_offset, ne, ne);
    const Eigen::MatrixXd H_ee_pinv = pseudoInverse(H_ee, rank_threshold);
    const Eigen::VectorXd w_b = H_ee_pinv * b_.segment(el.offset, ne);
    for (int k1 = el.er_begin; k1 < el.er_end; ++k1) {
      const int r1 = plan.er[k1].r;
      const Eigen::Map<const Eigen::MatrixXd> H_e1(h_er_.data() + plan.er[k1].offset, ne, h_rr_.blockSize(r1));
      if (reduced_rhs) reduced_rhs->segment(h_rr_.blockOffset(r1), h_rr_.blockSize(r1)).noalias() -= H_e1.transpose() * w_b;
      const Eigen::MatrixXd W = H_ee_pinv * H_e1;
      for (int k2 = el.er_begin; k2 < el.er_end; ++k2) {
        const int r2 = plan.er[k2].r;
        const Eigen::Map<const Eigen::MatrixXd> H_e2(h_er_.data() + plan.er[k2].offset, ne, h_rr_.blockSize(r2));
        S.block(h_rr_.blockOffset(r2), h_rr_.blockOffset(r1), h_rr_.blockSize(r2), h_rr_.blockSize(r1)).noalias() -=
            H_e2.transpose() * W;
      }
    }
  }
  return 0.5 * (S + S.transpose());
}

void NormalEquations::applyStep(const Eigen::VectorXd& dx) const {
  for (std::size_t i = 0; i < ordered_.size(); ++i) ordered_[i]->plus(dx.data() + ordered_offsets_[i]);
}

}  // namespace balins
