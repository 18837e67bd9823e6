// The back end on hand-built windows (tests/core/window_fixture.h): the
// LiDAR constraints, the window solve, outlier culling, rejection of a bad
// solve, calibration gating, the t_d reset and marginalization.
#include <cmath>

#include <catch2/catch.hpp>

#include "core/lidar_constraints.h"
#include "core/sliding_window.h"
#include "core/window_solver.h"
#include "solver/lie.h"
#include "solver/normal_equations.h"
#include "tests/core/window_fixture.h"

namespace balins {
namespace {

EstimatorOptions fixtureOptions(MeasurementModel model, BaFormulation formulation = BaFormulation::kThickness) {
  EstimatorOptions o;
  o.model = model;
  o.formulation = formulation;
  // The room is noise-free, so the adaptive sigma (eq. 14) would sit at its
  // floor; a floor at a LiDAR's range noise (2 cm) keeps a 5 cm error of the
  // newest pose in Huber's quadratic zone, as real data does.
  o.same_plane.min_sigma_eps = 0.02;
  // min_cost_change stops a solve whose cost moves by less than noise
  // could tell; without noise nothing is below it, and the checks here ask
  // for round-off.
  o.optimization.min_cost_change = 0.0;
  o.calibration.estimate_extrinsic = false;
  o.calibration.estimate_time_delay = false;
  return o;
}

std::vector<ConstraintKeyframe> constraintKeyframes(const SlidingWindow& w) {
  std::vector<ConstraintKeyframe> ck;
  for (const WindowKeyframe& k : w.keyframes()) {
    ck.push_back({k.id, &k == &w.newest() ? nullptr : k.map.get(), k.pose.get(), k.motion});
  }
  return ck;
}

double maxAbsResidual(const std::vector<LidarConstraint>& constraints) {
  double worst = 0.0;
  std::vector<const double*> values;
  for (const LidarConstraint& c : constraints) {
    values.clear();
    for (const ParameterBlock* b : c.blocks) values.push_back(b->values());
    double r = 0.0;
    REQUIRE(c.factor->evaluate(values.data(), &r, nullptr));
    worst = std::max(worst, std::abs(r));
  }
  return worst;
}

double positionError(const WindowKeyframe& k, const NavState& truth) {
  return (k.T_w_b().translation() - truth.p_w_b).norm();
}

double attitudeError(const WindowKeyframe& k, const NavState& truth) {
  return so3Log(Eigen::Matrix3d(truth.q_w_b.toRotationMatrix().transpose() * k.T_w_b().linear())).norm();
}

// Marginal covariance of the newest keyframe's [pose, speed-bias] (15 x 15)
// from the Gauss-Newton Hessian of every factor, at the current values.
Eigen::MatrixXd newestCovariance(SlidingWindow& w) {
  std::vector<const FactorEntry*> factors;
  for (const FactorEntry& f : w.problem().factors()) factors.push_back(&f);
  std::vector<ParameterBlock*> variables;
  for (const auto& b : w.problem().parameterBlocks())
    if (!b->isFixed()) variables.push_back(b.get());
  NormalEquations eq;
  eq.build(factors, variables, false, true);
  REQUIRE(eq.linearize());
  const Eigen::MatrixXd H = eq.denseHessian();
  const Eigen::MatrixXd P = H.ldlt().solve(Eigen::MatrixXd::Identity(H.rows(), H.cols()));
  const auto& order = eq.orderedBlocks();
  const auto& offsets = eq.blockOffsets();
  int pose = -1, speedbias = -1;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (order[i] == w.newest().pose.get()) pose = offsets[i];
    if (order[i] == w.newest().speedbias.get()) speedbias = offsets[i];
  }
  REQUIRE(pose >= 0);
  REQUIRE(speedbias == pose + 6);  // the window adds them one after the other
  return P.block(pose, pose, 15, 15);
}

}  // namespace

