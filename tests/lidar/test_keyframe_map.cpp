// Voxel grid, keyframe decision, keyframe maps and query points.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <random>

#include "lidar/keyframe_map.h"
#include "lidar/keyframe_selector.h"
#include "lidar/pose_provider.h"
#include "lidar/voxel_grid.h"
#include "lidar_test_helpers.h"

using namespace balins;

TEST_CASE("voxel grid keeps one centroid per occupied voxel", "[lidar][voxel]") {
  const std::vector<Eigen::Vector3d> pts = {
      {0.1, 0.1, 0.1}, {0.3, 0.2, 0.4},    // voxel (0,0,0) at 0.5 m: centroid (0.2, 0.15, 0.25)
      {-0.1, 0.1, 0.1},                    // voxel (-1,0,0): floor, not truncation
      {0.6, 0.0, 0.0}, {0.9, 0.4, 0.2},    // voxel (1,0,0)
      {std::nan(""), 0, 0},                // skipped
  };
  const auto out = voxelDownsample(pts, 0.5);
  REQUIRE(out.size() == 3);
  auto has = [&](const Eigen::Vector3d& c) {
    return std::any_of(out.begin(), out.end(), [&](const Eigen::Vector3d& p) { return (p - c).norm() < 1e-12; });
  };
  CHECK(has(Eigen::Vector3d(0.2, 0.15, 0.25)));
  CHECK(has(Eigen::Vector3d(-0.1, 0.1, 0.1)));
  CHECK(has(Eigen::Vector3d(0.75, 0.2, 0.1)));
  CHECK_THROWS_AS(voxelDownsample(pts, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(voxelDownsample({Eigen::Vector3d(1e9, 0, 0)}, 0.5), std::out_of_range);
}

TEST_CASE("keyframe decision: interval, translation, rotation thresholds", "[lidar][keyframe]") {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto moved = [](double x, double yaw_deg) {
    return makeIsometry(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())),
                        Eigen::Vector3d(x, 0, 0));
  };
  const KeyframeOptions o;  // 0.475 s, 0.4 m, 10 deg
  CHECK(keyframeDecision(0.0, I, 0.47, moved(0.39, 9.9), o) == KeyframeReason::kNone);
  CHECK(keyframeDecision(0.0, I, 0.48, I, o) == KeyframeReason::kInterval);
  CHECK(keyframeDecision(0.0, I, 0.1, moved(0.41, 0), o) == KeyframeReason::kTranslation);
  CHECK(keyframeDecision(0.0, I, 0.1, moved(0.0, -10.1), o) == KeyframeReason::kRotation);
  KeyframeOptions head;
  head.max_translation = 0.25;
  CHECK(keyframeDecision(0.0, I, 0.1, moved(0.3, 0), head) == KeyframeReason::kTranslation);
}

TEST_CASE("keyframe map: frames moved into the keyframe frame, voxel-filtered, bounded k-NN", "[lidar][map]") {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 3000; ++i) cloud.emplace_back(u(rng), u(rng), u(rng));
  // The frame's LiDAR pose in the keyframe's frame.
  const Eigen::Isometry3d T_rk_rf = makeIsometry(test::randomRotation(rng), Eigen::Vector3d(1, -2, 0.5));
  KeyframeMap map;
  map.addPoints(cloud, T_rk_rf);
  CHECK(map.pendingPointCount() == cloud.size());
  CHECK_THROWS_AS(map.nearest(Eigen::Vector3d::Zero(), 5, 2.0, nullptr, nullptr), std::logic_error);
  map.build();
  REQUIRE(map.isBuilt());
  const auto expected_points = voxelDownsample([&] {
    std::vector<Eigen::Vector3d> moved;
    for (const auto& p : cloud) moved.push_back(T_rk_rf * p);
    return moved;
  }(), 0.5);
  REQUIRE(map.points().size() == expected_points.size());

  // k-NN against brute force, nearest first, within the gate.
  const KeyframeMap moved_map = std::move(map);  // the index must survive a move
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d q = T_rk_rf * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double gate = trial % 2 ? 0.6 : 2.0;
    std::uint32_t idx[5];
    double d2[5];
    const int found = moved_map.nearest(q, 5, gate, idx, d2);
    std::vector<double> brute;
    for (const auto& p : moved_map.points()) brute.push_back((p - q).squaredNorm());
    std::sort(brute.begin(), brute.end());
    const int expected = static_cast<int>(std::count_if(brute.begin(), brute.begin() + 5,
                                                        [&](double v) { return v < gate * gate; }));
    REQUIRE(found == expected);
    for (int j = 0; j < found; ++j) {
      CHECK(d2[j] == Approx(brute[j]).epsilon(1e-12));
      CHECK((moved_map.points()[idx[j]] - q).squaredNorm() == Approx(d2[j]).epsilon(1e-12));
    }
  }
  // k beyond the tree's limit is refused, not truncated.
  std::uint32_t idx_large[KdTree3d::kMaxK + 1];
  double d2_large[KdTree3d::kMaxK + 1];
  CHECK_THROWS_AS(moved_map.nearest(Eigen::Vector3d::Zero(), KdTree3d::kMaxK + 1, 2.0, idx_large, d2_large),
                  std::invalid_argument);
  CHECK(moved_map.nearest(Eigen::Vector3d::Zero(), 0, 2.0, idx_large, d2_large) == 0);
}

TEST_CASE("query points: every 10th point, then the voxel filter", "[lidar][map]") {
  LidarFrame frame;
  for (int i = 0; i < 100; ++i) {
    LidarPoint p;
    p.p = Eigen::Vector3d(0.1 * i, 0.0, 3.0);  // points 0, 10, 20, ... are 1 m apart
    frame.points.push_back(p);
  }
  QueryPointOptions o;
  const auto q = selectQueryPoints(frame, o);
  CHECK(q.size() == 10);  // one per voxel: 1 m apart > 0.5 m voxels
  o.point_filter_num = 1;
  CHECK(selectQueryPoints(frame, o).size() == 20);  // 10 m / 0.5 m voxels
  o.point_filter_num = 0;
  CHECK_THROWS_AS(selectQueryPoints(frame, o), std::invalid_argument);
}
