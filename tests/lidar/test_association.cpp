// F2F and same-plane association on synthetic planes with known geometry:
// the right planes are found, injected outliers are removed, the selection
// variants pick the neighbour of the right rank, eq. (14) on a hand case.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <random>

#include "lidar/pose_provider.h"
#include "lidar/f2f_association.h"
#include "lidar/keyframe_map.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/same_plane_association.h"
#include "lidar_test_helpers.h"
#include "lidar_test_scene.h"

using namespace balins;
using namespace balins::test;

namespace {

// Keyframes in the box room, all looking roughly along +x, 1 m apart.
struct RoomWindow {
  BoxRoom room;
  std::vector<KeyframeMap> maps;
  std::vector<Eigen::Isometry3d> T_w_r;  // true LiDAR poses; the last is the newest keyframe
  std::vector<Eigen::Vector3d> query_r;  // newest keyframe's query points

  std::vector<F2FKeyframe> keyframes() const {
    std::vector<F2FKeyframe> k;
    for (std::size_t i = 0; i < maps.size(); ++i) k.push_back({static_cast<int>(i), &maps[i], T_w_r[i]});
    return k;
  }
  int newestId() const { return static_cast<int>(maps.size()); }
  const Eigen::Isometry3d& newestPose() const { return T_w_r.back(); }
};

// Range noise sigma (m) along each ray; num_queries before the voxel filter.
RoomWindow makeRoomWindow(int num_maps, int points_per_map, int num_queries, double noise, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> range_noise(0.0, noise);
  RoomWindow w;
  for (int k = 0; k <= num_maps; ++k) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.1 * std::sin(k), Eigen::Vector3d::UnitY()));
    w.T_w_r.push_back(makeIsometry(q, Eigen::Vector3d(-4.0 + 1.0 * k, 0.3 * std::cos(k), 0.5)));
  }
  auto sample = [&](const Eigen::Isometry3d& T, int count) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d dir = randomRay(rng);
      const Eigen::Vector3d hit = w.room.cast(T.translation(), T.linear() * dir);
      const Eigen::Vector3d p_r = T.inverse() * hit;
      pts.push_back(p_r + range_noise(rng) * dir);  // dir is in r
    }
    return pts;
  };
  for (int k = 0; k < num_maps; ++k) {
    w.maps.emplace_back();
    w.maps.back().addPoints(sample(w.T_w_r[k], points_per_map), Eigen::Isometry3d::Identity());
    w.maps.back().build();
  }
  // Query points as the pipeline makes them: the newest frame, every 10th
  // point, 0.5 m voxel filter.
  LidarFrame newest;
  for (const Eigen::Vector3d& p : sample(w.T_w_r.back(), 10 * num_queries)) {
    LidarPoint lp;
    lp.p = p;
    newest.points.push_back(lp);
  }
  w.query_r = selectQueryPoints(newest);
  return w;
}

Plane toWorld(const Plane& plane_r, const Eigen::Isometry3d& T_w_r) {
  Plane p;
  p.n = T_w_r.linear() * plane_r.n;
  p.d = plane_r.d - p.n.dot(T_w_r.translation());
  return p;
}

// Angle between the normals (sign-free), degrees.
double planeAngle(const Plane& a, const Plane& b) {
  return std::acos(std::min(1.0, std::abs(a.n.dot(b.n)))) * 180.0 / M_PI;
}

}  // namespace

