// Motion-distortion correction: a frame scanned while moving (translation
// and rotation, a non-identity extrinsic and a time delay) becomes
// consistent with the static scene once deskewed.
#include <catch2/catch.hpp>

#include <random>

#include "lidar/deskew.h"
#include "lidar_test_helpers.h"
#include "lidar_test_scene.h"

using namespace balins;
using namespace balins::test;

namespace {

// Analytic IMU trajectory: 2 m/s along x + 0.5 m/s along y, yaw rate
// 1.5 rad/s and roll rate 0.5 rad/s, valid on [t_min, t_max].
class AnalyticMotion final : public PoseProvider {
 public:
  AnalyticMotion(double t_min, double t_max) : t_min_(t_min), t_max_(t_max) {}
  bool poseAt(double t, Eigen::Isometry3d* T_w_b) const override {
    if (t < t_min_ || t > t_max_) return false;
    const double s = t - 100.0;
    const Eigen::Quaterniond q = Eigen::AngleAxisd(1.5 * s, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.5 * s, Eigen::Vector3d::UnitX());
    *T_w_b = makeIsometry(q, Eigen::Vector3d(2.0 * s, 0.5 * s, 0.3));
    return true;
  }

 private:
  double t_min_, t_max_;
};

struct ScanSetup {
  BoxRoom room;
  Eigen::Isometry3d T_b_r = makeIsometry(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized())),
                                         Eigen::Vector3d(0.1, -0.05, 0.2));
  double t_d = 0.012;  // t_imu = t_lidar + t_d
};

// One 0.1 s frame starting at LiDAR time 100: point i at time offset
// i / n * 0.1, measured in the LiDAR frame at its own time.
LidarFrame scan(const ScanSetup& s, const PoseProvider& truth, int n, std::mt19937& rng) {
  LidarFrame frame;
  frame.timestamp = 100.0;
  for (int i = 0; i < n; ++i) {
    LidarPoint p;
    p.time_offset = 0.1 * i / n;
    Eigen::Isometry3d T_w_b;
    REQUIRE(truth.poseAt(frame.timestamp + p.time_offset + s.t_d, &T_w_b));
    const Eigen::Isometry3d T_w_r = T_w_b * s.T_b_r;
    const Eigen::Vector3d hit = s.room.cast(T_w_r.translation(), T_w_r.linear() * randomRay(rng));
    p.p = T_w_r.inverse() * hit;
    frame.points.push_back(p);
  }
  return frame;
}

// Mean and max distance of the frame's points (in the LiDAR frame at t_end)
// to the room's walls.
std::pair<double, double> surfaceError(const LidarFrame& frame, const ScanSetup& s, const PoseProvider& truth,
                                       double t_end) {
  Eigen::Isometry3d T_w_b;
  REQUIRE(truth.poseAt(t_end + s.t_d, &T_w_b));
  const Eigen::Isometry3d T_w_r = T_w_b * s.T_b_r;
  double sum = 0.0, worst = 0.0;
  for (const LidarPoint& p : frame.points) {
    const double e = s.room.distanceToSurface(T_w_r * p.p);
    sum += e;
    worst = std::max(worst, e);
  }
  return {sum / frame.points.size(), worst};
}

}  // namespace

TEST_CASE("deskewing makes a moving scan consistent with the static scene", "[lidar][deskew]") {
  std::mt19937 rng(4);
  const ScanSetup setup;
  const AnalyticMotion truth(99.0, 101.0);
  const LidarFrame raw = scan(setup, truth, 4000, rng);
  const double t_end = frameEndTime(raw);
  CHECK(t_end == Approx(100.0 + 0.1 * 3999 / 4000).epsilon(1e-15));

  // Without correction every point is taken as seen from the end pose: the
  // scan is smeared by the 0.2 m and ~9 deg moved during the frame.
  const auto before = surfaceError(raw, setup, truth, t_end);
  DeskewStats stats;
  const LidarFrame fixed = deskewFrame(raw, t_end, truth, setup.T_b_r, setup.t_d, &stats);
  const auto after = surfaceError(fixed, setup, truth, t_end);
  INFO("mean / max wall distance before " << before.first << " / " << before.second << " m, after " << after.first
                                          << " / " << after.second << " m");
  CHECK(before.first > 0.05);
  // The provider is exact, so the only error left is rounding: 1e-9 m is
  // ~1e6 x the double resolution at 20 m.
  CHECK(after.second < 1e-9);
  CHECK(stats.corrected == raw.points.size());
  CHECK(stats.no_pose == 0);
  CHECK(fixed.timestamp == t_end);
  CHECK(fixed.points.front().time_offset == Approx(-0.1 * 3999 / 4000).epsilon(1e-9));
  CHECK(fixed.points.back().time_offset == 0.0);

  // A wrong time delay leaves a residual distortion: t_d matters.
  const LidarFrame wrong_td = deskewFrame(raw, t_end, truth, setup.T_b_r, setup.t_d + 0.05);
  CHECK(surfaceError(wrong_td, setup, truth, t_end).first > 1e3 * after.second);
}

