// Both plane formulations in a Problem, solved by LM: a window of keyframes
// seeing many planes (one point per keyframe and plane, 2 cm noise), the
// first pose fixed (gauge), extrinsic and t_d fixed.
//  - plane landmarks (formulation b): the same minimum with the planes
//    eliminated (Schur) and not eliminated;
//  - the thickness cost (formulation a): the same minimum with and without
//    its second-order term (it changes H, not the cost), and its iteration
//    counts printed by the [.figures] case;
//  - marginalizing a keyframe with the planes it sees (the wiring the
//    estimator needs): cost printed by the [.figures] case.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <random>

#include "lidar/plane_landmark_factor.h"
#include "lidar/plane_manifold.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/same_plane_association.h"
#include "lidar_test_helpers.h"
#include "plane_cluster_scene.h"
#include "solver/levenberg_marquardt.h"
#include "solver/marginalization.h"
#include "solver/normal_equations.h"

using namespace balins;
using namespace balins::test;

namespace {

constexpr double kWindowNoise = 0.02;  // m, along each plane's normal

struct Window {
  std::vector<std::vector<double>> truth, initial;  // poses [p, q]
  std::vector<KeyframeMotion> motions;
  std::vector<double> extrinsic;
  double t_d = 0.01;
  std::vector<SamePlaneMeasurement> measurements;  // one point per keyframe, keyframe id = index
};

// K keyframes along a 3 m path, P planes 4-12 m away in random directions,
// each seen by every keyframe at a random spot within +-2 m of its centre.
Window makeWindow(unsigned seed, int K, int P) {
  std::mt19937 rng(seed);
  Window w;
  w.extrinsic = poseValue(randomVector(rng, 0.1), randomRotation(rng));
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector3d p(0.6 * k, 0.2 * std::sin(k), 0.05 * k);
    const Eigen::Quaterniond q = quatExp(Eigen::Vector3d(0.02 * k, -0.01 * k, 0.1 * k));
    w.truth.push_back(poseValue(p, q));
    const bool gauge = k == 0;
    w.initial.push_back(poseValue(p + (gauge ? Eigen::Vector3d::Zero() : randomVector(rng, 0.05)),
                                  q * quatExp(gauge ? Eigen::Vector3d::Zero() : randomVector(rng, 0.01))));
    KeyframeMotion m;
    m.v_w = randomVector(rng, 1.0);
    m.omega_b = randomVector(rng, 0.2);
    m.t_d_ref = 0.0;
    w.motions.push_back(m);
  }
  std::normal_distribution<double> off(0.0, kWindowNoise);
  std::uniform_real_distribution<double> along(-2.0, 2.0), range(4.0, 12.0);
  for (int j = 0; j < P; ++j) {
    const Eigen::Vector3d dir = randomVector(rng, 1.0).normalized();
    const Eigen::Vector3d centre = range(rng) * dir;
    const Eigen::Vector3d n = (dir + 0.4 * randomVector(rng, 1.0)).normalized();
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    SamePlaneMeasurement m;
    m.query = j;
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d p_w = centre + along(rng) * t1 + along(rng) * t2 + off(rng) * n;
      m.points.push_back({k, pointInLidar(w.truth[k].data(), w.extrinsic.data(), w.t_d, w.motions[k], p_w), 0.0});
    }
    w.measurements.push_back(m);
  }
  return w;
}

enum class Formulation { kThickness, kThicknessSecondOrder, kPlaneLandmarks };

struct WindowProblem {
  Problem problem;
  std::vector<ParameterBlock*> poses, planes;
  ParameterBlock* extrinsic = nullptr;
  ParameterBlock* t_d = nullptr;
};