TEST_CASE("F2F association finds the true planes of a known scene", "[lidar][association]") {
  // 5 mm range noise; 6 maps of 20k points, 1500 query points.
  const RoomWindow w = makeRoomWindow(6, 20000, 1500, 0.005, 1);
  const auto keyframes = w.keyframes();
  const F2FResult f2f = associateFrameToFrame(w.query_r, w.newestPose(), keyframes);
  INFO(f2f.stats.summary());
  REQUIRE(f2f.query_begin.size() == w.query_r.size() + 1);
  CHECK(f2f.stats.attempts == w.query_r.size() * 6);
  CHECK(f2f.stats.accepted == f2f.associations.size());
  // Most pairs succeed (the maps overlap the newest view almost entirely).
  CHECK(f2f.stats.accepted > 0.6 * f2f.stats.attempts);
  CHECK(f2f.stats.attempts == f2f.stats.accepted + f2f.stats.too_few_neighbors + f2f.stats.degenerate_plane +
                                  f2f.stats.thick_plane + f2f.stats.point_too_far + f2f.stats.range_check);

  std::size_t wrong = 0, wrong_inside = 0;
  for (const F2FAssociation& a : f2f.associations) {
    const Eigen::Vector3d q_w = w.newestPose() * w.query_r[a.query];
    const Plane truth = w.room.nearestPlane(q_w);
    const Plane found = toWorld(a.plane_r, w.T_w_r[a.keyframe]);
    // 5 neighbours ~0.5 m apart with 5 mm noise: normal error ~ 0.005/0.5 rad
    // ~ 0.6 deg (1 sigma); a narrow strip of neighbours (30 cm x 3 cm at the
    // border of a sparse map) gives up to ~0.005/0.03 rad ~ 10 deg about
    // its axis. 10 deg, or 3 cm at the query point, is a wrong plane.
    if (planeAngle(found, truth) > 10.0 || std::abs(found.distance(q_w)) > 0.03) {
      ++wrong;
      // Away from the room's edges (the 5 neighbours lie within ~0.6 m) there is no excuse.
      if (w.room.distanceToEdge(q_w) > 1.0) ++wrong_inside;
    }
    // Neighbours are the true nearest map points, nearest first.
    const Eigen::Vector3d q_k = w.T_w_r[a.keyframe].inverse() * q_w;
    std::vector<double> brute;
    for (const auto& p : w.maps[a.keyframe].points()) brute.push_back((p - q_k).norm());
    std::nth_element(brute.begin(), brute.begin() + 5, brute.end());
    std::sort(brute.begin(), brute.begin() + 5);
    for (int j = 0; j < 5; ++j) {
      REQUIRE((neighborPoint(a, keyframes, j) - q_k).norm() == Approx(brute[j]).epsilon(1e-9));
    }
    REQUIRE(std::abs(a.point_distance) < 0.45);
    REQUIRE(a.plane_thickness <= 0.1 * 0.1);
  }
  // Within ~0.3 m of a room edge the neighbours may straddle two walls and
  // still pass the 0.1 m test (a plane tilted through the edge, as in
  // FF-LINS), and a query voxel centroid straddling an edge lies on neither
  // wall: a few per cent (5.7 % in this scene; the bound allows 1/12).
  // Away from edges: none.
  INFO("wrong planes: " << wrong << " of " << f2f.associations.size() << ", away from edges " << wrong_inside);
  CHECK(wrong_inside == 0);
  CHECK(wrong <= f2f.associations.size() / 12);
}

