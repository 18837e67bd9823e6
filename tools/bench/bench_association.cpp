// Benchmark of one keyframe's LiDAR association (paper IV.B-IV.E) on one
// core: ~2,000 query points of the newest keyframe against 10 keyframe maps
// of ~30,000 voxel-filtered points each. Prints the time per stage (median of
// repetitions) and, as the in-run baseline, the same 5-NN searches done with
// nanoflann's stock search (findNeighbors with an unbounded KNNResultSet) on
// a nanoflann tree of the same points and leaf size.
//
//   balins build:  cmake --build <build> --target bench_association
//   run:           <build>/tools/bench/bench_association [repetitions]
//
// Scene: the inside of a 120 x 80 x 20 m hall seen by a Livox-like LiDAR
// (+-35 deg cone), keyframes 1 m apart; each map is 5 frames of 24,000 points
// (the frames since the keyframe), 1 cm range noise.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <time.h>

#include <nanoflann.hpp>

#include "lidar/f2f_association.h"
#include "lidar/keyframe_map.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/pose_provider.h"
#include "lidar/same_plane_association.h"
#include "solver/manifold.h"

using namespace balins;

namespace {

using Clock = std::chrono::steady_clock;

// CPU time of this thread (ms): the machine is shared, so wall time would
// measure the other processes too; thread CPU time is what one core spends.
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

// Clock indicator: a chain of dependent integer adds runs at one add per
// cycle, so adds per ns approximate the core clock in GHz. A virtual
// machine's clock can change by a factor of 1.5 within seconds
// (docs/measurements.md), so the times are printed next to it.
double clockIndicatorGHz() {
  std::uint64_t x = 0;
  const long n = 100000000;
  const double c0 = threadCpuMs();
  for (long i = 0; i < n; ++i) {
    x += 1;
    asm volatile("" : "+r"(x));  // keeps the chain: the compiler cannot fold the adds
  }
  return static_cast<double>(n) / ((threadCpuMs() - c0) * 1e6);
}

// Median over repetitions of the thread CPU time; the median wall time of
// the same runs is added to *wall_ms_sum (printed as a load indicator).
double wall_ms_sum = 0.0, cpu_ms_sum = 0.0, last_wall_ms = 0.0;
double medianMs(int repetitions, const std::function<void()>& work) {
  std::vector<double> cpu, wall;
  for (int r = 0; r < repetitions; ++r) {
    const auto t0 = Clock::now();
    const double c0 = threadCpuMs();
    work();
    cpu.push_back(threadCpuMs() - c0);
    wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(wall.begin(), wall.end());
  last_wall_ms = wall[wall.size() / 2];
  wall_ms_sum += last_wall_ms;
  cpu_ms_sum += cpu[cpu.size() / 2];
  return cpu[cpu.size() / 2];
}

struct Hall {
  Eigen::Vector3d lo{-40.0, -40.0, -2.0}, hi{80.0, 40.0, 18.0};
  Eigen::Vector3d cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 1e-12) t = std::min(t, (hi[a] - o[a]) / d[a]);
      if (d[a] < -1e-12) t = std::min(t, (lo[a] - o[a]) / d[a]);
    }
    return o + t * d;
  }
};

std::vector<Eigen::Vector3d> scan(const Hall& hall, const Eigen::Isometry3d& T_w_r, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.7, 0.7);  // tan(35 deg)
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(count);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(1.0, u(rng), u(rng)).normalized();
    const Eigen::Vector3d p_r = T_w_r.inverse() * hall.cast(T_w_r.translation(), T_w_r.linear() * dir);
    pts.push_back(p_r + noise(rng) * dir);
  }
  return pts;
}

Eigen::Isometry3d keyframePose(int k) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.03 * k, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()));
  return makeIsometry(q, Eigen::Vector3d(1.0 * k, 0.2 * std::sin(k), 1.0));
}

struct StockAdaptor {
  const std::vector<Eigen::Vector3d>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using StockTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, StockAdaptor>,
                                                      StockAdaptor, 3, std::uint32_t>;

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  const double clock_before_ghz = clockIndicatorGHz();
  const int num_maps = 10, frames_per_map = 5, points_per_frame = 24000;
  std::mt19937 rng(1);
  const Hall hall;

