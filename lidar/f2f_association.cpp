#include "lidar/f2f_association.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace balins {

void validate(const F2FAssociationOptions& o) {
  if (o.num_neighbors < 3 || o.num_neighbors > kMaxF2FNeighbors) {
    throw std::invalid_argument("F2FAssociationOptions.num_neighbors must be in [3, " +
                                std::to_string(kMaxF2FNeighbors) + "], got " + std::to_string(o.num_neighbors));
  }
  if (o.num_threads < 1) {
    throw std::invalid_argument("F2FAssociationOptions.num_threads must be >= 1, got " +
                                std::to_string(o.num_threads));
  }
  if (!(o.max_neighbor_distance > 0.0)) {
    throw std::invalid_argument("F2FAssociationOptions.max_neighbor_distance must be > 0, got " +
                                std::to_string(o.max_neighbor_distance));
  }
  if (!(o.max_neighbor_plane_distance > 0.0) || !(o.max_point_distance > 0.0) ||
      !(o.max_distance_over_sqrt_range > 0.0)) {
    throw std::invalid_argument(
        "F2FAssociationOptions: max_neighbor_plane_distance, max_point_distance and "
        "max_distance_over_sqrt_range must be > 0");
  }
}

std::string F2FStats::summary() const {
  std::ostringstream os;
  os << "f2f: queries " << queries << ", attempts " << attempts << ", accepted " << accepted << ", too few neighbours "
     << too_few_neighbors << ", degenerate " << degenerate_plane << ", thick plane " << thick_plane
     << ", point too far " << point_too_far << ", range check " << range_check << ", non-finite "
     << non_finite_query;
  return os.str();
}