// The wiring the estimator needs, in its simplest form.
void build(const Window& w, Formulation formulation, bool eliminate_planes, WindowProblem* out) {
  Problem& problem = out->problem;
  for (std::size_t k = 0; k < w.initial.size(); ++k) {
    const double* v = w.initial[k].data();
    out->poses.push_back(problem.addParameterBlock(
        ParameterBlock::pose(posePosition(v), Eigen::Quaterniond(poseRotation(v)), "pose" + std::to_string(k))));
  }
  out->poses[0]->setFixed(true);
  out->extrinsic = problem.addParameterBlock(ParameterBlock::pose(
      posePosition(w.extrinsic.data()), Eigen::Quaterniond(poseRotation(w.extrinsic.data())), "extrinsic"));
  out->extrinsic->setFixed(true);
  out->t_d = problem.addParameterBlock(ParameterBlock::scalar(w.t_d, "t_d"));
  out->t_d->setFixed(true);
  for (const SamePlaneMeasurement& m : w.measurements) {
    std::vector<const double*> pose_values;
    std::vector<ParameterBlock*> pose_blocks;
    for (const SamePlanePoint& p : m.points) {
      pose_values.push_back(out->poses[p.keyframe]->values());
      pose_blocks.push_back(out->poses[p.keyframe]);
    }
    if (formulation == Formulation::kPlaneLandmarks) {
      const PlaneLandmarkCluster c =
          buildPlaneLandmark(m, w.motions, pose_values, out->extrinsic->values(), w.t_d, kWindowNoise);
      REQUIRE(c.ok());
      ParameterBlock* plane = problem.addParameterBlock(makePlaneBlock(c.blockValue(), "plane" + std::to_string(m.query)));
      plane->setEliminated(eliminate_planes);
      out->planes.push_back(plane);
      for (std::size_t i = 0; i < c.factors.size(); ++i)
        problem.addFactor(c.factors[i], {pose_blocks[i], out->extrinsic, out->t_d, plane});
    } else {
      PlanePointBaOptions options;
      options.fit = PlaneFitMethod::kTotalLeastSquares;
      options.second_order_curvature = formulation == Formulation::kThicknessSecondOrder;
      SamePlaneMeasurement whitened = m;
      whitened.sigma_gamma = std::sqrt(covarianceFromSigmaEps(kWindowNoise));  // eq. (7)
      pose_blocks.push_back(out->extrinsic);
      pose_blocks.push_back(out->t_d);
      problem.addFactor(makePlanePointBaFactor(whitened, w.motions, options), pose_blocks);
    }
  }
}

SolverOptions tightOptions() {
  SolverOptions o;
  o.max_iterations = 200;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  return o;
}

double largestPositionDifference(const WindowProblem& a, const WindowProblem& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.poses.size(); ++k)
    worst = std::max(worst, (posePosition(a.poses[k]->values()) - posePosition(b.poses[k]->values())).norm());
  return worst;
}

// e^T H e over the free poses' tangent errors e = x [-] x_true at the
// solution, H the Gauss-Newton Hessian with the planes eliminated: ~chi-square
// with 6 x (free poses) dof when H is the inverse covariance of the estimate.
double normalizedPoseError(WindowProblem& wp, const Window& w) {
  std::vector<const FactorEntry*> factors;
  for (const FactorEntry& f : wp.problem.factors()) factors.push_back(&f);
  std::vector<ParameterBlock*> variables;
  for (const auto& b : wp.problem.parameterBlocks())
    if (!b->isFixed()) variables.push_back(b.get());
  NormalEquations eq;
  eq.build(factors, variables, false, true);
  REQUIRE(eq.linearize());
  const Eigen::MatrixXd H = eq.denseHessian();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(H.rows());
  std::vector<int> pose_rows;
  for (std::size_t i = 0; i < eq.orderedBlocks().size(); ++i) {
    const ParameterBlock* b = eq.orderedBlocks()[i];
    for (std::size_t k = 0; k < wp.poses.size(); ++k) {
      if (b != wp.poses[k]) continue;
      poseManifold()->minus(b->values(), w.truth[k].data(), e.data() + eq.blockOffsets()[i]);
      for (int r = 0; r < 6; ++r) pose_rows.push_back(eq.blockOffsets()[i] + r);
    }
  }
  // Marginal information of the poses: invert H, keep the pose block, invert back.
  const Eigen::MatrixXd cov = H.inverse();
  Eigen::MatrixXd cov_poses(pose_rows.size(), pose_rows.size());
  Eigen::VectorXd e_poses(pose_rows.size());
  for (std::size_t a = 0; a < pose_rows.size(); ++a) {
    e_poses[a] = e[pose_rows[a]];
    for (std::size_t b = 0; b < pose_rows.size(); ++b) cov_poses(a, b) = cov(pose_rows[a], pose_rows[b]);
  }
  return e_poses.dot(cov_poses.ldlt().solve(e_poses));
}

double largestPositionError(const WindowProblem& a, const Window& w) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.poses.size(); ++k)
    worst = std::max(worst, (posePosition(a.poses[k]->values()) - posePosition(w.truth[k].data())).norm());
  return worst;
}

}  // namespace