  // ---- maps (accumulated frames in the keyframe's LiDAR frame) ------------------
  std::vector<KeyframeMap> maps(num_maps);
  std::vector<Eigen::Isometry3d> T_w_r;
  std::vector<std::vector<Eigen::Vector3d>> raw(num_maps);
  for (int k = 0; k <= num_maps; ++k) T_w_r.push_back(keyframePose(k));
  for (int k = 0; k < num_maps; ++k) {
    for (int f = 0; f < frames_per_map; ++f) {
      // Frame f of keyframe k is 0.2 m further along; moved into k's frame.
      const Eigen::Isometry3d T_w_rf =
          T_w_r[k] * makeIsometry(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2 * f, 0, 0));
      const auto pts = scan(hall, T_w_rf, points_per_frame, rng);
      const Eigen::Isometry3d T_rk_rf = T_w_r[k].inverse() * T_w_rf;
      for (const auto& p : pts) raw[k].push_back(T_rk_rf * p);
    }
  }
  const double build_ms = medianMs(std::max(1, repetitions / 5), [&] {
    for (int k = 0; k < num_maps; ++k) {
      maps[k] = KeyframeMap();
      maps[k].addPoints(raw[k], Eigen::Isometry3d::Identity());
      maps[k].build();
    }
  });
  std::size_t map_points = 0;
  for (const auto& m : maps) map_points += m.points().size();

  // ---- the newest keyframe's frame and its query points --------------------------
  LidarFrame newest;
  for (const auto& p : scan(hall, T_w_r.back(), points_per_frame, rng)) {
    LidarPoint lp;
    lp.p = p;
    newest.points.push_back(lp);
  }
  std::vector<Eigen::Vector3d> query;
  const double query_ms = medianMs(repetitions, [&] { query = selectQueryPoints(newest); });
  const double query_wall_ms = last_wall_ms;

  std::vector<F2FKeyframe> keyframes;
  for (int k = 0; k < num_maps; ++k) keyframes.push_back({k, &maps[k], T_w_r[k]});
  const int newest_id = num_maps;

  // ---- stages -------------------------------------------------------------------
  F2FResult f2f;
  const double f2f_ms = medianMs(repetitions, [&] { f2f = associateFrameToFrame(query, T_w_r.back(), keyframes); });
  const double f2f_wall_ms = last_wall_ms;

  // The same on 2 threads (keyframes split): wall time, meaningful only on an idle machine.
  ThreadPool pool(2);
  F2FAssociationOptions two_threads;
  two_threads.pool = &pool;
  const double wall_before = wall_ms_sum;
  medianMs(repetitions, [&] { associateFrameToFrame(query, T_w_r.back(), keyframes, two_threads); });
  const double f2f_two_threads_wall_ms = wall_ms_sum - wall_before;

  // Of which: the bounded 5-NN searches alone (projection included).
  std::size_t found_total = 0;
  const double knn_ms = medianMs(repetitions, [&] {
    found_total = 0;
    std::uint32_t idx[5];
    double d2[5];
    for (int k = 0; k < num_maps; ++k) {
      const Eigen::Isometry3d T = T_w_r[k].inverse() * T_w_r.back();
      for (const auto& q : query) found_total += maps[k].nearest(T * q, 5, std::sqrt(5.0), idx, d2);
    }
  });
  const double knn_wall_ms = last_wall_ms;
  // Baseline: stock nanoflann KNNResultSet (search radius starts at infinity).
  std::vector<StockAdaptor> adaptors;
  for (int k = 0; k < num_maps; ++k) adaptors.push_back({&maps[k].points()});
  const auto leaf_size = static_cast<std::size_t>(KeyframeMapOptions{}.kd_leaf_size);
  std::vector<std::unique_ptr<StockTree>> stock;
  for (int k = 0; k < num_maps; ++k) {
    stock.push_back(std::make_unique<StockTree>(3, adaptors[k], nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size)));
  }
  std::size_t stock_within = 0;
  const double stock_ms = medianMs(repetitions, [&] {
    stock_within = 0;
    std::uint32_t idx[5];
    double d2[5];
    for (int k = 0; k < num_maps; ++k) {
      const Eigen::Isometry3d T = T_w_r[k].inverse() * T_w_r.back();
      for (const auto& q : query) {
        const Eigen::Vector3d p = T * q;
        nanoflann::KNNResultSet<double, std::uint32_t> result(5);
        result.init(idx, d2);
        stock[k]->findNeighbors(result, p.data(), nanoflann::SearchParams());
        for (int j = 0; j < 5; ++j) stock_within += d2[j] < 5.0;
      }
    }
  });

  std::vector<SamePlaneMeasurement> measurements;
  SamePlaneStats sp_stats;
  const double same_plane_ms = medianMs(repetitions, [&] {
    sp_stats = SamePlaneStats{};
    measurements = associateSamePlanePoints(f2f, query, newest_id, T_w_r.back(), keyframes, {}, SamePlaneCulling{}, &sp_stats);
  });
  const double same_plane_wall_ms = last_wall_ms;

  std::vector<std::unique_ptr<PlanePointBaFactor>> factors;
  const double factor_ms = medianMs(repetitions, [&] {
    factors.clear();
    for (const auto& m : measurements) {
      factors.push_back(makePlanePointBaFactor(m, std::vector<KeyframeMotion>(m.points.size())));
    }
  });
  const double factor_wall_ms = last_wall_ms;

  // One evaluation of every factor with Jacobians (what one LM iteration pays).
  std::vector<std::vector<double>> pose_values;
  for (int k = 0; k <= num_maps; ++k) {
    std::vector<double> v(7);
    setPose(T_w_r[k].translation(), Eigen::Quaterniond(T_w_r[k].linear()), v.data());
    pose_values.push_back(v);
  }
  std::vector<double> identity = {0, 0, 0, 0, 0, 0, 1};
  const double t_d = 0.0;
  double residual_sum = 0.0;
  auto evaluateAll = [&](BaJacobian jacobian) {
    PlanePointBaOptions options;
    options.jacobian = jacobian;
    std::vector<std::unique_ptr<PlanePointBaFactor>> fs;
    for (const auto& m : measurements) {
      fs.push_back(makePlanePointBaFactor(m, std::vector<KeyframeMotion>(m.points.size()), options));
    }
    return medianMs(repetitions, [&] {
      residual_sum = 0.0;
      double J[13 * 6];
      for (std::size_t i = 0; i < fs.size(); ++i) {
        std::vector<const double*> values;
        std::vector<double*> jac;
        for (std::size_t j = 0; j < measurements[i].points.size(); ++j) {
          values.push_back(pose_values[measurements[i].points[j].keyframe].data());
          jac.push_back(J + 6 * j);
        }
        values.push_back(identity.data());
        values.push_back(&t_d);
        jac.push_back(J + 6 * measurements[i].points.size());
        jac.push_back(J + 6 * (measurements[i].points.size() + 1));
        double r = 0.0;
        fs[i]->evaluate(values.data(), &r, jac.data());
        residual_sum += r * r;
      }
    });
  };
  const double eval_paper_ms = evaluateAll(BaJacobian::kPaper);
  const double eval_exact_ms = evaluateAll(BaJacobian::kWithPlaneTerms);

  const double clock_after_ghz = clockIndicatorGHz();
  const double total_ms = query_ms + f2f_ms + same_plane_ms + factor_ms;
  const double total_wall_ms = query_wall_ms + f2f_wall_ms + same_plane_wall_ms + factor_wall_ms;
  std::printf("bench_association: one keyframe, single thread, median of %d runs, thread CPU time\n", repetitions);
  std::printf("  (all stages: CPU %.1f ms, wall %.1f ms: wall/CPU = %.2f shows the load of the machine)\n", cpu_ms_sum,
              wall_ms_sum, wall_ms_sum / cpu_ms_sum);
  std::printf("  maps: %d x %.0f points on average (voxel 0.5 m; from %d raw points each)\n", num_maps,
              double(map_points) / num_maps, frames_per_map * points_per_frame);
  std::printf("  query points: %zu (every 10th of %zu, voxel 0.5 m)\n", query.size(), newest.points.size());
  std::printf("  F2F: %s\n", f2f.stats.summary().c_str());
  std::printf("  %s\n", sp_stats.summary().c_str());
  std::printf("  stage                                    CPU [ms]  wall [ms]\n");
  std::printf("  query points (decimate + voxel)         %8.3f   %8.3f\n", query_ms, query_wall_ms);
  std::printf("  F2F association (10 maps)               %8.3f   %8.3f\n", f2f_ms, f2f_wall_ms);
  std::printf("    of which bounded 5-NN search          %8.3f   %8.3f   (%zu neighbours found)\n", knn_ms,
              knn_wall_ms, found_total);
  std::printf("    on 2 threads                                     %8.3f\n", f2f_two_threads_wall_ms);
  std::printf("  same-plane association + covariance     %8.3f   %8.3f\n", same_plane_ms, same_plane_wall_ms);
  std::printf("  BA factor construction (%zu factors)    %8.3f   %8.3f\n", measurements.size(), factor_ms,
              factor_wall_ms);
  std::printf("  TOTAL association                       %8.3f   %8.3f   (target < 10 ms CPU)\n", total_ms,
              total_wall_ms);
  std::printf("  clock indicator %.2f GHz before the stages, %.2f GHz after (dependent adds per ns; below ~3 GHz the\n"
              "  machine was throttled or shared, and the times above are long)\n",
              clock_before_ghz, clock_after_ghz);
  std::printf("  F2F per (query, keyframe) pair: %.0f ns, of which 5-NN %.0f ns\n", 1e6 * f2f_ms / f2f.stats.attempts,
              1e6 * knn_ms / f2f.stats.attempts);
  std::printf("  baseline: stock nanoflann 5-NN search   %8.3f   (leaf %zu; bounded/stock = %.2f)\n", stock_ms,
              leaf_size, knn_ms / stock_ms);
  std::printf("  not part of the association:\n");
  std::printf("    map build, 10 maps (voxel + kd-tree)  %8.3f   (%.3f per map)\n", build_ms, build_ms / num_maps);
  std::printf("    evaluate all BA factors + Jacobians   %8.3f   paper Jacobian\n", eval_paper_ms);
  std::printf("                                          %8.3f   with plane terms (ratio %.2f)\n", eval_exact_ms,
              eval_exact_ms / eval_paper_ms);
  std::printf("  (check: sum of squared whitened residuals at the true poses %.3g, %zu stock neighbours within sqrt(5) m)\n",
              residual_sum, stock_within);
  return 0;
}