// Noise-free faces: every voxel centroid lies on its face (window_fixture.h),
// so at the truth each residual is round-off of coordinates of ~20 m: far
// below 1e-9 whitened (sigma 0.1 m for FF-LINS; BA residuals are Gamma /
// sigma_Gamma with Gamma ~ (1e-14 m)^2). Moving the newest pose by 5 cm
// must make them visible (FF-LINS: ~0.05 m / 0.1 m).
TEST_CASE("LiDAR constraints of an exact window vanish at the truth and see a moved pose", "[core][window]") {
  for (const MeasurementModel model : {MeasurementModel::kFfLins, MeasurementModel::kBaLins}) {
    INFO("model " << toString(model));
    test::WindowFixture fx(fixtureOptions(model));
    fx.addKeyframes(5);
    SlidingWindow& w = fx.window();
    LidarConstraintStats stats;
    const std::vector<LidarConstraint> constraints =
        buildLidarConstraints(constraintKeyframes(w), w.newest().query_points, w.extrinsic(), w.timeDelay(),
                              fx.options(), &stats)
            .factors;
    REQUIRE(constraints.size() > 100);
    CHECK(stats.used_point_to_plane == (model == MeasurementModel::kFfLins));
    for (const LidarConstraint& c : constraints) {
      REQUIRE(c.blocks.size() == static_cast<std::size_t>(c.factor->numBlocks()));
      CHECK(c.blocks[c.newest_block] == w.newest().pose.get());
      CHECK(c.blocks[c.blocks.size() - 2] == w.extrinsic());
      CHECK(c.blocks.back() == w.timeDelay());
    }
    CHECK(maxAbsResidual(constraints) < 1e-9);
    const NavState moved = test::perturbed(fx.truth(4), Eigen::Vector3d(0.05, 0.0, 0.0), Eigen::Vector3d::Zero());
    double pose[7], speedbias[9];
    toBlocks(moved, pose, speedbias);
    w.newest().pose->setValues(pose);
    CHECK(maxAbsResidual(constraints) > 1e-3);
  }
}

// Zero-residual problem: Gauss-Newton converges quadratically, so 15 LM
// iterations from 5 cm / 0.3 deg end at round-off; 1e-6 m and 1e-6 rad
// leave four orders of magnitude to the perturbation.
void checkRecoversPerturbedPose(MeasurementModel model, BaFormulation formulation = BaFormulation::kThickness) {
  test::WindowFixture fx(fixtureOptions(model, formulation));
  fx.addKeyframes(4);
  fx.addKeyframe(4, test::perturbed(fx.truth(4), Eigen::Vector3d(0.05, -0.03, 0.02), Eigen::Vector3d(3e-3, -2e-3, 4e-3)));
  WindowSolver solver(fx.options());
  const WindowSolveOutcome outcome = solver.solve(fx.window());
  for (const EstimatorEvent& e : outcome.events) UNSCOPED_INFO(toString(e.kind) << ": " << e.message);
  CHECK_FALSE(outcome.rejected);
  CHECK(outcome.events.empty());
  CHECK(outcome.culled_factors == 0);
  CHECK(outcome.lidar_factors > 100);
  CHECK(positionError(fx.window().newest(), fx.truth(4)) < 1e-6);
  CHECK(attitudeError(fx.window().newest(), fx.truth(4)) < 1e-6);
}

TEST_CASE("the window solve recovers a perturbed newest pose (FF-LINS point-to-plane)", "[core][window]") {
  checkRecoversPerturbedPose(MeasurementModel::kFfLins);
}

TEST_CASE("the window solve recovers a perturbed newest pose (plane landmarks)", "[core][window]") {
  checkRecoversPerturbedPose(MeasurementModel::kBaLins, BaFormulation::kPlaneLandmarks);
}

// The thickness cost with its second-order term ends about where the
// Gauss-Newton thickness does (1.5 cm left): on this window the clamped
// curvature does not restore quadratic convergence, although it does for
// the isolated clusters of tests/lidar/test_plane_formulations_solve.cpp
// (docs/design.md, "The plane-point BA formulations").
TEST_CASE("the window solve recovers a perturbed newest pose (thickness with its curvature)",
          "[core][window][!shouldfail]") {
  checkRecoversPerturbedPose(MeasurementModel::kBaLins, BaFormulation::kThicknessCurvature);
}

// The paper's thickness residual fails this: its Gauss-Newton Hessian has
// rank 1 per cluster and vanishes with the residuals, so LM converges
// linearly (2.3 cm left of the 5 cm after 5 + 10 iterations), the
// degeneracy test fires and culling removes clusters the next step would
// have fitted (docs/design.md, "The plane-point BA formulations").
TEST_CASE("the window solve recovers a perturbed newest pose (paper's thickness residual)",
          "[core][window][!shouldfail]") {
  checkRecoversPerturbedPose(MeasurementModel::kBaLins);
}

