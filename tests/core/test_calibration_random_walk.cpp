// core/calibration_random_walk.h: the walk is the Kalman prediction step in
// information form. On a prior with covariance Sigma = H^-1 it must give
// Sigma'_xx = Sigma_xx, Sigma'_xc = Sigma_xc, Sigma'_cc = Sigma_cc + Q and
// the same minimizer (the walk has zero mean).
#include <random>

#include <catch2/catch.hpp>

#include <Eigen/Cholesky>

#include "core/calibration_random_walk.h"
#include "solver/parameter_block.h"

namespace balins {
namespace {

struct Fixture {
  std::shared_ptr<ParameterBlock> pose = ParameterBlock::pose(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity(), "pose");
  std::shared_ptr<ParameterBlock> speed = ParameterBlock::euclidean(Eigen::Vector3d(0.1, 0.2, 0.3), "speed");
  std::shared_ptr<ParameterBlock> extrinsic =
      ParameterBlock::pose(Eigen::Vector3d(0.1, 0.0, -0.2), Eigen::Quaterniond::Identity(), "extrinsic");
  std::shared_ptr<ParameterBlock> time_delay = ParameterBlock::scalar(0.01, "time_delay");
  std::vector<ParameterBlock*> blocks{pose.get(), extrinsic.get(), speed.get(), time_delay.get()};
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  std::shared_ptr<MarginalizationPrior> prior;

  explicit Fixture(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    const int dim = 6 + 6 + 3 + 1;
    Eigen::MatrixXd A(dim + 5, dim);
    for (int i = 0; i < A.rows(); ++i)
      for (int j = 0; j < dim; ++j) A(i, j) = n(rng);
    H = A.transpose() * A + 0.1 * Eigen::MatrixXd::Identity(dim, dim);
    g.resize(dim);
    for (int i = 0; i < dim; ++i) g[i] = n(rng);
    // Square-root form: H = J^T J with J = L^T, and J^T r0 = g.
    const Eigen::LLT<Eigen::MatrixXd> llt(H);
    const Eigen::MatrixXd J = llt.matrixU();
    const Eigen::VectorXd r0 = J.transpose().triangularView<Eigen::Lower>().solve(g);
    Eigen::VectorXd x0(7 + 7 + 3 + 1);
    int o = 0;
    for (ParameterBlock* b : blocks) {
      x0.segment(o, b->ambientSize()) = b->vector();
      o += b->ambientSize();
    }
    const std::vector<const ParameterBlock*> cb(blocks.begin(), blocks.end());
    prior = std::make_shared<MarginalizationPrior>(cb, x0, J, r0, 0.0);
  }
};

Eigen::MatrixXd informationOf(const MarginalizationPrior& p) { return p.jacobian().transpose() * p.jacobian(); }
Eigen::VectorXd gradientOf(const MarginalizationPrior& p) {
  return p.jacobian().transpose() * p.residualAtLinearizationPoint();
}

TEST_CASE("calibration random walk: Kalman prediction of the covariance, same minimizer", "[core][random_walk]") {
  for (unsigned seed : {1u, 2u, 3u}) {
    Fixture f(seed);
    // The extrinsic (tangent 6..11) and the time delay (15) walk; rotation
    // and position with different variances, one coordinate not at all.
    Eigen::VectorXd q_ext(6);
    q_ext << 1e-3, 2e-3, 0.0, 1e-4, 1e-4, 3e-4;
    const std::vector<Eigen::VectorXd> q{Eigen::VectorXd(), q_ext, Eigen::VectorXd(), Eigen::VectorXd::Constant(1, 4e-2)};
    const auto walked = addCalibrationRandomWalk(*f.prior, f.blocks, q);
    const Eigen::MatrixXd H2 = informationOf(*walked);
    const Eigen::MatrixXd S = f.H.inverse();
    const Eigen::MatrixXd S2 = H2.inverse();
    Eigen::MatrixXd expected = S;
    for (int i = 0; i < 6; ++i) expected(6 + i, 6 + i) += q_ext[i];
    expected(15, 15) += 4e-2;
    // Inverses of matrices with condition number ~1e3-1e4 in double:
    // 1e-9 relative to the largest entry is 1e3 above the rounding floor.
    INFO("seed " << seed);
    CHECK((S2 - expected).cwiseAbs().maxCoeff() < 1e-9 * S.cwiseAbs().maxCoeff());
    // Minimizer -H^-1 g unchanged.
    const Eigen::VectorXd d1 = -S * f.g, d2 = -S2 * gradientOf(*walked);
    CHECK((d1 - d2).norm() < 1e-9 * d1.norm());
    CHECK(walked->linearizationPoint() == f.prior->linearizationPoint());
  }
}

TEST_CASE("calibration random walk: scalar information h becomes 1 / (1/h + q); tiny q changes nothing",
          "[core][random_walk]") {
  auto td = ParameterBlock::scalar(0.0, "time_delay");
  std::vector<ParameterBlock*> blocks{td.get()};
  const double h = 400.0, q = 0.01;
  Eigen::MatrixXd J(1, 1);
  J << std::sqrt(h);
  auto prior = std::make_shared<MarginalizationPrior>(std::vector<const ParameterBlock*>{td.get()},
                                                      Eigen::VectorXd::Zero(1), J, Eigen::VectorXd::Constant(1, 0.5), 0.0);
  const auto walked = addCalibrationRandomWalk(*prior, blocks, {Eigen::VectorXd::Constant(1, q)});
  CHECK(informationOf(*walked)(0, 0) == Approx(1.0 / (1.0 / h + q)).epsilon(1e-12));
  const auto barely = addCalibrationRandomWalk(*prior, blocks, {Eigen::VectorXd::Constant(1, 1e-14)});
  CHECK(informationOf(*barely)(0, 0) == Approx(h).epsilon(1e-10));
}

TEST_CASE("calibration random walk: wrong sizes and negative variances are errors", "[core][random_walk]") {
  Fixture f(4);
  const std::vector<Eigen::VectorXd> too_few{Eigen::VectorXd(), Eigen::VectorXd()};
  CHECK_THROWS_AS(addCalibrationRandomWalk(*f.prior, f.blocks, too_few), std::invalid_argument);
  const std::vector<Eigen::VectorXd> wrong_size{Eigen::VectorXd(), Eigen::VectorXd::Constant(3, 1e-3),
                                                Eigen::VectorXd(), Eigen::VectorXd()};
  CHECK_THROWS_AS(addCalibrationRandomWalk(*f.prior, f.blocks, wrong_size), std::invalid_argument);
  const std::vector<Eigen::VectorXd> negative{Eigen::VectorXd(), Eigen::VectorXd(), Eigen::VectorXd(),
                                              Eigen::VectorXd::Constant(1, -1.0)};
  CHECK_THROWS_AS(addCalibrationRandomWalk(*f.prior, f.blocks, negative), std::invalid_argument);
}

}  // namespace
}  // namespace balins
