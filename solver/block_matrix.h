// Block symmetric matrix used for the normal equations (solver internal).
//
// The matrix is split into blocks by the parameter blocks' tangent sizes.
// Only the upper blocks (i <= j) are stored; a diagonal block is stored in
// full. Two layouts share one addressing scheme (value offset + outer
// stride), so the assembly code does not care which one it writes:
//   dense  - one n x n column-major array; block (i, j) starts at
//            off_j * n + off_i with outer stride n (every block exists);
//   sparse - a fixed pattern of upper blocks, each block stored column-major
//            and contiguous (outer stride = rows of the block); the pattern
//            is built once per structure change.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace balins {

class BlockSymmetricMatrix {
 public:
  // Dense layout over blocks of the given sizes. allocate_values = false
  // builds the pattern only (values() empty until resizeValues()).
  void initDense(const std::vector<int>& sizes, bool allocate_values = true);
  // Sparse layout: rows_of_col[j] lists the block rows i <= j present in
  // block column j (need not be sorted or unique; j itself is always added).
  void initSparse(const std::vector<int>& sizes, std::vector<std::vector<int>> rows_of_col,
                  bool allocate_values = true);

  bool isDense() const { return dense_; }
  int numBlocks() const { return static_cast<int>(sizes_.size()); }
  int size() const { return size_; }
  int blockSize(int i) const { return sizes_[i]; }
  int blockOffset(int i) const { return offsets_[i]; }

  // Offset in values() of the upper block (i <= j), or -1 if it is not in
  // the pattern. Outer stride of any block in block row i: stride(i).
  long blockValueOffset(int i, int j) const;
  int stride(int i) const { return dense_ ? size_ : sizes_[i]; }
  // values()[diagonalIndex(t)] is the diagonal entry of scalar row t.
  long diagonalIndex(int t) const { return diagonal_index_[t]; }

  double* values() { return values_.data(); }
  const double* values() const { return values_.data(); }
  std::size_t numValues() const { return values_.size(); }
  void setZero();
  // Exchanges the value array with *other (O(1)); resizeValues() restores the
  // pattern's size after swapping in an empty array.
  void swapValues(std::vector<double>* other) { values_.swap(*other); }
  void resizeValues() { values_.resize(value_count_); }

  // Pattern of block column j (sparse layout): rows and value offsets.
  const std::vector<int>& columnRows(int j) const { return rows_of_col_[j]; }
  const std::vector<long>& columnOffsets(int j) const { return offsets_of_col_[j]; }

  // y = A x with A the full symmetric matrix.
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const;
  // Full symmetric dense copy (tests, the dense solver on a sparse layout).
  Eigen::MatrixXd toDense() const;
  // Fraction of the full n x n matrix covered by the pattern (1 for dense).
  double upperFill() const;

 private:
  bool dense_ = true;
  int size_ = 0;
  std::vector<int> sizes_;
  std::vector<int> offsets_;
  std::vector<std::vector<int>> rows_of_col_;
  std::vector<std::vector<long>> offsets_of_col_;
  std::vector<long> diagonal_index_;
  std::vector<double> values_;
  std::size_t value_count_ = 0;
};

}  // namespace balins
