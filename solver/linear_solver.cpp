#include "solver/linear_solver.h"

#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>

#ifdef BALINS_WITH_CHOLMOD
#include <cholmod.h>
#endif

namespace balins {

namespace {

class DenseSolver final : public ReducedLinearSolver {
 public:
  const char* name() const override { return "dense"; }
  void analyze(const BlockSymmetricMatrix&) override {}

  bool solve(const BlockSymmetricMatrix& S, const Eigen::VectorXd& rhs, Eigen::VectorXd* x) override {
    return solveShifted(S, Eigen::VectorXd(), rhs, x);
  }

  bool solveShifted(const BlockSymmetricMatrix& S, const Eigen::VectorXd& shift, const Eigen::VectorXd& rhs,
                    Eigen::VectorXd* x) override {
    const int n = S.size();
    if (S.isDense()) {
      Eigen::Map<const Eigen::MatrixXd> A(S.values(), n, n);
      work_.resize(n, n);
      work_.triangularView<Eigen::Lower>() = A.transpose();
    } else {
      work_ = S.toDense();
    }
    if (shift.size() == n) work_.diagonal() += shift;
    {
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(work_);  // in place
      if (llt.info() == Eigen::Success) {
        *x = llt.solve(rhs);
        if (x->allFinite()) return true;
      }
    }
    // Fallback: LDLT on a fresh copy (the LLT overwrote the lower triangle).
    if (S.isDense()) {
      Eigen::Map<const Eigen::MatrixXd> A(S.values(), n, n);
      work_.triangularView<Eigen::Lower>() = A.transpose();
    } else {
      work_ = S.toDense();
    }
    if (shift.size() == n) work_.diagonal() += shift;
    ldlt_.compute(work_);
    if (ldlt_.info() != Eigen::Success) return false;
    *x = ldlt_.solve(rhs);
    return x->allFinite();
  }

  bool solveShiftedInPlace(BlockSymmetricMatrix& S, const Eigen::VectorXd& shift, const Eigen::VectorXd& rhs,
                           Eigen::VectorXd* x) override {
    if (!S.isDense()) return solveShifted(S, shift, rhs, x);
    const int n = S.size();
    Eigen::Map<Eigen::MatrixXd> A(S.values(), n, n);
    // Lower triangle := upper^T with the shifted diagonal; the diagonal is
    // kept aside and put back after the in-place LLT has overwritten it.
    diagonal_ = A.diagonal();
    A.triangularView<Eigen::StrictlyLower>() = A.transpose();
    if (shift.size() == n) A.diagonal() += shift;
    bool ok = false;
    {
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(A);
      if (llt.info() == Eigen::Success) {
        *x = llt.solve(rhs);
        ok = x->allFinite();
      }
    }
    A.diagonal() = diagonal_;
    if (ok) return true;
    return solveShifted(S, shift, rhs, x);  // LDLT fallback from the intact upper triangle
  }

 private:
  Eigen::MatrixXd work_;  // lower triangle: S (+ shift), then L
  Eigen::VectorXd diagonal_;
  Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower> ldlt_;
};

#ifdef BALINS_WITH_CHOLMOD
class CholmodSolver final : public ReducedLinearSolver {
 public:
  CholmodSolver() {
    cholmod_start(&common_);
    common_.print = 0;
    common_.error_handler = nullptr;  // errors come back through common_.status
    common_.quick_return_if_not_posdef = 1;
  }
  ~CholmodSolver() override { release(); cholmod_finish(&common_); }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  const char* name() const override { return "cholmod"; }

