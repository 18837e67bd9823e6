// Solvers for the reduced (Schur-complement) system S x = rhs (solver internal).
//
//   dense   - Eigen LLT, in place in the lower triangle of a work matrix
//             filled from S's upper triangle (the assembly writes the upper;
//             Eigen's lower in-place LLT is ~15 % faster than its upper one
//             on a 172 x 172 window); if it fails (S not numerically
//             positive definite), LDLT with pivoting; the result must be finite.
//   cholmod - SuiteSparse CHOLMOD on the block pattern expanded to scalar CSC
//             (upper triangle, stype = 1): analyze() runs the fill-reducing
//             ordering and symbolic factorization once per structure change,
//             solve() copies the current values (damping already written into
//             the stored diagonal) and runs the numeric factorization only.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "solver/block_matrix.h"

namespace balins {

class ReducedLinearSolver {
 public:
  virtual ~ReducedLinearSolver() = default;
  virtual const char* name() const = 0;
  // Once per structure change (pattern of S fixed until the next call).
  virtual void analyze(const BlockSymmetricMatrix& S) = 0;
  // Solves S x = rhs. Returns false if S is not positive definite or the
  // solution is not finite.
  virtual bool solve(const BlockSymmetricMatrix& S, const Eigen::VectorXd& rhs, Eigen::VectorXd* x) = 0;
  // Solves (S + diag(shift)) x = rhs, S untouched: the LM damping of a system
  // without eliminated blocks goes in here, so the undamped H needs no copy.
  // The default copies S; the dense and CHOLMOD solvers add the shift while
  // filling their own factorization storage.
  virtual bool solveShifted(const BlockSymmetricMatrix& S, const Eigen::VectorXd& shift, const Eigen::VectorXd& rhs,
                            Eigen::VectorXd* x);
  // Same, but the solver may use the storage of S that no reader uses as its
  // work space: the strictly lower triangle of the dense layout (the
  // assembly and every reader use the upper triangle; the lower one is
  // overwritten by the next assembly's zeroing anyway). S's upper triangle
  // and diagonal are as before on return. Saves the dense solver an n x n
  // work array. Default: solveShifted().
  virtual bool solveShiftedInPlace(BlockSymmetricMatrix& S, const Eigen::VectorXd& shift, const Eigen::VectorXd& rhs,
                                   Eigen::VectorXd* x) {
    return solveShifted(S, shift, rhs, x);
  }
};

std::unique_ptr<ReducedLinearSolver> makeDenseSolver();
// Throws std::runtime_error if balins was built without CHOLMOD.
std::unique_ptr<ReducedLinearSolver> makeCholmodSolver();
bool cholmodAvailable();

}  // namespace balins
