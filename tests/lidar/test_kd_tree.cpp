// KdTree3d (the keyframe maps' index) against an exhaustive search in double.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "lidar/kd_tree.h"

using namespace balins;

namespace {

// The k nearest of points to q closer than the gate, as (squared distance,
// index) pairs, nearest first.
std::vector<std::pair<double, std::uint32_t>> bruteForce(const std::vector<Eigen::Vector3d>& points,
                                                         const Eigen::Vector3d& q, int k, double max_squared) {
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d2 = (points[i] - q).squaredNorm();
    if (d2 < max_squared) all.emplace_back(d2, static_cast<std::uint32_t>(i));
  }
  std::sort(all.begin(), all.end());
  if (static_cast<int>(all.size()) > k) all.resize(static_cast<std::size_t>(k));
  return all;
}

// Checks one search against the exhaustive one: the same count, the same
// squared distances (bit for bit: both are (p - q).squaredNorm() of the same
// doubles), indices that point at points at those distances, no index twice.
void checkSearch(const KdTree3d& tree, const Eigen::Vector3d& q, int k, double max_squared) {
  std::uint32_t indices[KdTree3d::kMaxK];
  double d2[KdTree3d::kMaxK];
  const int found = tree.nearest(q, k, max_squared, indices, d2);
  const auto expected = bruteForce(tree.points(), q, k, max_squared);
  INFO("k " << k << ", gate^2 " << max_squared << ", q " << q.transpose());
  REQUIRE(found == static_cast<int>(expected.size()));
  bool same = true;  // one assertion per search: thousands of searches run under the sanitizers too
  for (int j = 0; j < found; ++j) {
    same = same && d2[j] == expected[j].first && (tree.points()[indices[j]] - q).squaredNorm() == d2[j];
    for (int i = 0; i < j; ++i) same = same && indices[i] != indices[j];
  }
  REQUIRE(same);
}

}  // namespace

TEST_CASE("kd-tree k-NN equals the exhaustive search: k, gates, queries inside and outside", "[lidar][kd_tree]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  // Points on two planes and in a volume (the maps' surfaces and clutter).
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) points.emplace_back(u(rng), u(rng), 0.01 * u(rng));
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), 5.0 + 0.01 * u(rng), u(rng));
  for (int i = 0; i < 1000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  for (const int leaf_size : {1, 8, 20}) {
    const KdTree3d tree(points, leaf_size);
    REQUIRE(tree.points().size() == points.size());
    // points() is the input reordered.
    auto lexicographic = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    };
    std::vector<Eigen::Vector3d> stored = tree.points(), input = points;
    std::sort(stored.begin(), stored.end(), lexicographic);
    std::sort(input.begin(), input.end(), lexicographic);
    REQUIRE(stored == input);

    for (int trial = 0; trial < 40; ++trial) {
      // Inside the cloud, and beyond its bounding box (up to 15 m out).
      const double spread = trial % 3 == 0 ? 25.0 : 10.0;
      const Eigen::Vector3d q = spread / 10.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      for (const int k : {1, 3, 5, 8, KdTree3d::kMaxK}) {
        for (const double gate : {0.3, 2.0, 1e3}) checkSearch(tree, q, k, gate * gate);
      }
    }
  }
}

TEST_CASE("kd-tree k-NN on degenerate clouds: repeated points, a line, a deep tree", "[lidar][kd_tree]") {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SECTION("many copies of few points: equal distances, every index once") {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 400; ++i) points.emplace_back(i % 4, 0.0, 0.0);
    const KdTree3d tree(points, 10);
    for (int trial = 0; trial < 50; ++trial) {
      checkSearch(tree, Eigen::Vector3d(2 * u(rng) + 1.5, u(rng), u(rng)), 5, 100.0);
      checkSearch(tree, Eigen::Vector3d(2 * u(rng) + 1.5, u(rng), u(rng)), 64, 100.0);
    }
  }
  SECTION("points at 2^i along the three axes: a chain of splits, deeper than the walk's fixed stack") {
    // Sliding-midpoint splits at half the largest spread cut off one point
    // each, cycling through the axes: about 150 levels, so the walk's stack
    // outgrows its 64 fixed entries.
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 49; ++i) {  // up to 2^48 = 2.8e14 m, inside the supported 1e15 m
      for (int a = 0; a < 3; ++a) points.push_back(std::ldexp(1.0, i) * Eigen::Vector3d::Unit(a));
    }
    const KdTree3d tree(points, 1);
    if (tree.depth() > 0) REQUIRE(tree.depth() > 64);  // 0: nanoflann's own search, no stack of ours
    for (const Eigen::Vector3d& p : points) {
      checkSearch(tree, p * (1.0 + 0.1 * u(rng)) + 0.1 * p.norm() * Eigen::Vector3d(u(rng), u(rng), u(rng)), 5, 1e31);
    }
  }
}

TEST_CASE("kd-tree bad input: non-finite points and queries, k out of range, an empty tree", "[lidar][kd_tree]") {
  std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  points.emplace_back(0.0, std::nan(""), 0.0);
  CHECK_THROWS_WITH(KdTree3d(points, 10), Catch::Contains("point 3 is not finite"));
  points.back() = Eigen::Vector3d(0, 0, 2e15);
  CHECK_THROWS_WITH(KdTree3d(points, 10), Catch::Contains("point 3 is farther than 1e15 m"));
  points.pop_back();
  CHECK_THROWS_WITH(KdTree3d(points, 0), Catch::Contains("leaf_size"));
  const KdTree3d tree(points, 10);
  std::uint32_t indices[KdTree3d::kMaxK];
  double d2[KdTree3d::kMaxK];
  CHECK(tree.nearest(Eigen::Vector3d(std::nan(""), 0, 0), 2, 1.0, indices, d2) == 0);
  CHECK(tree.nearest(Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0), 2, 1.0, indices, d2) == 0);
  CHECK(tree.nearest(Eigen::Vector3d::Zero(), 2, std::nan(""), indices, d2) == 0);
  // Beyond 1e15 m: no neighbour within an ordinary gate, an error for a gate that reaches the points.
  CHECK(tree.nearest(Eigen::Vector3d(0, -2e15, 0), 2, 1.0, indices, d2) == 0);
  CHECK_THROWS_WITH(tree.nearest(Eigen::Vector3d(0, -2e15, 0), 2, 1e31, indices, d2),
                    Catch::Contains("farther than 1e15 m"));
  CHECK_THROWS_WITH(tree.nearest(Eigen::Vector3d::Zero(), 0, 1.0, indices, d2), Catch::Contains("k must be in"));
  CHECK_THROWS_WITH(tree.nearest(Eigen::Vector3d::Zero(), 65, 1.0, indices, d2), Catch::Contains("got 65"));
  // The gate is strict: the point at distance exactly 1 is not found.
  REQUIRE(tree.nearest(Eigen::Vector3d::Zero(), 3, 1.0, indices, d2) == 1);
  CHECK(d2[0] == 0.0);
  const KdTree3d empty(std::vector<Eigen::Vector3d>{}, 10);
  CHECK(empty.nearest(Eigen::Vector3d::Zero(), 3, 1.0, indices, d2) == 0);
  // A moved tree keeps its points and its search.
  KdTree3d moved = KdTree3d(points, 10);
  const KdTree3d target = std::move(moved);
  CHECK(target.nearest(Eigen::Vector3d(0.9, 0, 0), 1, 1.0, indices, d2) == 1);
  CHECK(target.points()[indices[0]] == Eigen::Vector3d(1, 0, 0));
}