TEST_CASE("F2F association rejects a wrong pose, degenerate and thick neighbourhoods, with counts",
          "[lidar][association]") {
  const RoomWindow w = makeRoomWindow(3, 20000, 400, 0.005, 2);
  const auto keyframes = w.keyframes();
  // The newest pose 0.6 m off along its view: the projected points miss the planes.
  // Every wall normal is a world axis: a (0.6, 0.6, 0.6) m world shift moves
  // each projected point 0.6 m off its wall (> 0.45 m).
  const Eigen::Isometry3d shifted =
      makeIsometry(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.6, 0.6, 0.6)) * w.newestPose();
  const F2FResult off = associateFrameToFrame(w.query_r, shifted, keyframes);
  const F2FResult good = associateFrameToFrame(w.query_r, w.newestPose(), keyframes);
  INFO(off.stats.summary() << "\n" << good.stats.summary());
  CHECK(off.stats.point_too_far + off.stats.range_check > 0.8 * off.stats.attempts);
  CHECK(off.stats.accepted < good.stats.accepted / 10);

  // A map that is a line of points: every fit is degenerate.
  KeyframeMap line;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40; ++i) pts.emplace_back(5.0 + 0.5 * i, 1.0, 0.25);
  line.addPoints(pts, Eigen::Isometry3d::Identity());
  line.build();
  // A map that is an octahedron of radius 1 m: any 5 of its 6 vertices
  // have one vertex ~0.5 m or more off their best plane (> 0.1 m).
  KeyframeMap octahedron;
  const Eigen::Vector3d c(10.0, 0.8, 0.25);
  octahedron.addPoints({c + Eigen::Vector3d::UnitX(), c - Eigen::Vector3d::UnitX(), c + Eigen::Vector3d::UnitY(),
                        c - Eigen::Vector3d::UnitY(), c + Eigen::Vector3d::UnitZ(), c - Eigen::Vector3d::UnitZ()},
                       Eigen::Isometry3d::Identity());
  octahedron.build();
  const std::vector<Eigen::Vector3d> line_queries = {{8.0, 1.0, 0.25}, {12.0, 1.1, 0.3}, {10.0, 0.5, 0.2}};
  const std::vector<Eigen::Vector3d> octahedron_queries = {c + Eigen::Vector3d(0.1, 0.05, 0.0),
                                                           c + Eigen::Vector3d(-0.1, 0.0, 0.1),
                                                           c + Eigen::Vector3d(0.0, 0.1, -0.12)};
  const F2FResult r_line =
      associateFrameToFrame(line_queries, Eigen::Isometry3d::Identity(), {{0, &line, Eigen::Isometry3d::Identity()}});
  const F2FResult r_oct = associateFrameToFrame(octahedron_queries, Eigen::Isometry3d::Identity(),
                                                {{1, &octahedron, Eigen::Isometry3d::Identity()}});
  INFO(r_line.stats.summary() << "\n" << r_oct.stats.summary());
  CHECK(r_line.associations.empty());
  CHECK(r_line.stats.degenerate_plane == 3);
  CHECK(r_oct.associations.empty());
  CHECK(r_oct.stats.thick_plane == 3);
  const std::vector<F2FKeyframe> bad = {{0, &line, Eigen::Isometry3d::Identity()}};
  const auto& queries = line_queries;

  // A NaN query point is skipped and counted, not associated.
  std::vector<Eigen::Vector3d> with_nan = w.query_r;
  with_nan[7].y() = std::nan("");
  const F2FResult r_nan = associateFrameToFrame(with_nan, w.newestPose(), keyframes);
  CHECK(r_nan.stats.non_finite_query == 1);
  CHECK(r_nan.stats.attempts == (with_nan.size() - 1) * keyframes.size());
  CHECK(r_nan.query_begin[7] == r_nan.query_begin[8]);

  // Unbuilt map and bad options are reported.
  KeyframeMap unbuilt;
  CHECK_THROWS_AS(associateFrameToFrame(queries, Eigen::Isometry3d::Identity(),
                                        {{0, &unbuilt, Eigen::Isometry3d::Identity()}}),
                  std::invalid_argument);
  F2FAssociationOptions o;
  o.num_neighbors = 9;
  CHECK_THROWS_WITH(associateFrameToFrame(queries, Eigen::Isometry3d::Identity(), bad, o),
                    Catch::Contains("num_neighbors"));
}

TEST_CASE("F2F association gives the same result on several threads", "[lidar][association]") {
  const RoomWindow w = makeRoomWindow(5, 10000, 300, 0.005, 6);
  const auto keyframes = w.keyframes();
  ThreadPool pool(3);
  F2FAssociationOptions threaded;
  threaded.pool = &pool;
  const F2FResult one = associateFrameToFrame(w.query_r, w.newestPose(), keyframes);
  const F2FResult three = associateFrameToFrame(w.query_r, w.newestPose(), keyframes, threaded);
  REQUIRE(one.associations.size() == three.associations.size());
  CHECK(one.query_begin == three.query_begin);
  CHECK(one.by_query == three.by_query);
  CHECK(one.stats.summary() == three.stats.summary());
  for (std::size_t i = 0; i < one.associations.size(); ++i) {
    REQUIRE(one.associations[i].query == three.associations[i].query);
    REQUIRE(one.associations[i].keyframe == three.associations[i].keyframe);
    REQUIRE(one.associations[i].point_distance == three.associations[i].point_distance);
  }
}

