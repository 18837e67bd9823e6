#include "core/calibration_random_walk.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

namespace balins {

std::shared_ptr<MarginalizationPrior> addCalibrationRandomWalk(const MarginalizationPrior& prior,
                                                               const std::vector<ParameterBlock*>& blocks,
                                                               const std::vector<Eigen::VectorXd>& q_per_block,
                                                               double rank_threshold) {
  if (blocks.size() != q_per_block.size()) {
    throw std::invalid_argument("addCalibrationRandomWalk: one variance vector per block is needed");
  }
  const Eigen::MatrixXd& J = prior.jacobian();
  const int n = static_cast<int>(J.cols());
  // Tangent indices of the walking (c) and the other (x) coordinates.
  std::vector<int> c_idx, x_idx;
  std::vector<double> q;
  int offset = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const int size = blocks[b]->tangentSize();
    const Eigen::VectorXd& qb = q_per_block[b];
    if (qb.size() != 0 && qb.size() != size) {
      throw std::invalid_argument("addCalibrationRandomWalk: the variance vector of block '" + blocks[b]->name() +
                                  "' has " + std::to_string(qb.size()) + " entries, the block " +
                                  std::to_string(size));
    }
    for (int i = 0; i < size; ++i) {
      if (qb.size() != 0 && (!(qb[i] >= 0.0) || !std::isfinite(qb[i]))) {
        throw std::invalid_argument("addCalibrationRandomWalk: variances of block '" + blocks[b]->name() +
                                    "' must be finite and >= 0");
      }
      if (qb.size() == 0 || qb[i] == 0.0) {
        x_idx.push_back(offset + i);
        continue;
      }
      c_idx.push_back(offset + i);
      q.push_back(qb[i]);
    }
    offset += size;
  }
  if (offset != n) {
    throw std::invalid_argument("addCalibrationRandomWalk: the blocks have " + std::to_string(offset) +
                                " tangent dimensions, the prior " + std::to_string(n));
  }
  if (c_idx.empty()) return std::make_shared<MarginalizationPrior>(prior);

  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd g = J.transpose() * prior.residualAtLinearizationPoint();
  const Eigen::VectorXd q_inv = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size())).cwiseInverse();
  const Eigen::MatrixXd Hxc = H(x_idx, c_idx);
  // M = H_cc + Q^-1 is positive definite because Q^-1 is.
  Eigen::MatrixXd M = H(c_idx, c_idx);
  M.diagonal() += q_inv;
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  const Eigen::MatrixXd Minv_Hcx = llt.solve(Hxc.transpose());
  const Eigen::VectorXd Minv_gc = llt.solve(Eigen::VectorXd(g(c_idx)));
  const Eigen::MatrixXd Minv = llt.solve(Eigen::MatrixXd::Identity(M.rows(), M.cols()));

  Eigen::MatrixXd Hn(n, n);
  Eigen::VectorXd gn(n);
  Hn(x_idx, x_idx) = H(x_idx, x_idx) - Hxc * Minv_Hcx;
  Hn(x_idx, c_idx) = Minv_Hcx.transpose() * q_inv.asDiagonal();
  Hn(c_idx, x_idx) = Eigen::MatrixXd(Hn(x_idx, c_idx).transpose());
  Hn(c_idx, c_idx) = Eigen::MatrixXd(q_inv.asDiagonal()) - q_inv.asDiagonal() * Minv * q_inv.asDiagonal();
  gn(x_idx) = g(x_idx) - Hxc * Minv_gc;
  gn(c_idx) = q_inv.asDiagonal() * Minv_gc;

  SquareRootForm root = squareRootForm(Hn, gn, rank_threshold);
  const std::vector<const ParameterBlock*> const_blocks(blocks.begin(), blocks.end());
  return std::make_shared<MarginalizationPrior>(const_blocks, prior.linearizationPoint(), std::move(root.J),
                                                std::move(root.r0), prior.costOffset());
}

}  // namespace balins
