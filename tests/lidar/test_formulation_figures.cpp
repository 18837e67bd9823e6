// Figures for the plane formulations, printed, not asserted (hidden test
// cases: run `test_lidar "[.figures]"` on a Release build):
//   - evaluation cost with Jacobians: one plane-landmark factor (per point)
//     against one paper thickness factor over N = 8 keyframes, and the
//     thickness factor with its second-order term;
//   - the bias of the neighbourhood sigma on random 5-point patches (TLS
//     and algebraic fits) at three incidences, and the point sigma that the
//     association's culling bound implies (eq. 14 inverted by eq. 7).
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "lidar/plane_landmark_factor.h"
#include "lidar/plane_manifold.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/same_plane_association.h"
#include "lidar_test_helpers.h"
#include "plane_cluster_scene.h"

using namespace balins;
using namespace balins::test;

namespace {

// Median over 7 repetitions of the mean time of `evaluations` calls, ns.
template <typename Fn>
double nanosecondsPerCall(Fn&& fn, int evaluations) {
  std::vector<double> runs;
  for (int rep = 0; rep < 7; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < evaluations; ++k) fn();
    runs.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                   evaluations);
  }
  std::sort(runs.begin(), runs.end());
  return runs[3];
}

}  // namespace

TEST_CASE("figures: evaluation cost per factor, N = 8", "[.figures]") {
  std::mt19937 rng(91);
  const int N = 8;
  const Scene s = makeScene(rng, N, 0.02, N - 1);
  const std::vector<const double*> values = s.values();
  std::vector<double> jac(6 * (N + 1) + 1);
  std::vector<double*> jp;
  for (int b = 0; b <= N; ++b) jp.push_back(jac.data() + 6 * b);
  jp.push_back(jac.data() + 6 * (N + 1));
  double r = 0.0;
  volatile double sink = 0.0;
  PlanePointBaOptions tls;
  tls.fit = PlaneFitMethod::kTotalLeastSquares;
  PlanePointBaOptions second = tls;
  second.second_order_curvature = true;
  const PlanePointBaFactor paper(s.points_r, s.motions, s.newest, 1e-3);
  const PlanePointBaFactor paper_tls(s.points_r, s.motions, s.newest, 1e-3, tls);
  const PlanePointBaFactor paper_second(s.points_r, s.motions, s.newest, 1e-3, second);
  const int T = paper_second.tangentDimension();
  std::vector<double> C(T * T);

  const std::vector<Eigen::Vector3d> pw = s.worldPoints();
  const PlaneFitResult fit = fitPlane(pw.data(), N, PlaneFitMethod::kTotalLeastSquares);
  Eigen::Vector4d plane;
  setPlaneValues(fit.plane, plane.data());
  const PlaneLandmarkFactor landmark(s.points_r[3], s.motions[3], 0.02, Eigen::Vector3d::Zero());
  const double* lv[4] = {values[3], values[N], values[N + 1], plane.data()};
  double lj[6 + 6 + 1 + 3];
  double* ljp[4] = {lj, lj + 6, lj + 12, lj + 13};

  const int E = 20000;
  const double t_paper = nanosecondsPerCall([&] { paper.evaluate(values.data(), &r, jp.data()); sink = r; }, E);
  const double t_tls = nanosecondsPerCall([&] { paper_tls.evaluate(values.data(), &r, jp.data()); sink = r; }, E);
  const double t_second = nanosecondsPerCall(
      [&] { paper_second.evaluateWithCurvature(values.data(), &r, jp.data(), C.data()); sink = r; }, E / 10);
  const double t_landmark = nanosecondsPerCall([&] { landmark.evaluate(lv, &r, ljp); sink = r; }, 10 * E);
  std::printf("ns per evaluation with Jacobians (median of 7):\n");
  std::printf("  paper thickness factor, N = 8, algebraic fit:   %8.0f\n", t_paper);
  std::printf("  paper thickness factor, N = 8, TLS fit:         %8.0f\n", t_tls);
  std::printf("  TLS + second-order term (55 x 55 curvature):    %8.0f\n", t_second);
  std::printf("  plane-landmark point factor (one of N = 8):     %8.0f  (x 8 = %.0f per cluster)\n", t_landmark,
              8 * t_landmark);
  (void)sink;
}

TEST_CASE("figures: neighbourhood sigma bias on random 5-point patches", "[.figures]") {
  const int K = 5, T = 20000;
  const double sigma = 0.02;
  std::mt19937 rng(92);
  std::printf("random 5-point patches, sigma 2 cm, range 10 m: E[Gamma] / ((K-3)/K sigma^2)\n");
  for (double side : {0.6, 1.0}) {
    for (double incidence_deg : {0.0, 45.0, 75.0}) {
      const double a = incidence_deg * M_PI / 180.0;
      const Eigen::Vector3d view(std::sin(a), 0.0, std::cos(a));
      std::uniform_real_distribution<double> along(-0.5 * side, 0.5 * side);
      std::normal_distribution<double> off(0.0, sigma);
      double sum_tls = 0.0, sum_alg = 0.0, sum_alg_sq = 0.0;
      int used = 0;
      for (int t = 0; t < T; ++t) {
        std::vector<Eigen::Vector3d> p;
        for (int k = 0; k < K; ++k) p.push_back(Eigen::Vector3d(along(rng), along(rng), off(rng)) + 10.0 * view);
        const PlaneFitResult tls = fitPlane(p.data(), K, PlaneFitMethod::kTotalLeastSquares);
        const PlaneFitResult alg = fitPlane(p.data(), K, PlaneFitMethod::kAlgebraic);
        if (!tls.ok() || !alg.ok()) continue;
        sum_tls += tls.thickness;
        sum_alg += alg.thickness;
        sum_alg_sq += alg.thickness * alg.thickness;
        ++used;
      }
      const double expected = (K - 3.0) / K * sigma * sigma;
      // What the association's culling uses: eq. (14) Sigma = mean Gamma_i^2,
      // inverted by eq. (7), sigma_eps^w = (Sigma / 2)^(1/4), over the same patches.
      const double eq7_sigma = sigmaEpsFromCovariance(sum_alg_sq / used);
      std::printf("  side %.1f m, incidence %2.0f deg: TLS %.3f, algebraic %.3f (%d patches); "
                  "eq. (14)+(7) sigma_eps^w / sigma %.3f\n",
                  side, incidence_deg, sum_tls / used / expected, sum_alg / used / expected, used, eq7_sigma / sigma);
    }
  }
}