// A query point 0.25 m in front of the wall y = 9 (range ~8 m, so it passes
// the association's gates: 0.25 < 0.45 m and 0.25 / sqrt(8) = 0.09 < 0.1).
// Its point-to-plane residual is 0.25 / 0.1 = 2.5, r^2 = 6.25 > 3.841: after
// the first step it is culled, once per keyframe it associated with, and
// nothing else is (the other residuals are zero).
TEST_CASE("outlier culling removes a planted outlier and nothing else", "[core][window]") {
  test::WindowFixture fx(fixtureOptions(MeasurementModel::kFfLins));
  fx.addKeyframes(4);
  fx.plantQueryPoint(4, Eigen::Vector3d(3.0, 9.0 - 0.25, 2.5));
  fx.addKeyframe(4, fx.truth(4));
  SlidingWindow& w = fx.window();
  const Eigen::Vector3d outlier_r = w.newest().query_points.back();
  const std::vector<LidarConstraint> constraints =
      buildLidarConstraints(constraintKeyframes(w), w.newest().query_points, w.extrinsic(), w.timeDelay(),
                            fx.options(), nullptr)
          .factors;
  int outlier_factors = 0;
  for (const LidarConstraint& c : constraints) {
    std::vector<const double*> values;
    for (const ParameterBlock* b : c.blocks) values.push_back(b->values());
    double r = 0.0;
    REQUIRE(c.factor->evaluate(values.data(), &r, nullptr));
    if (std::abs(r) > 1.0) ++outlier_factors;
  }
  INFO("outlier at " << outlier_r.transpose() << " in the newest LiDAR frame");
  REQUIRE(outlier_factors == 4);  // one association per older keyframe
  WindowSolver solver(fx.options());
  const WindowSolveOutcome outcome = solver.solve(w);
  CHECK(outcome.culled_factors == outlier_factors);
  CHECK(outcome.lidar_factors == static_cast<int>(constraints.size()) - outlier_factors);
  CHECK(positionError(w.newest(), fx.truth(4)) < 1e-6);
}

// A solve that moves the newest pose more than failure.max_position_correction
// is rejected: every block gets back exactly its value before the solve, the
// LiDAR factors are dropped and the calibration is held.
TEST_CASE("a rejected solve restores the window and reports why", "[core][window]") {
  EstimatorOptions o = fixtureOptions(MeasurementModel::kFfLins);
  o.failure.max_position_correction = 0.01;  // m; the solve will move the newest pose by 5 cm
  test::WindowFixture fx(o);
  fx.addKeyframes(4);
  fx.addKeyframe(4, test::perturbed(fx.truth(4), Eigen::Vector3d(0.05, 0.0, 0.0), Eigen::Vector3d::Zero()));
  SlidingWindow& w = fx.window();
  const WindowSnapshot before = w.snapshot();
  WindowSolver solver(fx.options());
  const WindowSolveOutcome outcome = solver.solve(w);
  CHECK(outcome.rejected);
  for (const EstimatorEvent& e : outcome.events) UNSCOPED_INFO(toString(e.kind) << ": " << e.message);
  REQUIRE(outcome.events.size() == 1);
  CHECK(outcome.events[0].kind == EventKind::kSolveRejected);
  CHECK_THAT(outcome.events[0].message, Catch::Matchers::Contains("newest position moved"));
  CHECK(w.snapshot().values == before.values);
  CHECK(w.numLidarFactors() == 0);
  CHECK(w.extrinsic()->isFixed());
  CHECK(w.timeDelay()->isFixed());
  CHECK_FALSE(w.calibration(0.0).extrinsic_free);
}

