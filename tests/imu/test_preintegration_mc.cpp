// Monte-Carlo check of the preintegration covariance (500 noisy realizations;
// 4000 in the SLOW CTest entries test_imu_monte_carlo_long:*, the same
// executable with BALINS_MC_RUNS=4000 in its environment).
//
// Each realization: the analytic trajectory's samples over 1 s at 200 Hz
// with white noise (std density/sqrt(h) per sample) and Gauss-Markov biases
// drawn exactly as the covariance models them (imu_sim.h). The factor's
// whitened residual at the TRUE states has |r|^2 = NEES (15 dof) if the
// covariance (and the sign convention of its rotation row) is right. The
// deterministic integration error (2.5e-6 rad, 1.6e-5 m, test_preintegration)
// is < 2 % of the noise std, i.e. < 4e-4 in NEES.
// Sum of 500 NEES ~ chi^2(7500) when consistent; its 99 % two-sided interval
// (Wilson-Hilferty) divided by 500 bounds the average: about [14.37, 15.64].
// Each 3-dof block (p, v, phi, bg, ba) is checked the same way with its
// marginal covariance (chi^2(1500)).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "imu/preintegration_factor.h"
#include "imu_sim.h"
#include "solver/parameter_block.h"

using namespace balins;

namespace {

// chi^2(k) quantile for the standard normal quantile z (Wilson-Hilferty).
double chi2Quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}
constexpr double kZ995 = 2.5758293035489;  // 99 % two-sided

// 500 in the regular test; the SLOW entries run 4000 (bounds 8x tighter in
// dof, so a covariance error of a few percent shows there). An environment
// variable rather than a second build of this file: one executable serves
// both. A value that is not a positive integer is an error, not a silent 500.
int monteCarloRuns() {
  const char* text = std::getenv("BALINS_MC_RUNS");
  if (text == nullptr || *text == '\0') return 500;
  char* end = nullptr;
  const long runs = std::strtol(text, &end, 10);
  if (*end != '\0' || runs < 1 || runs > 1000000) {
    throw std::invalid_argument(std::string("BALINS_MC_RUNS is not a positive integer: ") + text);
  }
  return static_cast<int>(runs);
}

}  // namespace

TEST_CASE("preintegration covariance agrees with Monte-Carlo (NEES within chi-square 99 % bounds)",
          "[imu][preintegration][monte_carlo]") {
  const auto tr = test::AnalyticTrajectory::handheld();
  const double t0 = 0.3, T = 1.0;
  const int runs = monteCarloRuns();
  test::ImuSimOptions sim;
  sim.noise = toSi(r3liveBmi088Noise());
  // Larger bias instability than the preset (x 20) so that the bias blocks
  // and their coupling into dp, dv, dphi matter in the test.
  sim.noise.gyro_bias_std *= 20.0;
  sim.noise.accel_bias_std *= 20.0;
  sim.add_noise = true;
  sim.bias_gauss_markov = true;
  sim.bg0 = Eigen::Vector3d(0.002, -0.001, 0.003);
  sim.ba0 = Eigen::Vector3d(0.05, 0.02, -0.04);
  PreintegrationOptions options;
  options.noise = sim.noise;

  Eigen::Matrix<double, 9, 1> sb;
  sb << tr.velocity(t0), sim.bg0, sim.ba0;
  auto pose_i = ParameterBlock::pose(tr.position(t0), tr.quaternion(t0));
  auto sb_i = ParameterBlock::euclidean(sb);
  auto pose_j = ParameterBlock::pose(tr.position(t0 + T), tr.quaternion(t0 + T));

  double nees_total = 0.0;
  Eigen::Matrix<double, 5, 1> nees_block = Eigen::Matrix<double, 5, 1>::Zero();
  for (int run = 0; run < runs; ++run) {
    sim.seed = 1000 + run;
    const auto data = test::simulateImu(tr, t0, t0 + T, sim);
    Preintegrator pre(options, sim.bg0, sim.ba0, data.samples.front());
    for (std::size_t k = 1; k < data.samples.size(); ++k) pre.addSample(data.samples[k]);
    const ImuPreintegrationFactor factor(pre.result(), sim.gravity_w);
    sb << tr.velocity(t0 + T), data.bg.back(), data.ba.back();
    auto sb_j = ParameterBlock::euclidean(sb);
    const double* x[4] = {pose_i->values(), sb_i->values(), pose_j->values(), sb_j->values()};
    Eigen::Matrix<double, 15, 1> r;
    REQUIRE(factor.evaluate(x, r.data(), nullptr));
    nees_total += r.squaredNorm();
    // Per block: the rotation row of the residual is -dphi; the sign does not
    // change a 3-dof block's own quadratic form.
    const Eigen::Matrix<double, 15, 1> e = factor.unwhitenedResidual(x);
    for (int b = 0; b < 5; ++b) {
      const Eigen::Matrix3d cov = pre.result().covariance.block<3, 3>(3 * b, 3 * b);
      nees_block(b) += e.segment<3>(3 * b).dot(cov.ldlt().solve(e.segment<3>(3 * b)));
    }
  }
  const double lo15 = chi2Quantile(15.0 * runs, -kZ995) / runs, hi15 = chi2Quantile(15.0 * runs, kZ995) / runs;
  const double lo3 = chi2Quantile(3.0 * runs, -kZ995) / runs, hi3 = chi2Quantile(3.0 * runs, kZ995) / runs;
  std::printf("Monte-Carlo %d runs: average NEES %.3f (15 dof, 99%% bounds [%.3f, %.3f])\n", runs, nees_total / runs,
              lo15, hi15);
  const char* names[5] = {"dp", "dv", "dphi", "dbg", "dba"};
  for (int b = 0; b < 5; ++b) {
    std::printf("  %-4s average NEES %.3f (3 dof, 99%% bounds [%.3f, %.3f])\n", names[b], nees_block(b) / runs, lo3,
                hi3);
  }
  CHECK(nees_total / runs > lo15);
  CHECK(nees_total / runs < hi15);
  for (int b = 0; b < 5; ++b) {
    INFO("block " << names[b]);
    CHECK(nees_block(b) / runs > lo3);
    CHECK(nees_block(b) / runs < hi3);
  }
}
