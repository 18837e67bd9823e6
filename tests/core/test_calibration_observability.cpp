// The calibration's evidence (information and step) with the other blocks
// marginalized, and the directions the observability gate holds
// (core/calibration_observability.h).
#include <cmath>

#include <catch2/catch.hpp>

#include "core/calibration_observability.h"
#include "tests/solver/solver_test_factors.h"

namespace balins {
namespace {

using testing::LinearFactor;

Eigen::MatrixXd scalar(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

std::vector<FactorId> allFactors(const Problem& problem) {
  std::vector<FactorId> ids;
  for (const FactorEntry& f : problem.factors()) ids.push_back(f.id);
  return ids;
}

// r1 = (x - 1) / s1, r2 = (x + c - 2) / s2: c is seen only through x, so
// its information is 1 / (s1^2 + s2^2) (the variance of c = 2 - x), not
// the 1 / s2^2 of r2 alone.
TEST_CASE("calibration information: a target seen through a state gets the Schur complement", "[core][observability]") {
  Problem problem;
  auto x = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  auto c = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  const double s1 = 0.3, s2 = 0.4;
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{scalar(1 / s1)},
                                                   Eigen::VectorXd::Constant(1, 1 / s1)),
                    {x});
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{scalar(1 / s2), scalar(1 / s2)},
                                                   Eigen::VectorXd::Constant(1, 2 / s2)),
                    {x, c});
  CalibrationEvidence e;
  REQUIRE(calibrationEvidence(problem, allFactors(problem), {c}, &e));
  REQUIRE(e.information.rows() == 1);
  CHECK(e.information(0, 0) == Approx(1.0 / (s1 * s1 + s2 * s2)).epsilon(1e-12));
  // The problem is linear with its minimum at x = c = 1, so the step from
  // c = 0 that the evidence asks for is exactly 1.
  REQUIRE(e.rhs.size() == 1);
  CHECK(e.rhs(0) / e.information(0, 0) == Approx(1.0).epsilon(1e-12));
  // Only the factors listed count: without r1, x absorbs r2 and c is not
  // observed at all.
  REQUIRE(calibrationEvidence(problem, {allFactors(problem)[1]}, {c}, &e));
  CHECK(std::abs(e.information(0, 0)) < 1e-12);
  CHECK(std::abs(e.rhs(0)) < 1e-12);
}

// r = (x - z + c - 2) / s leaves x - z as a gauge (a null direction of the
// other blocks' information, as the trajectory's position is without its
// prior): the pseudo-inverse gives c no information from it, and r3 = c / s3
// then is all there is.
TEST_CASE("calibration information: a gauge of the other blocks passes no information", "[core][observability]") {
  Problem problem;
  auto x = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  auto z = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  auto c = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  const double s = 0.1, s3 = 0.5;
  problem.addFactor(std::make_shared<LinearFactor>(
                        std::vector<Eigen::MatrixXd>{scalar(1 / s), scalar(-1 / s), scalar(1 / s)},
                        Eigen::VectorXd::Constant(1, 2 / s)),
                    {x, z, c});
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{scalar(1 / s3)},
                                                   Eigen::VectorXd::Zero(1)),
                    {c});
  CalibrationEvidence e;
  REQUIRE(calibrationEvidence(problem, allFactors(problem), {c}, &e));
  CHECK(e.information(0, 0) == Approx(1.0 / (s3 * s3)).epsilon(1e-9));
  CHECK(std::abs(e.rhs(0)) < 1e-9);  // r3 is at its minimum, r absorbed
  // With z fixed, x - z is no gauge any more, but x still absorbs r.
  z->setFixed(true);
  REQUIRE(calibrationEvidence(problem, allFactors(problem), {c}, &e));
  CHECK(e.information(0, 0) == Approx(1.0 / (s3 * s3)).epsilon(1e-9));
  // With x fixed too, r observes c directly: c = 2 s3^2 / (s^2 + s3^2).
  x->setFixed(true);
  REQUIRE(calibrationEvidence(problem, allFactors(problem), {c}, &e));
  CHECK(e.information(0, 0) == Approx(1.0 / (s * s) + 1.0 / (s3 * s3)).epsilon(1e-9));
  CHECK(e.rhs(0) / e.information(0, 0) == Approx(2.0 * s3 * s3 / (s * s + s3 * s3)).epsilon(1e-9));
}