// A block that waits is fixed (the default), or with marginalize_waiting a
// variable held by the solve; a block not estimated at all is always fixed.
TEST_CASE("calibration gating holds until the window is full and t_d below the speed threshold", "[core][window]") {
  EstimatorOptions o = fixtureOptions(MeasurementModel::kFfLins);
  o.window_size = 4;
  o.calibration.estimate_extrinsic = true;
  o.calibration.estimate_time_delay = true;
  o.calibration.min_information_ratio = 0.0;  // the observability test off: only the gating holds
  for (const bool as_variable : {false, true}) {
    o.calibration.marginalize_waiting = as_variable;
    INFO("marginalize_waiting " << as_variable);
    DYNAMIC_SECTION("held before the window is full, free once it is, held without LiDAR factors, marginalize_waiting " << as_variable) {
      test::WindowFixture fx(o);  // 1.2 m/s >= td_min_speed (1 m/s)
      fx.addKeyframes(4);
      SlidingWindow& w = fx.window();
      const WindowSolveOutcome waiting = WindowSolver(fx.options()).solve(w);
      CHECK(w.numLidarFactors() > 0);
      CHECK(w.extrinsic()->isFixed() == !as_variable);
      CHECK(w.timeDelay()->isFixed() == !as_variable);
      CHECK_FALSE(w.calibration(0.0).extrinsic_free);
      CHECK_FALSE(w.calibration(0.0).time_delay_free);
      CHECK(waiting.held_calibration_directions == (as_variable ? 7 : 0));
      fx.addKeyframe(4, fx.truth(4));
      REQUIRE(w.isOverfull());
      const WindowSolveOutcome full = WindowSolver(fx.options()).solve(w);
      CHECK_FALSE(w.extrinsic()->isFixed());
      CHECK_FALSE(w.timeDelay()->isFixed());
      CHECK(w.calibration(0.0).extrinsic_free);
      CHECK(w.calibration(0.0).time_delay_free);
      CHECK(full.held_calibration_directions == 0);
      w.clearLidarFactors();
      w.updateCalibrationGating();
      CHECK_FALSE(w.calibration(0.0).extrinsic_free);
      CHECK_FALSE(w.calibration(0.0).time_delay_free);
      CHECK(w.holdUnobservedCalibration() == (as_variable ? 7 : 0));
    }
    DYNAMIC_SECTION("t_d held while the newest keyframe is slower than td_min_speed, marginalize_waiting " << as_variable) {
      test::WindowFixture fx(o, Eigen::Vector3d(0.8, 0.0, 0.0));
      fx.addKeyframes(5);
      const WindowSolveOutcome outcome = WindowSolver(fx.options()).solve(fx.window());
      CHECK(fx.window().calibration(0.0).extrinsic_free);
      CHECK_FALSE(fx.window().calibration(0.0).time_delay_free);
      CHECK(fx.window().timeDelay()->isFixed() == !as_variable);
      CHECK(outcome.held_calibration_directions == (as_variable ? 1 : 0));
    }
    DYNAMIC_SECTION("never free when not estimated; free at once without hold_until_window_full, marginalize_waiting " << as_variable) {
      EstimatorOptions held = o;
      held.calibration.estimate_extrinsic = false;
      test::WindowFixture a(held);
      a.addKeyframes(5);
      WindowSolver(a.options()).solve(a.window());
      CHECK(a.window().extrinsic()->isFixed());
      CHECK(a.window().calibration(0.0).time_delay_free);
      EstimatorOptions eager = o;
      eager.calibration.hold_until_window_full = false;
      test::WindowFixture b(eager);
      b.addKeyframes(2);
      WindowSolver(b.options()).solve(b.window());
      CHECK(b.window().calibration(0.0).extrinsic_free);
      CHECK(b.window().calibration(0.0).time_delay_free);
    }
  }
}

// With marginalize_waiting, a t_d that waits enters the marginalization
// prior as a variable, held by the solve: the prior keeps what the
// marginalized factors say about it jointly with the states. Fixed, it is a
// constant of the prior.
TEST_CASE("a waiting time delay is a variable of the marginalization prior with marginalize_waiting", "[core][window]") {
  EstimatorOptions o = fixtureOptions(MeasurementModel::kFfLins);
  o.window_size = 4;
  o.calibration.estimate_extrinsic = true;
  o.calibration.estimate_time_delay = true;
  for (const bool as_variable : {false, true}) {
    o.calibration.marginalize_waiting = as_variable;
    INFO("marginalize_waiting " << as_variable);
    test::WindowFixture fx(o, Eigen::Vector3d(0.8, 0.0, 0.0));  // t_d waits: below td_min_speed
    fx.addKeyframes(5);
    SlidingWindow& w = fx.window();
    const double t_d_before = w.timeDelayValue();
    WindowSolver(fx.options()).solve(w);
    REQUIRE_FALSE(w.calibration(0.0).time_delay_free);
    CHECK(std::abs(w.timeDelayValue() - t_d_before) < 1e-9);  // held by the solve
    w.marginalizeOldest();
    bool prior_has_time_delay = false;
    for (const FactorEntry& f : w.problem().factors()) {
      if (f.factor->typeName() != "marginalization_prior") continue;
      for (const ParameterBlock* b : f.blocks) prior_has_time_delay |= b == w.timeDelay();
    }
    CHECK(prior_has_time_delay == as_variable);
  }
}