// Same minimum: both runs stop on tolerances at 1e-14 in cost, where the
// positions agree to ~sqrt(1e-14) x (cost scale / curvature) ~ 1e-7 m;
// 1e-6 m. Accuracy: the pose errors against the truth, normalized by the
// estimate's covariance (the inverse Gauss-Newton Hessian), are chi-square
// with 30 dof: mean 30, sd 7.7; 30 + 6 sd = 76 fails a wrong sigma or a
// biased estimate.
TEST_CASE("plane landmarks in LM: eliminated and not eliminated give the same minimum", "[lidar][formulations]") {
  const Window w = makeWindow(101, 6, 20);
  WindowProblem schur, full;
  build(w, Formulation::kPlaneLandmarks, true, &schur);
  build(w, Formulation::kPlaneLandmarks, false, &full);
  const SolverSummary s1 = solve(schur.problem, tightOptions());
  const SolverSummary s2 = solve(full.problem, tightOptions());
  INFO(s1.briefReport() << "\n" << s2.briefReport());
  REQUIRE(s1.converged());
  REQUIRE(s2.converged());
  CHECK(s1.num_eliminated_blocks == 20);
  CHECK(s2.num_eliminated_blocks == 0);
  CHECK(s1.final_cost == Approx(s2.final_cost).epsilon(1e-9));
  CHECK(largestPositionDifference(schur, full) < 1e-6);
  const double chi2 = normalizedPoseError(full, w);
  INFO("normalized pose error " << chi2 << ", largest position error " << largestPositionError(schur, w) << " m");
  CHECK(chi2 < 76.0);
  // At the minimum, sum r^2 = sum_planes N Gamma / sigma^2 ~ chi-square with
  // 120 residuals - 30 pose - 60 plane unknowns = 30 dof: the cost 1/2 chi2
  // has mean 15 and standard deviation 3.9; [5, 35] is -2.6 to +5 of them.
  CHECK(s1.final_cost > 5.0);
  CHECK(s1.final_cost < 35.0);
}

TEST_CASE("thickness cost in LM: the second-order term changes the steps, not the minimum", "[lidar][formulations]") {
  const Window w = makeWindow(102, 6, 20);
  WindowProblem gauss_newton, second_order;
  build(w, Formulation::kThickness, false, &gauss_newton);
  build(w, Formulation::kThicknessSecondOrder, false, &second_order);
  const SolverSummary s1 = solve(gauss_newton.problem, tightOptions());
  const SolverSummary s2 = solve(second_order.problem, tightOptions());
  INFO(s1.briefReport() << "\n" << s2.briefReport());
  REQUIRE(s2.converged());
  CHECK(s2.final_cost <= s1.final_cost * (1.0 + 1e-9));
  if (s1.converged()) {
    CHECK(s1.final_cost == Approx(s2.final_cost).epsilon(1e-6));
    CHECK(largestPositionDifference(gauss_newton, second_order) < 1e-4);
  }
}

TEST_CASE("figures: LM iterations per formulation, and marginalizing a keyframe with its planes", "[.figures]") {
  std::printf("LM to tight tolerances, 6 keyframes (first fixed), 2 cm noise, initial errors 5 cm / 0.6 deg:\n");
  for (int P : {20, 100}) {
    for (unsigned seed : {201u, 202u, 203u}) {
      const Window w = makeWindow(seed, 6, P);
      const char* names[] = {"thickness, Gauss-Newton", "thickness, second order", "plane landmarks (Schur)"};
      int f = 0;
      for (Formulation formulation :
           {Formulation::kThickness, Formulation::kThicknessSecondOrder, Formulation::kPlaneLandmarks}) {
        WindowProblem wp;
        build(w, formulation, true, &wp);
        const SolverSummary s = solve(wp.problem, tightOptions());
        std::printf("  P = %3d seed %u %-26s %3d iterations (%3d accepted), %-10s cost %.6g, "
                    "max position error %.1f mm, %.1f ms\n",
                    P, seed, names[f++], s.iterations, s.accepted_steps,
                    s.converged() ? "converged" : "NOT conv.", s.final_cost, 1e3 * largestPositionError(wp, w),
                    1e3 * s.time_total_s);
      }
    }
  }
  std::printf("marginalizing keyframe 1 with every plane it sees (6 keyframes):\n");
  for (int P : {20, 100, 300}) {
    const Window w = makeWindow(210, 6, P);
    WindowProblem wp;
    build(w, Formulation::kPlaneLandmarks, true, &wp);
    std::vector<ParameterBlock*> drop = {wp.poses[1]};
    drop.insert(drop.end(), wp.planes.begin(), wp.planes.end());
    const auto t0 = std::chrono::steady_clock::now();
    const MarginalizationResult r = marginalize(wp.problem, drop);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  P = %3d planes: %d factors marginalized, prior rank %d over %zu blocks, %.1f ms\n", P,
                r.num_marginalized_factors, r.rank, r.kept_blocks.size(), ms);
  }
}
