#include "core/calibration_random_walk.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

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
  const int nc = static_cast<int>(c_idx.size());
  const int nx = static_cast<int>(x_idx.size());
  auto sub = [&](const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd m(rows.size(), cols.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < cols.size(); ++j) m(i, j) = H(rows[i], cols[j]);
    return m;
  };
  const Eigen::MatrixXd Hxx = sub(x_idx, x_idx), Hxc = sub(x_idx, c_idx), Hcc = sub(c_idx, c_idx);
  Eigen::VectorXd gx(nx), gc(nc), q_inv(nc);
  for (int i = 0; i < nx; ++i) gx[i] = g[x_idx[i]];
  for (int i = 0; i < nc; ++i) {
    gc[i] = g[c_idx[i]];
    q_inv[i] = 1.0 / q[i];
  }
  // M = H_cc + Q^-1 is positive definite because Q^-1 is.
  Eigen::MatrixXd M = Hcc;
  M.diagonal() += q_inv;
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  const Eigen::MatrixXd Minv_Hcx = llt.solve(Hxc.transpose());
  const Eigen::VectorXd Minv_gc = llt.solve(gc);
  const Eigen::MatrixXd Minv = llt.solve(Eigen::MatrixXd::Identity(nc, nc));

  const Eigen::MatrixXd Hxx_new = Hxx - Hxc * Minv_Hcx;
  const Eigen::MatrixXd Hxc_new = Minv_Hcx.transpose() * q_inv.asDiagonal();
  const Eigen::MatrixXd Hcc_new = Eigen::MatrixXd(q_inv.asDiagonal()) - q_inv.asDiagonal() * Minv * q_inv.asDiagonal();
  const Eigen::VectorXd gx_new = gx - Hxc * Minv_gc;
  const Eigen::VectorXd gc_new = q_inv.asDiagonal() * Minv_gc;
  Eigen::MatrixXd Hn = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd gn = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nx; ++i) {
    gn[x_idx[i]] = gx_new[i];
    for (int j = 0; j < nx; ++j) Hn(x_idx[i], x_idx[j]) = Hxx_new(i, j);
    for (int j = 0; j < nc; ++j) Hn(x_idx[i], c_idx[j]) = Hn(c_idx[j], x_idx[i]) = Hxc_new(i, j);
  }
  for (int i = 0; i < nc; ++i) {
    gn[c_idx[i]] = gc_new[i];
    for (int j = 0; j < nc; ++j) Hn(c_idx[i], c_idx[j]) = Hcc_new(i, j);
  }

  // Back to the square-root form r = r0 + J d, as marginalize() does:
  // H' = V S V^T, J' = S^1/2 V^T, r0' = S^-1/2 V^T g'.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hn + Hn.transpose()));
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double threshold = rank_threshold * std::max(ev.maxCoeff(), 0.0);
  std::vector<int> keep;
  for (int i = 0; i < n; ++i) {
    if (ev[i] > threshold && ev[i] > 0.0) keep.push_back(i);
  }
  Eigen::MatrixXd Jn(keep.size(), n);
  Eigen::VectorXd r0n(keep.size());
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const double s = std::sqrt(ev[keep[k]]);
    const Eigen::VectorXd v = es.eigenvectors().col(keep[k]);
    Jn.row(static_cast<Eigen::Index>(k)) = s * v.transpose();
    r0n[static_cast<Eigen::Index>(k)] = v.dot(gn) / s;
  }
  const std::vector<const ParameterBlock*> const_blocks(blocks.begin(), blocks.end());
  return std::make_shared<MarginalizationPrior>(const_blocks, prior.linearizationPoint(), std::move(Jn),
                                                std::move(r0n), prior.costOffset());
}

}  // namespace balins
