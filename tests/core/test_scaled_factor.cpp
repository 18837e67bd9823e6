// core/scaled_factor.h: residual and Jacobians scaled by sqrt(weight), the
// Huber cost exactly weight times the original's with delta * sqrt(weight).
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "core/prior_factors.h"
#include "core/scaled_factor.h"
#include "solver/lie.h"
#include "solver/loss.h"
#include "solver/manifold.h"
#include "solver/numeric_jacobian.h"
#include "solver/parameter_block.h"

namespace balins {
namespace {

TEST_CASE("ScaledFactor scales residual and Jacobians by sqrt(weight)", "[core][scaled_factor]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d stds;
  stds << 0.1, 0.2, 0.3, 0.01, 0.02, 0.03;
  const auto inner = std::make_shared<PosePriorFactor>(Eigen::Vector3d(1, 2, 3),
                                                       quatExp(Eigen::Vector3d(0.1, -0.2, 0.3)), stds);
  const double weight = 0.1;
  const ScaledFactor scaled(inner, weight);
  REQUIRE(scaled.residualSize() == inner->residualSize());
  REQUIRE(scaled.tangentSizes() == inner->tangentSizes());
  for (int trial = 0; trial < 5; ++trial) {
    auto block = ParameterBlock::pose(Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                      quatExp(Eigen::Vector3d(u(rng), u(rng), u(rng))), "pose");
    const double* values[] = {block->values()};
    double r_in[6], r_sc[6], J_in[36], J_sc[36];
    double* jin[] = {J_in};
    double* jsc[] = {J_sc};
    REQUIRE(inner->evaluate(values, r_in, jin));
    REQUIRE(scaled.evaluate(values, r_sc, jsc));
    // Products with sqrt(0.1): one rounding each, so 1e-15 relative.
    for (int i = 0; i < 6; ++i) CHECK(r_sc[i] == Approx(std::sqrt(weight) * r_in[i]).epsilon(1e-14));
    for (int i = 0; i < 36; ++i) CHECK(J_sc[i] == Approx(std::sqrt(weight) * J_in[i]).epsilon(1e-14).margin(1e-300));
    // And the scaled Jacobian is the derivative of the scaled residual
    // (central differences, tolerance of solver/numeric_jacobian.h).
    const JacobianCheck check = checkJacobians(scaled, {block.get()});
    INFO(check.report());
    CHECK(check.passed(1e-6));
  }
}

TEST_CASE("Huber with delta sqrt(w) on the scaled residual is w times the Huber cost", "[core][scaled_factor]") {
  const double delta = 1.0, weight = 0.1;
  const HuberLoss original(delta), scaled(delta * std::sqrt(weight));
  // Inside, at and beyond the threshold.
  for (double s : {0.0, 0.3, 1.0, 2.5, 40.0}) {
    double rho[3], rho_w[3];
    original.evaluate(s, rho);
    scaled.evaluate(weight * s, rho_w);
    CHECK(rho_w[0] == Approx(weight * rho[0]).epsilon(1e-12).margin(1e-300));
  }
}

TEST_CASE("ScaledFactor rejects a bad weight or a null factor", "[core][scaled_factor]") {
  Vector6d stds = Vector6d::Ones();
  const auto inner =
      std::make_shared<PosePriorFactor>(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), stds);
  CHECK_THROWS_AS(ScaledFactor(inner, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(ScaledFactor(inner, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(ScaledFactor(inner, std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(ScaledFactor(nullptr, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace balins