TEST_CASE("F2F association equals a brute-force reference, queries beyond the gate included", "[lidar][association]") {
  // The kd-tree search (float-rounded keys, points in leaf order) must give
  // exactly the associations of an exhaustive search in double: same
  // (query, keyframe) pairs, same neighbours in the same order, same planes,
  // the same rejection counts.
  RoomWindow w = makeRoomWindow(4, 8000, 400, 0.005, 11);
  // Queries moved out of the room through the nearest wall, by offsets
  // around the sqrt(5) m gate: up to 2.24 m some map points of that wall
  // are within the gate (fewer the farther out), beyond it none.
  const std::size_t inside = w.query_r.size();
  const double offsets[] = {0.3, 1.0, 2.0, 2.15, 2.2, 2.3, 3.0, 10.0};
  for (std::size_t i = 0; i < inside; i += 7) {
    const Eigen::Vector3d q_w = w.newestPose() * w.query_r[i];
    const Plane wall = w.room.nearestPlane(q_w);  // n points into the room
    const double offset = offsets[(i / 7) % 8];
    w.query_r.push_back(w.newestPose().inverse() * (q_w - (wall.distance(q_w) + offset) * wall.n));
  }
  const auto keyframes = w.keyframes();
  const F2FAssociationOptions o;
  const F2FResult f2f = associateFrameToFrame(w.query_r, w.newestPose(), keyframes, o);

  F2FStats ref;
  ref.queries = w.query_r.size();
  std::vector<F2FAssociation> expected;
  for (std::size_t qi = 0; qi < w.query_r.size(); ++qi) {
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      ++ref.attempts;
      const Eigen::Vector3d q_k = keyframes[k].T_w_r.inverse() * w.newestPose() * w.query_r[qi];
      const std::vector<Eigen::Vector3d>& pts = keyframes[k].map->points();
      std::vector<std::pair<double, std::size_t>> all;
      for (std::size_t j = 0; j < pts.size(); ++j) all.emplace_back((pts[j] - q_k).squaredNorm(), j);
      std::partial_sort(all.begin(), all.begin() + 5, all.end());
      if (!(all[4].first < o.max_neighbor_distance * o.max_neighbor_distance)) {
        ++ref.too_few_neighbors;
        continue;
      }
      F2FAssociation a;
      a.query = static_cast<int>(qi);
      a.keyframe = keyframes[k].id;
      a.keyframe_index = static_cast<int>(k);
      a.num_neighbors = 5;
      std::array<Eigen::Vector3d, 5> neighbors;
      for (int j = 0; j < 5; ++j) {
        neighbors[j] = pts[all[j].second];
        a.neighbor_indices[j] = static_cast<std::uint32_t>(all[j].second);
      }
      const PlaneFitResult fit =
          fitPlane(neighbors.data(), 5, PlaneFitMethod::kAlgebraic, Eigen::Vector3d::Zero(), o.plane_fit);
      if (!fit.ok()) {
        ++ref.degenerate_plane;
        continue;
      }
      bool thin = true;
      for (int j = 0; j < 5; ++j) {
        thin = thin && std::abs(fit.plane.distance(neighbors[j])) <= o.max_neighbor_plane_distance;
      }
      if (!thin) {
        ++ref.thick_plane;
        continue;
      }
      a.point_distance = fit.plane.distance(q_k);
      if (!(std::abs(a.point_distance) < o.max_point_distance)) {
        ++ref.point_too_far;
        continue;
      }
      if (!(std::abs(a.point_distance) < o.max_distance_over_sqrt_range * std::sqrt(w.query_r[qi].norm()))) {
        ++ref.range_check;
        continue;
      }
      a.plane_r = fit.plane;
      a.plane_thickness = fit.thickness;
      expected.push_back(a);
      ++ref.accepted;
    }
  }
  INFO(f2f.stats.summary());
  INFO("reference " << ref.summary());
  // The scene exercises every branch that matters here: far queries without
  // neighbours, queries outside the room with neighbours but too far from
  // their plane, and accepted ones.
  REQUIRE(ref.too_few_neighbors > 50);
  REQUIRE(ref.point_too_far + ref.range_check > 20);
  REQUIRE(ref.accepted > 1000);
  CHECK(f2f.stats.attempts == ref.attempts);
  CHECK(f2f.stats.too_few_neighbors == ref.too_few_neighbors);
  CHECK(f2f.stats.degenerate_plane == ref.degenerate_plane);
  CHECK(f2f.stats.thick_plane == ref.thick_plane);
  CHECK(f2f.stats.point_too_far == ref.point_too_far);
  CHECK(f2f.stats.range_check == ref.range_check);
  REQUIRE(f2f.associations.size() == expected.size());
  REQUIRE(f2f.by_query.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    // expected is grouped by query, keyframes in order: by_query's order.
    const F2FAssociation& a = f2f.associations[f2f.by_query[i]];
    const F2FAssociation& e = expected[i];
    REQUIRE(a.query == e.query);
    REQUIRE(a.keyframe == e.keyframe);
    REQUIRE(a.keyframe_index == e.keyframe_index);
    for (int j = 0; j < 5; ++j) REQUIRE(a.neighbor_indices[j] == e.neighbor_indices[j]);  // the same map points
    // Same neighbours in the same order into the same fit: the same plane.
    REQUIRE(a.plane_r.n == e.plane_r.n);
    REQUIRE(a.plane_r.d == e.plane_r.d);
    REQUIRE(a.point_distance == e.point_distance);
    REQUIRE(a.plane_thickness == e.plane_thickness);
  }
  for (std::size_t qi = 0; qi < w.query_r.size(); ++qi) {
    for (std::size_t i = f2f.query_begin[qi]; i < f2f.query_begin[qi + 1]; ++i) {
      REQUIRE(f2f.associations[f2f.by_query[i]].query == static_cast<int>(qi));
    }
  }
}

