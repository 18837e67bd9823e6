#include "solver/block_matrix.h"

#include <algorithm>

namespace balins {

namespace {

std::vector<int> prefixOffsets(const std::vector<int>& sizes, int* total) {
  std::vector<int> offsets(sizes.size());
  int acc = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    offsets[i] = acc;
    acc += sizes[i];
  }
  *total = acc;
  return offsets;
}

}  // namespace

void BlockSymmetricMatrix::initDense(const std::vector<int>& sizes, bool allocate_values) {
  dense_ = true;
  sizes_ = sizes;
  offsets_ = prefixOffsets(sizes_, &size_);
  rows_of_col_.clear();
  offsets_of_col_.clear();
  value_count_ = static_cast<std::size_t>(size_) * size_;
  if (allocate_values) {
    values_.assign(value_count_, 0.0);
  } else {
    std::vector<double>().swap(values_);
  }
  diagonal_index_.resize(size_);
  for (int t = 0; t < size_; ++t) diagonal_index_[t] = static_cast<long>(t) * size_ + t;
}

void BlockSymmetricMatrix::initSparse(const std::vector<int>& sizes, std::vector<std::vector<int>> rows_of_col,
                                      bool allocate_values) {
  dense_ = false;
  sizes_ = sizes;
  offsets_ = prefixOffsets(sizes_, &size_);
  rows_of_col_ = std::move(rows_of_col);
  rows_of_col_.resize(sizes_.size());
  offsets_of_col_.assign(sizes_.size(), {});
  long acc = 0;
  for (std::size_t j = 0; j < sizes_.size(); ++j) {
    std::vector<int>& rows = rows_of_col_[j];
    rows.push_back(static_cast<int>(j));
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    offsets_of_col_[j].resize(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      offsets_of_col_[j][k] = acc;
      acc += static_cast<long>(sizes_[rows[k]]) * sizes_[j];
    }
  }
  value_count_ = static_cast<std::size_t>(acc);
  if (allocate_values) {
    values_.assign(value_count_, 0.0);
  } else {
    std::vector<double>().swap(values_);
  }
  diagonal_index_.resize(size_);
  for (std::size_t j = 0; j < sizes_.size(); ++j) {
    const long base = blockValueOffset(static_cast<int>(j), static_cast<int>(j));
    for (int k = 0; k < sizes_[j]; ++k) diagonal_index_[offsets_[j] + k] = base + static_cast<long>(k) * sizes_[j] + k;
  }
}

long BlockSymmetricMatrix::blockValueOffset(int i, int j) const {
  if (dense_) return static_cast<long>(offsets_[j]) * size_ + offsets_[i];
  const std::vector<int>& rows = rows_of_col_[j];
  auto it = std::lower_bound(rows.begin(), rows.end(), i);
  if (it == rows.end() || *it != i) return -1;
  return offsets_of_col_[j][it - rows.begin()];
}

void BlockSymmetricMatrix::setZero() { std::fill(values_.begin(), values_.end(), 0.0); }

void BlockSymmetricMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
  y->setZero(size_);
  if (dense_) {
    Eigen::Map<const Eigen::MatrixXd> A(values_.data(), size_, size_);
    y->noalias() = A.selfadjointView<Eigen::Upper>() * x;
    return;
  }
  using Stride = Eigen::OuterStride<>;
  for (std::size_t j = 0; j < sizes_.size(); ++j) {
    const int nj = sizes_[j];
    const int oj = offsets_[j];
    for (std::size_t k = 0; k < rows_of_col_[j].size(); ++k) {
      const int i = rows_of_col_[j][k];
      const int ni = sizes_[i];
      const int oi = offsets_[i];
      Eigen::Map<const Eigen::MatrixXd, 0, Stride> B(values_.data() + offsets_of_col_[j][k], ni, nj, Stride(ni));
      y->segment(oi, ni).noalias() += B * x.segment(oj, nj);
      if (i != static_cast<int>(j)) y->segment(oj, nj).noalias() += B.transpose() * x.segment(oi, ni);
    }
  }
}

Eigen::MatrixXd BlockSymmetricMatrix::toDense() const {
  if (dense_) {
    Eigen::Map<const Eigen::MatrixXd> A(values_.data(), size_, size_);
    Eigen::MatrixXd full = A.selfadjointView<Eigen::Upper>();
    return full;
  }
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(size_, size_);
  using Stride = Eigen::OuterStride<>;
  for (std::size_t j = 0; j < sizes_.size(); ++j) {
    for (std::size_t k = 0; k < rows_of_col_[j].size(); ++k) {
      const int i = rows_of_col_[j][k];
      Eigen::Map<const Eigen::MatrixXd, 0, Stride> B(values_.data() + offsets_of_col_[j][k], sizes_[i], sizes_[j],
                                                     Stride(sizes_[i]));
      full.block(offsets_[i], offsets_[j], sizes_[i], sizes_[j]) = B;
      if (i != static_cast<int>(j)) full.block(offsets_[j], offsets_[i], sizes_[j], sizes_[i]) = B.transpose();
    }
  }
  return full;
}

double BlockSymmetricMatrix::upperFill() const {
  if (size_ == 0) return 0.0;
  const double n = size_;
  if (dense_) return 1.0;
  // Entries of the full symmetric matrix: off-diagonal blocks count twice.
  double stored = 0.0;
  for (std::size_t j = 0; j < sizes_.size(); ++j)
    for (int i : rows_of_col_[j])
      stored += (i == static_cast<int>(j) ? 1.0 : 2.0) * static_cast<double>(sizes_[i]) * sizes_[j];
  return stored / (n * n);
}

}  // namespace balins