  void analyze(const BlockSymmetricMatrix& S) override {
    release();
    const int n = S.size();
    // Scalar CSC of the upper triangle. Column c of block column j holds, for
    // each block row i <= j in the pattern, the rows of block i (only rows
    // <= c inside the diagonal block). source_[p] is the index in S.values().
    std::vector<int> colptr(n + 1, 0);
    std::vector<int> rowind;
    source_.clear();
    for (int j = 0; j < S.numBlocks(); ++j) {
      const int nj = S.blockSize(j);
      const int oj = S.blockOffset(j);
      for (int cc = 0; cc < nj; ++cc) {
        const int c = oj + cc;
        for (int i : S.columnRows(j)) {
          const int ni = S.blockSize(i);
          const int oi = S.blockOffset(i);
          const long base = S.blockValueOffset(i, j) + static_cast<long>(cc) * S.stride(i);
          const int rows = (i == j) ? cc + 1 : ni;
          for (int rr = 0; rr < rows; ++rr) {
            rowind.push_back(oi + rr);
            source_.push_back(base + rr);
          }
        }
        colptr[c + 1] = static_cast<int>(rowind.size());
      }
    }
    A_ = cholmod_allocate_sparse(n, n, rowind.size(), 1, 1, 1, CHOLMOD_REAL, &common_);
    if (!A_) throw std::runtime_error("CHOLMOD: cannot allocate the reduced matrix");
    std::copy(colptr.begin(), colptr.end(), static_cast<int*>(A_->p));
    std::copy(rowind.begin(), rowind.end(), static_cast<int*>(A_->i));
    std::fill(static_cast<double*>(A_->x), static_cast<double*>(A_->x) + rowind.size(), 1.0);
    L_ = cholmod_analyze(A_, &common_);
    if (!L_ || common_.status < CHOLMOD_OK) throw std::runtime_error("CHOLMOD: symbolic analysis failed");
    B_ = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &common_);
  }

  bool solve(const BlockSymmetricMatrix& S, const Eigen::VectorXd& rhs, Eigen::VectorXd* x) override {
    return solveShifted(S, Eigen::VectorXd(), rhs, x);
  }

  bool solveShifted(const BlockSymmetricMatrix& S, const Eigen::VectorXd& shift, const Eigen::VectorXd& rhs,
                    Eigen::VectorXd* x) override {
    if (!A_ || !L_) throw std::logic_error("CHOLMOD solver used before analyze()");
    double* ax = static_cast<double*>(A_->x);
    const double* sv = S.values();
    for (std::size_t p = 0; p < source_.size(); ++p) ax[p] = sv[source_[p]];
    if (shift.size() == S.size())
      for (int c = 0; c < S.size(); ++c) ax[static_cast<const int*>(A_->p)[c + 1] - 1] += shift[c];
    cholmod_factorize(A_, L_, &common_);
    if (common_.status != CHOLMOD_OK || L_->minor < L_->n) return false;
    std::copy(rhs.data(), rhs.data() + rhs.size(), static_cast<double*>(B_->x));
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, L_, B_, &common_);
    if (!X) return false;
    const double* xv = static_cast<const double*>(X->x);
    x->resize(rhs.size());
    std::copy(xv, xv + rhs.size(), x->data());
    cholmod_free_dense(&X, &common_);
    return x->allFinite();
  }

 private:
  void release() {
    if (L_) cholmod_free_factor(&L_, &common_);
    if (A_) cholmod_free_sparse(&A_, &common_);
    if (B_) cholmod_free_dense(&B_, &common_);
  }

  cholmod_common common_;
  cholmod_sparse* A_ = nullptr;
  cholmod_factor* L_ = nullptr;
  cholmod_dense* B_ = nullptr;
  std::vector<long> source_;
};
#endif

}  // namespace

bool ReducedLinearSolver::solveShifted(const BlockSymmetricMatrix& S, const Eigen::VectorXd& shift,
                                       const Eigen::VectorXd& rhs, Eigen::VectorXd* x) {
  BlockSymmetricMatrix shifted = S;
  if (shift.size() == S.size())
    for (int t = 0; t < S.size(); ++t) shifted.values()[shifted.diagonalIndex(t)] += shift[t];
  return solve(shifted, rhs, x);
}

std::unique_ptr<ReducedLinearSolver> makeDenseSolver() { return std::make_unique<DenseSolver>(); }

std::unique_ptr<ReducedLinearSolver> makeCholmodSolver() {
#ifdef BALINS_WITH_CHOLMOD
  return std::make_unique<CholmodSolver>();
#else
  throw std::runtime_error("balins was built without CHOLMOD (BALINS_WITH_CHOLMOD=OFF): use the dense solver");
#endif
}

bool cholmodAvailable() {
#ifdef BALINS_WITH_CHOLMOD
  return true;
#else
  return false;
#endif
}

}  // namespace balins