namespace {

// The culling fit the association tests were written for: FF-LINS's algebraic plane.
const SamePlaneCulling kAlgebraicCulling{PlaneFitMethod::kAlgebraic, PlaneFitOptions{}, false};

// A hand-built window on the world plane z = 0: keyframes 0..K-1 at known
// poses, each with one F2F association for a single query point whose
// world position is (3, 1, 0). Neighbour j of every keyframe lies on the
// plane at distance 0.1 (j + 1) m from the query point (so rank j is
// neighbour j), the F2F thickness of keyframe k is (k + 1) 1e-5 m^2.
struct HandWindow {
  std::vector<Eigen::Isometry3d> T_w_r;  // keyframes 0..K-1
  Eigen::Isometry3d T_w_rn;              // newest (id K)
  std::vector<Eigen::Vector3d> query_r;
  F2FResult f2f;
  std::vector<std::array<Eigen::Vector3d, 5>> neighbors_w;  // per keyframe, on the plane
  std::vector<std::array<Eigen::Vector3d, 5>> neighbors_r;  // the same in r_k, as in the maps (lift() moves them)
  std::vector<KeyframeMap> maps;                            // keyframe k's map: its 5 neighbours
  std::vector<F2FKeyframe> keyframes() const {
    std::vector<F2FKeyframe> k;
    for (std::size_t i = 0; i < T_w_r.size(); ++i) k.push_back({static_cast<int>(i), &maps[i], T_w_r[i]});
    return k;
  }
  int newestId() const { return static_cast<int>(T_w_r.size()); }
  // Keyframe k's map from neighbors_r[k] (a 1 mm voxel filter keeps every
  // point, bit for bit), and its association pointed at those map points.
  void buildMap(int k) {
    KeyframeMapOptions o;
    o.voxel_size = 1e-3;
    maps[k] = KeyframeMap(o);
    maps[k].addPoints({neighbors_r[k].begin(), neighbors_r[k].end()}, Eigen::Isometry3d::Identity());
    maps[k].build();
    const std::vector<Eigen::Vector3d>& pts = maps[k].points();
    REQUIRE(pts.size() == 5);
    for (int j = 0; j < 5; ++j) {
      const auto it = std::find(pts.begin(), pts.end(), neighbors_r[k][j]);
      REQUIRE(it != pts.end());
      f2f.associations[k].neighbor_indices[j] = static_cast<std::uint32_t>(it - pts.begin());
    }
  }
  // Moves neighbour `rank` of keyframe k off the plane by dz (m).
  void lift(int k, int rank, double dz) {
    neighbors_r[k][rank] = T_w_r[k].inverse() * (neighbors_w[k][rank] + Eigen::Vector3d(0, 0, dz));
    buildMap(k);
  }
};

HandWindow makeHandWindow(int K, std::uint32_t seed) {
  std::mt19937 rng(seed);
  HandWindow h;
  const Eigen::Vector3d q_w(3.0, 1.0, 0.0);
  for (int k = 0; k < K; ++k) {
    h.T_w_r.push_back(makeIsometry(randomRotation(rng), Eigen::Vector3d(0.5 * k, -1.0, 2.0)));
  }
  h.T_w_rn = makeIsometry(randomRotation(rng), Eigen::Vector3d(0.5 * K, -1.0, 2.0));
  h.query_r = {h.T_w_rn.inverse() * q_w};
  h.f2f.query_begin = {0};
  for (int k = 0; k < K; ++k) {
    F2FAssociation a;
    a.query = 0;
    a.keyframe = k;
    a.keyframe_index = k;
    a.num_neighbors = 5;
    std::array<Eigen::Vector3d, 5> nw, nr;
    for (int j = 0; j < 5; ++j) {
      const double angle = 1.3 * j + 0.7 * k;  // spread in direction, per keyframe too
      nw[j] = q_w + 0.1 * (j + 1) * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
      nr[j] = h.T_w_r[k].inverse() * nw[j];
    }
    a.plane_thickness = (k + 1) * 1e-5;
    h.neighbors_w.push_back(nw);
    h.neighbors_r.push_back(nr);
    h.f2f.associations.push_back(a);
  }
  h.maps.resize(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) h.buildMap(k);
  h.f2f.query_begin.push_back(h.f2f.associations.size());
  for (std::size_t i = 0; i < h.f2f.associations.size(); ++i) h.f2f.by_query.push_back(static_cast<std::uint32_t>(i));
  return h;
}

SamePlaneMeasurement onlyMeasurement(const HandWindow& h, const SamePlaneOptions& o, SamePlaneStats* stats) {
  const auto m = associateSamePlanePoints(h.f2f, h.query_r, h.newestId(), h.T_w_rn, h.keyframes(), o, kAlgebraicCulling, stats);
  REQUIRE(m.size() == 1);
  return m[0];
}

bool hasKeyframe(const SamePlaneMeasurement& m, int id) {
  return std::any_of(m.points.begin(), m.points.end(), [&](const SamePlanePoint& p) { return p.keyframe == id; });
}

}  // namespace