TEST_CASE("deskewing on a pose grid: within the interpolation bound, same drops", "[lidar][deskew]") {
  std::mt19937 rng(8);
  const ScanSetup setup;
  const AnalyticMotion truth(99.0, 101.0);
  const LidarFrame raw = scan(setup, truth, 4000, rng);
  const double t_end = frameEndTime(raw);
  // Interpolation bound (lidar/deskew.h): attitude |d omega / dt| h^2 / 8.
  // This motion's body rate (yaw 1.5 rad/s about a roll axis turning at
  // 0.5 rad/s) changes at 1.5 * 0.5 = 0.75 rad/s^2; its velocity is constant,
  // so positions interpolate exactly. A point at range r (at most the room's
  // diagonal, 32.1 m) plus the lever arm (0.23 m) moves by (r + 0.23) times
  // the attitude error.
  const double diagonal = (setup.room.max_corner - setup.room.min_corner).norm();
  for (const double h : {0.001, 0.02}) {
    const double bound = (diagonal + setup.T_b_r.translation().norm()) * 0.75 * h * h / 8.0;
    DeskewStats stats;
    const LidarFrame fixed = deskewFrame(raw, t_end, truth, setup.T_b_r, setup.t_d, &stats, h);
    const auto error = surfaceError(fixed, setup, truth, t_end);
    INFO("h = " << h << " s: max wall distance " << error.second << " m, bound " << bound << " m");
    CHECK(error.second < bound);
    CHECK(error.second > 1e-12);  // the grid was used: not the exact path
    CHECK(stats.corrected == raw.points.size());
  }
  // Points whose grid nodes are missing fall back to exact queries: the
  // same points are dropped as without the grid.
  const AnalyticMotion late(100.05 + setup.t_d, 101.0);
  DeskewStats exact_stats, grid_stats;
  deskewFrame(raw, t_end, late, setup.T_b_r, setup.t_d, &exact_stats);
  deskewFrame(raw, t_end, late, setup.T_b_r, setup.t_d, &grid_stats, 0.001);
  CHECK(grid_stats.no_pose == exact_stats.no_pose);
  CHECK(grid_stats.corrected == exact_stats.corrected);
  CHECK(exact_stats.no_pose == 2000);
  CHECK_THROWS_AS(deskewFrame(raw, t_end, truth, setup.T_b_r, setup.t_d, nullptr, -0.001), std::invalid_argument);
}

TEST_CASE("deskewing: missing poses are counted or reported", "[lidar][deskew]") {
  std::mt19937 rng(9);
  const ScanSetup setup;
  const AnalyticMotion truth(99.0, 101.0);
  const LidarFrame raw = scan(setup, truth, 100, rng);
  // The provider starts in the middle of the frame: the early points are dropped and counted.
  const AnalyticMotion late(100.05 + setup.t_d, 101.0);
  DeskewStats stats;
  const LidarFrame out = deskewFrame(raw, frameEndTime(raw), late, setup.T_b_r, setup.t_d, &stats);
  CHECK(stats.no_pose == 50);
  CHECK(stats.corrected == 50);
  CHECK(out.points.size() == 50);
  // No pose at the end time: an exception naming the time.
  const AnalyticMotion early(99.0, 100.05);
  CHECK_THROWS_WITH(deskewFrame(raw, frameEndTime(raw), early, setup.T_b_r, setup.t_d),
                    Catch::Contains("frame end time"));
  CHECK_THROWS_AS(frameEndTime(LidarFrame{}), std::invalid_argument);
}