// At constant velocity without rotation nothing of the calibration is
// observable from frame-to-frame LiDAR factors and the IMU: a lever arm
// moves every LiDAR pose alike (the gauge), an extrinsic rotation or a t_d
// trades against the velocity. The gate holds all seven directions there;
// the first keyframe's pose prior would pass for evidence of the lever arm
// if it counted.
TEST_CASE("the observability gate holds the calibration where the motion does not observe it", "[core][window]") {
  EstimatorOptions o = fixtureOptions(MeasurementModel::kBaLins, BaFormulation::kPlaneLandmarks);
  o.window_size = 4;
  o.calibration.estimate_extrinsic = true;
  o.calibration.estimate_time_delay = true;
  for (const double ratio : {1.0, 0.0}) {
    o.calibration.min_information_ratio = ratio;
    test::WindowFixture fx(o);
    fx.addKeyframes(5);
    SlidingWindow& w = fx.window();
    const Eigen::VectorXd extrinsic_before = w.extrinsic()->vector();
    const WindowSolveOutcome outcome = WindowSolver(fx.options()).solve(w);
    INFO("min_information_ratio " << ratio);
    REQUIRE_FALSE(w.extrinsic()->isFixed());
    REQUIRE_FALSE(w.timeDelay()->isFixed());
    CHECK(outcome.held_calibration_directions == (ratio > 0.0 ? 7 : 0));
    if (ratio > 0.0) {
      CHECK((w.extrinsic()->vector() - extrinsic_before).norm() < 1e-9);
      CHECK(std::abs(w.timeDelayValue()) < 1e-9);
    }
  }
}

// t_d is unobservable here (the keyframes' motion is a constant velocity
// along x and every face is seen alike by all), so it stays at its start
// value; beyond the threshold it is reset to 0 and reported.
TEST_CASE("t_d beyond its threshold is reset to 0 and reported", "[core][window]") {
  for (const double threshold : {0.01, 0.1}) {
    EstimatorOptions o = fixtureOptions(MeasurementModel::kFfLins);
    o.calibration.time_delay = 0.05;
    o.calibration.td_reset_threshold = threshold;
    test::WindowFixture fx(o);
    fx.addKeyframes(3);
    const WindowSolveOutcome outcome = WindowSolver(fx.options()).solve(fx.window());
    const bool reset = threshold < 0.05;
    INFO("threshold " << threshold);
    CHECK(fx.window().timeDelayValue() == (reset ? 0.0 : 0.05));
    REQUIRE(outcome.events.size() == (reset ? 1u : 0u));
    if (reset) CHECK(outcome.events[0].kind == EventKind::kTimeDelayReset);
  }
}

// Marginalization is the Schur complement of the Hessian at the current
// values, so the newest keyframe's marginal covariance must not change
// (exactly, up to rounding of a system with condition ~1e8: 1e-6
// relative). The calibration is held, so no random walk enters.
TEST_CASE("marginalizing the oldest keyframe leaves the newest marginals unchanged", "[core][window]") {
  for (const bool fej : {false, true}) {
    INFO("first-estimate Jacobians " << fej);
    EstimatorOptions o = fixtureOptions(MeasurementModel::kFfLins);
    o.window_size = 4;
    o.optimization.first_estimate_jacobians = fej;
    test::WindowFixture fx(o);
    fx.addKeyframes(4);
    fx.addKeyframe(4, test::perturbed(fx.truth(4), Eigen::Vector3d(0.02, 0.01, 0.0), Eigen::Vector3d::Zero()));
    SlidingWindow& w = fx.window();
    WindowSolver(fx.options()).solve(w);
    const Eigen::MatrixXd before = newestCovariance(w);
    const int oldest = w.keyframes().front().id;
    const KeyframeEstimate out = w.marginalizeOldest();
    CHECK(out.id == oldest);
    CHECK(w.size() == 4);
    const Eigen::MatrixXd after = newestCovariance(w);
    CHECK((after - before).norm() <= 1e-6 * before.norm());
    // The FEJ policy: linearization points only with FEJ, on the prior's
    // blocks: the next keyframe (preintegration factor) and the newest (the
    // star of LiDAR factors reached the oldest keyframe).
    const int newest = w.newest().id;
    for (const WindowKeyframe& k : w.keyframes()) {
      INFO("keyframe " << k.id);
      CHECK(k.pose->hasLinearizationPoint() == (fej && (k.id == oldest + 1 || k.id == newest)));
    }
  }
}

}  // namespace balins