TEST_CASE("same-plane selection picks the neighbour of the right rank", "[lidar][same_plane]") {
  const HandWindow h = makeHandWindow(8, 11);
  const std::vector<std::pair<SamePlaneSelection, int>> variants = {{SamePlaneSelection::kNearest, 0},
                                                                    {SamePlaneSelection::kSecond, 1},
                                                                    {SamePlaneSelection::kMiddle, 2},
                                                                    {SamePlaneSelection::kFurthest, 4}};
  for (const auto& [selection, rank] : variants) {
    SamePlaneOptions o;
    o.selection = selection;
    const SamePlaneMeasurement m = onlyMeasurement(h, o, nullptr);
    INFO(toString(selection));
    REQUIRE(m.points.size() == 9);
    for (int k = 0; k < 8; ++k) {
      CHECK(m.points[k].keyframe == k);
      CHECK((m.points[k].p_r - h.neighbors_r[k][rank]).norm() == 0.0);
      // ... whose distance to the query point is 0.1 (rank + 1) m.
      CHECK((h.T_w_r[k] * m.points[k].p_r - h.T_w_rn * h.query_r[0]).norm() ==
            Approx(0.1 * (rank + 1)).epsilon(1e-12));
    }
    CHECK(m.points.back().keyframe == h.newestId());
    CHECK(m.points.back().p_r == h.query_r[0]);
    CHECK(m.plane_thickness < 1e-20);  // every point exactly on z = 0
    CHECK(std::abs(std::abs(m.plane_w.n.z()) - 1.0) < 1e-12);
  }
}

TEST_CASE("adaptive covariance equals eq. (14) on a hand-computed case", "[lidar][same_plane]") {
  // Gamma_k = 1e-5, 2e-5, ..., 8e-5 m^2: Sigma = (1 + 4 + ... + 64) 1e-10 / 8 = 204e-10 / 8.
  const HandWindow h = makeHandWindow(8, 12);
  const SamePlaneMeasurement m = onlyMeasurement(h, SamePlaneOptions{}, nullptr);
  CHECK(m.covariance == Approx(2.55e-9).epsilon(1e-12));
  CHECK(m.sigma_gamma == Approx(std::sqrt(2.55e-9)).epsilon(1e-12));
  CHECK(adaptiveCovariance(m.points, h.newestId()) == Approx(2.55e-9).epsilon(1e-12));
  // Fixed: eq. (7), Sigma = 2 sigma_eps^4 = 2e-8 for 1 cm.
  SamePlaneOptions fixed;
  fixed.covariance = CovarianceMode::kFixed;
  fixed.sigma_eps = 0.01;
  CHECK(onlyMeasurement(h, fixed, nullptr).covariance == Approx(2e-8).epsilon(1e-12));
  CHECK(sigmaEpsFromCovariance(covarianceFromSigmaEps(0.02)) == Approx(0.02).epsilon(1e-12));
}