TEST_CASE("calibration information: a target no listed factor touches is an error, not a number",
          "[core][observability]") {
  Problem problem;
  auto x = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  auto c = problem.addParameterBlock(ParameterBlock::euclidean(Eigen::VectorXd::Zero(1)));
  problem.addFactor(std::make_shared<LinearFactor>(std::vector<Eigen::MatrixXd>{scalar(1)}, Eigen::VectorXd::Zero(1)),
                    {x});
  CalibrationEvidence e;
  e.information = Eigen::MatrixXd::Constant(1, 1, 7.0);
  CHECK_FALSE(calibrationEvidence(problem, allFactors(problem), {c}, &e));
  CHECK(e.information(0, 0) == 7.0);
}

CalibrationEvidence evidenceOf(const Eigen::MatrixXd& information, const Eigen::VectorXd& step) {
  return {information, information * step};
}

// Information diag(400, 0.25) against stds (0.1, 1): 4 and 0.25 guess
// informations; at ratio 1 the second coordinate is held, its row is
// e_2 / std_2, so row . dx is the move in guess sigmas.
TEST_CASE("held directions: measured in the guess's sigmas", "[core][observability]") {
  const ObservabilityRule by_ratio{1.0, 1e300};  // no significance test
  const Eigen::MatrixXd I = Eigen::Vector2d(400.0, 0.25).asDiagonal();
  const Eigen::Vector2d no_step = Eigen::Vector2d::Zero();
  Eigen::MatrixXd rows = heldDirectionRows(evidenceOf(I, no_step), Eigen::Vector2d(0.1, 1.0), by_ratio);
  REQUIRE(rows.rows() == 1);
  CHECK(std::abs(rows(0, 0)) < 1e-12);
  CHECK(std::abs(rows(0, 1)) == Approx(1.0).epsilon(1e-12));
  // A guess four times looser makes the second coordinate observed enough.
  CHECK(heldDirectionRows(evidenceOf(I, no_step), Eigen::Vector2d(0.1, 4.0), by_ratio).rows() == 0);
  // A rotated information: the weak direction is (1, -1) / sqrt(2) in the
  // scaled space, whatever the basis.
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(M_PI / 4).toRotationMatrix();
  const Eigen::MatrixXd I_rot = R * Eigen::Vector2d(9.0, 0.01).asDiagonal() * R.transpose();
  rows = heldDirectionRows(evidenceOf(I_rot, no_step), Eigen::Vector2d(1.0, 1.0), by_ratio);
  REQUIRE(rows.rows() == 1);
  CHECK(std::abs(rows(0, 0) + rows(0, 1)) < 1e-12);
  CHECK(rows.row(0).norm() == Approx(1.0).epsilon(1e-12));
  CHECK(heldDirectionRows(evidenceOf(I_rot, no_step), Eigen::Vector2d(1.0, 1.0), {0.0, 1e300}).rows() == 0);
}

// Guess informations 4 and 4 (below min_ratio 100): a step of 2 guess
// sigmas has chi-square 4 * 2^2 = 16 >= 9 and is released, one of 1 sigma
// (chi-square 4) is held; with information 0.25 (below the guess's) even a
// 20-sigma step (chi-square 100) stays held.
TEST_CASE("held directions: a significant step releases a direction the guess knows as well", "[core][observability]") {
  const ObservabilityRule rule{100.0, 9.0};
  const Eigen::Vector2d stds(0.1, 1.0);
  const Eigen::MatrixXd I = Eigen::Vector2d(400.0, 4.0).asDiagonal();
  Eigen::MatrixXd rows = heldDirectionRows(evidenceOf(I, Eigen::Vector2d(0.1 * 1.0, 1.0 * 2.0)), stds, rule);
  REQUIRE(rows.rows() == 1);
  CHECK(std::abs(rows(0, 0)) == Approx(10.0).epsilon(1e-12));  // e_1 / 0.1: the first coordinate is held
  CHECK(std::abs(rows(0, 1)) < 1e-12);
  CHECK(heldDirectionRows(evidenceOf(I, Eigen::Vector2d(0.1 * 3.0, 1.0 * 2.0)), stds, rule).rows() == 0);
  CHECK(heldDirectionRows(evidenceOf(I, Eigen::Vector2d::Zero()), stds, rule).rows() == 2);
  const Eigen::MatrixXd weak = Eigen::Vector2d(400.0, 0.25).asDiagonal();
  CHECK(heldDirectionRows(evidenceOf(weak, Eigen::Vector2d(0.3, 20.0)), stds, rule).rows() == 1);
}

}  // namespace
}  // namespace balins