F2FResult associateFrameToFrame(const std::vector<Eigen::Vector3d>& query_points_r, const Eigen::Isometry3d& T_w_rn,
                                const std::vector<F2FKeyframe>& keyframes, const F2FAssociationOptions& options) {
  validate(options);
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    if (!keyframes[k].map || !keyframes[k].map->isBuilt()) {
      throw std::invalid_argument("associateFrameToFrame: keyframe " + std::to_string(k) + " (id " +
                                  std::to_string(keyframes[k].id) + ") has no built map");
    }
  }
  const int K = options.num_neighbors;
  // T_rk_rn = T_w_rk^-1 T_w_rn for every keyframe, once.
  std::vector<Eigen::Isometry3d> T_rk_rn;
  T_rk_rn.reserve(keyframes.size());
  for (const F2FKeyframe& kf : keyframes) T_rk_rn.push_back(kf.T_w_r.inverse() * T_w_rn);

  F2FResult result;
  F2FStats& s = result.stats;
  const std::size_t num_queries = query_points_r.size();
  s.queries = num_queries;
  std::vector<double> sqrt_range(num_queries);
  std::vector<char> finite(num_queries);
  for (std::size_t qi = 0; qi < num_queries; ++qi) {
    const double range = query_points_r[qi].norm();
    finite[qi] = std::isfinite(range);
    sqrt_range[qi] = finite[qi] ? std::sqrt(range) : 0.0;
  }
  for (std::size_t qi = 0; qi < num_queries; ++qi) s.non_finite_query += !finite[qi];

  // Keyframe-major: one kd-tree stays in cache while all queries use it; the
  // accepted associations are regrouped by query at the end. Keyframes are
  // independent, so they may be split across threads (each with its own
  // output and counters, merged below). The per-keyframe lists hold compact
  // records (map point indices, not coordinates): the full associations are
  // written once, already grouped, so the ~330-byte records are neither
  // default-constructed nor copied twice (that memory traffic cost as much
  // as the plane fits).
  struct Accepted {
    std::uint32_t query;
    std::int32_t neighbor[kMaxF2FNeighbors];
    double squared_distance[kMaxF2FNeighbors];
    Plane plane;
    double thickness;
    double distance;
  };
  std::vector<std::vector<Accepted>> per_keyframe(keyframes.size());
  auto associateKeyframe = [&](std::size_t k, F2FStats& st) {
    Accepted c;
    Eigen::Vector3d neighbors[kMaxF2FNeighbors];
    const KeyframeMap& map = *keyframes[k].map;
    const std::vector<Eigen::Vector3d>& map_points = map.points();
    std::vector<Accepted>& accepted = per_keyframe[k];
    accepted.reserve(num_queries);
    for (std::size_t qi = 0; qi < num_queries; ++qi) {
      if (!finite[qi]) continue;
      ++st.attempts;
      const Eigen::Vector3d q_k = T_rk_rn[k] * query_points_r[qi];
      // 1. k neighbours, the k-th closer than the gate.
      const int found = map.nearest(q_k, K, options.max_neighbor_distance, c.neighbor, c.squared_distance);
      if (found < K) {
        ++st.too_few_neighbors;
        continue;
      }
      for (int j = 0; j < K; ++j) neighbors[j] = map_points[c.neighbor[j]];
      // 2. plane fit (FF-LINS: A m = -1 in the keyframe's LiDAR frame; the
      // sensor centre, the origin, does not lie on a plane it sees).
      const PlaneFitResult fit =
          fitPlane(neighbors, K, PlaneFitMethod::kAlgebraic, Eigen::Vector3d::Zero(), options.plane_fit);
      if (!fit.ok()) {
        ++st.degenerate_plane;
        continue;
      }
      // 3. every neighbour close to the plane.
      bool thin = true;
      for (int j = 0; j < K && thin; ++j) {
        thin = std::abs(fit.plane.distance(neighbors[j])) <= options.max_neighbor_plane_distance;
      }
      if (!thin) {
        ++st.thick_plane;
        continue;
      }
      // 4. the projected query point close to the plane, relative to its range too.
      const double distance = fit.plane.distance(q_k);
      if (!(std::abs(distance) < options.max_point_distance)) {
        ++st.point_too_far;
        continue;
      }
      if (!(std::abs(distance) < options.max_distance_over_sqrt_range * sqrt_range[qi])) {
        ++st.range_check;
        continue;
      }
      c.query = static_cast<std::uint32_t>(qi);
      c.plane = fit.plane;
      c.thickness = fit.thickness;
      c.distance = distance;
      accepted.push_back(c);
      ++st.accepted;
    }
  };
  const std::size_t num_threads =
      std::min<std::size_t>(static_cast<std::size_t>(options.num_threads), std::max<std::size_t>(1, keyframes.size()));
  std::vector<F2FStats> thread_stats(num_threads);
  auto worker = [&](std::size_t t) {
    for (std::size_t k = t; k < keyframes.size(); k += num_threads) associateKeyframe(k, thread_stats[t]);
  };
  if (num_threads == 1) {
    worker(0);
  } else {
    std::vector<std::thread> threads;
    for (std::size_t t = 1; t < num_threads; ++t) threads.emplace_back(worker, t);
    worker(0);
    for (auto& th : threads) th.join();
  }
  for (const F2FStats& st : thread_stats) {
    s.attempts += st.attempts;
    s.too_few_neighbors += st.too_few_neighbors;
    s.degenerate_plane += st.degenerate_plane;
    s.thick_plane += st.thick_plane;
    s.point_too_far += st.point_too_far;
    s.range_check += st.range_check;
    s.accepted += st.accepted;
  }
  // Group by query (keyframes in the given order within a query): each
  // per-keyframe list is ascending in query, so a K-way merge by cursors.
  result.query_begin.resize(num_queries + 1);
  result.associations.reserve(s.accepted);
  std::vector<std::size_t> cursor(keyframes.size(), 0);
  for (std::size_t qi = 0; qi < num_queries; ++qi) {
    result.query_begin[qi] = result.associations.size();
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      const std::vector<Accepted>& accepted = per_keyframe[k];
      if (cursor[k] == accepted.size() || accepted[cursor[k]].query != qi) continue;
      const Accepted& c = accepted[cursor[k]++];
      const std::vector<Eigen::Vector3d>& map_points = keyframes[k].map->points();
      result.associations.emplace_back();
      F2FAssociation& a = result.associations.back();
      a.query = static_cast<int>(qi);
      a.keyframe = keyframes[k].id;
      a.num_neighbors = K;
      for (int j = 0; j < K; ++j) {
        a.neighbors_r[j] = map_points[c.neighbor[j]];
        a.neighbor_distances[j] = std::sqrt(c.squared_distance[j]);
      }
      a.plane_r = c.plane;
      a.plane_thickness = c.thickness;
      a.point_distance = c.distance;
    }
  }
  result.query_begin[num_queries] = result.associations.size();
  return result;
}

}  // namespace balins