TEST_CASE("same-plane culling removes outliers injected at known points", "[lidar][same_plane]") {
  // Adaptive Sigma = 2.55e-9 -> sigma_eps = (Sigma / 2)^(1/4) = 5.98 mm, bound 3 sigma = 17.9 mm.
  SamePlaneStats stats;
  SECTION("one outlier") {
    HandWindow h = makeHandWindow(8, 13);
    h.lift(3, 0, 0.05);
    const SamePlaneMeasurement m = onlyMeasurement(h, SamePlaneOptions{}, &stats);
    CHECK(m.points.size() == 8);
    CHECK_FALSE(hasKeyframe(m, 3));
    CHECK(stats.outliers_removed == 1);
    CHECK(m.plane_thickness < 1e-20);
    // Sigma recomputed without keyframe 3: (204 - 16) 1e-10 / 7.
    CHECK(m.covariance == Approx(188e-10 / 7).epsilon(1e-12));
  }
  SECTION("two outliers, on both sides") {
    HandWindow h = makeHandWindow(8, 14);
    h.lift(2, 0, 0.06);
    h.lift(5, 0, -0.04);
    const SamePlaneMeasurement m = onlyMeasurement(h, SamePlaneOptions{}, &stats);
    CHECK(m.points.size() == 7);
    CHECK_FALSE(hasKeyframe(m, 2));
    CHECK_FALSE(hasKeyframe(m, 5));
    CHECK(stats.outliers_removed == 2);
  }
  SECTION("an offset between the adaptive bound (17.9 mm) and the fixed 1 cm bound (30 mm)") {
    HandWindow h = makeHandWindow(8, 15);
    h.lift(4, 0, 0.035);
    // Precondition: how far the lifted point ends up from the plane fitted
    // with it (the fit absorbs part of the lift: leverage).
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < 8; ++k) pts.push_back(h.T_w_r[k] * h.neighbors_r[k][0]);
    pts.push_back(h.T_w_rn * h.query_r[0]);
    const PlaneFitResult fit = fitPlane(pts.data(), 9, PlaneFitMethod::kAlgebraic, h.T_w_rn.translation());
    REQUIRE(fit.ok());
    const double residual = std::abs(fit.plane.distance(pts[4]));
    INFO("lifted point off the fitted plane by " << residual << " m");
    REQUIRE(residual > 0.0179);
    REQUIRE(residual < 0.030);
    CHECK_FALSE(hasKeyframe(onlyMeasurement(h, SamePlaneOptions{}, &stats), 4));
    SamePlaneOptions fixed;
    fixed.covariance = CovarianceMode::kFixed;
    fixed.sigma_eps = 0.01;
    CHECK(hasKeyframe(onlyMeasurement(h, fixed, nullptr), 4));
  }
  SECTION("the query point itself is an outlier: no measurement") {
    HandWindow h = makeHandWindow(8, 16);
    h.query_r[0] = h.T_w_rn.inverse() * Eigen::Vector3d(3.0, 1.0, 0.05);
    const auto m = associateSamePlanePoints(h.f2f, h.query_r, h.newestId(), h.T_w_rn, h.keyframes(), {}, kAlgebraicCulling, &stats);
    CHECK(m.empty());
    CHECK(stats.query_point_outlier == 1);
  }
  SECTION("too few points left after culling") {
    HandWindow h = makeHandWindow(5, 17);  // 6 points
    h.lift(1, 0, 0.05);
    h.lift(3, 0, -0.07);  // 4 left < 5
    const auto m = associateSamePlanePoints(h.f2f, h.query_r, h.newestId(), h.T_w_rn, h.keyframes(), {}, kAlgebraicCulling, &stats);
    CHECK(m.empty());
    CHECK(stats.too_few_after_culling == 1);
  }
  SECTION("too few keyframes to start with") {
    HandWindow h = makeHandWindow(3, 18);  // 4 points < 5
    const auto m = associateSamePlanePoints(h.f2f, h.query_r, h.newestId(), h.T_w_rn, h.keyframes(), {}, kAlgebraicCulling, &stats);
    CHECK(m.empty());
    CHECK(stats.too_few_keyframes == 1);
  }
  SECTION("an F2F result that does not fit its keyframes is refused, naming what is wrong") {
    HandWindow h = makeHandWindow(6, 19);
    auto call = [&] {
      return associateSamePlanePoints(h.f2f, h.query_r, h.newestId(), h.T_w_rn, h.keyframes(), {}, kAlgebraicCulling, &stats);
    };
    REQUIRE(call().size() == 1);
    h.f2f.by_query.pop_back();
    CHECK_THROWS_WITH(call(), Catch::Contains("by_query"));
    h.f2f.by_query.push_back(6);  // one past the 6 associations
    CHECK_THROWS_WITH(call(), Catch::Contains("by_query[5] = 6"));
    h.f2f.by_query.back() = 5;
    h.f2f.associations[2].keyframe_index = 3;  // another keyframe's place in the list
    CHECK_THROWS_WITH(call(), Catch::Contains("keyframe id 2 at list position 3"));
    h.f2f.associations[2].keyframe_index = 2;
    h.f2f.associations[4].neighbor_indices.fill(5);  // its map has points 0..4
    CHECK_THROWS_WITH(call(), Catch::Contains("neighbour index 5"));
    h.buildMap(4);
    h.f2f.associations[1].num_neighbors = 0;
    CHECK_THROWS_WITH(call(), Catch::Contains("with 0 neighbours"));
  }
}

TEST_CASE("F2F + same-plane association on the room: true planes, eq. (14), small BA residuals",
          "[lidar][same_plane]") {
  const RoomWindow w = makeRoomWindow(8, 20000, 1500, 0.005, 5);
  const auto keyframes = w.keyframes();
  const F2FResult f2f = associateFrameToFrame(w.query_r, w.newestPose(), keyframes);
  SamePlaneStats stats;
  const auto measurements =
      associateSamePlanePoints(f2f, w.query_r, w.newestId(), w.newestPose(), keyframes, {}, kAlgebraicCulling, &stats);
  INFO(f2f.stats.summary() << "\n" << stats.summary());
  REQUIRE(measurements.size() > 300);
  std::size_t wrong = 0, wrong_inside = 0;
  for (const SamePlaneMeasurement& m : measurements) {
    REQUIRE(m.points.size() >= 5);
    REQUIRE(m.points.back().keyframe == w.newestId());
    const Plane truth = w.room.nearestPlane(w.newestPose() * w.query_r[m.query]);
    const Eigen::Vector3d q_w = w.newestPose() * w.query_r[m.query];
    if (planeAngle(m.plane_w, truth) > 10.0 || std::abs(m.plane_w.distance(q_w)) > 0.03) {  // as above
      ++wrong;
      if (w.room.distanceToEdge(q_w) > 1.0) ++wrong_inside;
    }
    // Eq. (14) recomputed from the F2F associations of the kept keyframes.
    double sum = 0.0;
    int count = 0;
    for (std::size_t j = f2f.query_begin[m.query]; j < f2f.query_begin[m.query + 1]; ++j) {
      const F2FAssociation& a = f2f.associations[f2f.by_query[j]];
      if (hasKeyframe(m, a.keyframe)) {
        sum += a.plane_thickness * a.plane_thickness;
        ++count;
      }
    }
    REQUIRE(count == static_cast<int>(m.points.size()) - 1);
    CHECK(m.covariance == Approx(std::max(sum / count, covarianceFromSigmaEps(1e-3))).epsilon(1e-12));
  }
  INFO("wrong planes: " << wrong << " of " << measurements.size() << ", away from edges " << wrong_inside);
  CHECK(wrong_inside == 0);
  CHECK(wrong <= measurements.size() / 12);

  // The BA residual at the true poses: Gamma ~ noise^2 (5 mm -> 2.5e-5 m^2);
  // the whitened residual Gamma / sqrt(mean Gamma_i^2) is then of order 1.
  std::vector<double> identity(7, 0.0);
  identity[6] = 1.0;
  std::vector<double> r_all;
  for (const SamePlaneMeasurement& m : measurements) {
    std::vector<std::vector<double>> poses;
    for (const SamePlanePoint& p : m.points) {
      const Eigen::Isometry3d& T = p.keyframe == w.newestId() ? w.newestPose() : w.T_w_r[p.keyframe];
      poses.push_back(poseValue(T.translation(), Eigen::Quaterniond(T.linear())));
    }
    const auto factor = makePlanePointBaFactor(m, std::vector<KeyframeMotion>(m.points.size()));
    std::vector<const double*> values;
    for (const auto& p : poses) values.push_back(p.data());
    values.push_back(identity.data());  // T_b_r = I: the T_w_r above are the body poses
    const double t_d = 0.0;
    values.push_back(&t_d);
    double r = 0.0;
    REQUIRE(factor->evaluate(values.data(), &r, nullptr));
    r_all.push_back(r);
  }
  std::sort(r_all.begin(), r_all.end());
  const double median = r_all[r_all.size() / 2];
  INFO("median whitened BA residual at the true poses: " << median);
  CHECK(median < 3.0);
}
