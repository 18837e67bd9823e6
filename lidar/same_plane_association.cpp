#include "lidar/same_plane_association.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace balins {

const char* toString(SamePlaneSelection selection) {
  switch (selection) {
    case SamePlaneSelection::kNearest: return "nearest";
    case SamePlaneSelection::kSecond: return "second";
    case SamePlaneSelection::kMiddle: return "middle";
    case SamePlaneSelection::kFurthest: return "furthest";
  }
  return "unknown";
}

int selectionRank(SamePlaneSelection selection, int num_neighbors) {
  switch (selection) {
    case SamePlaneSelection::kNearest: return 0;
    case SamePlaneSelection::kSecond: return 1;
    case SamePlaneSelection::kMiddle: return num_neighbors / 2;
    case SamePlaneSelection::kFurthest: return num_neighbors - 1;
  }
  return 0;
}

const char* toString(CovarianceMode mode) {
  return mode == CovarianceMode::kAdaptive ? "adaptive" : "fixed";
}

void validate(const SamePlaneOptions& o) {
  if (!(o.sigma_eps > 0.0)) {
    throw std::invalid_argument("SamePlaneOptions.sigma_eps must be > 0 m, got " + std::to_string(o.sigma_eps));
  }
  if (!(o.min_sigma_eps >= 0.0)) {
    throw std::invalid_argument("SamePlaneOptions.min_sigma_eps must be >= 0 m, got " +
                                std::to_string(o.min_sigma_eps));
  }
  if (!(o.outlier_sigmas > 0.0)) {
    throw std::invalid_argument("SamePlaneOptions.outlier_sigmas must be > 0, got " +
                                std::to_string(o.outlier_sigmas));
  }
  if (o.min_points < 3) {
    throw std::invalid_argument("SamePlaneOptions.min_points must be >= 3 (a plane needs 3 points), got " +
                                std::to_string(o.min_points));
  }
}

std::string SamePlaneStats::summary() const {
  std::ostringstream os;
  os << "same-plane: queries " << queries << ", accepted " << accepted << ", too few keyframes " << too_few_keyframes
     << ", degenerate " << degenerate_plane << ", outliers removed " << outliers_removed
     << ", query point outlier " << query_point_outlier << ", too few after culling " << too_few_after_culling;
  return os.str();
}

double covarianceFromSigmaEps(double sigma_eps) {
  const double s2 = sigma_eps * sigma_eps;
  return 2.0 * s2 * s2;  // eq. (7)
}

// eq. (7) inverted; two square roots cost a fraction of pow(x, 1/4), once
// per query.
double sigmaEpsFromCovariance(double covariance) { return std::sqrt(std::sqrt(0.5 * covariance)); }

double adaptiveCovariance(const std::vector<SamePlanePoint>& points, int newest_id) {
  double sum = 0.0;
  int count = 0;
  for (const SamePlanePoint& p : points) {
    if (p.keyframe == newest_id) continue;  // Gamma_n does not exist (eq. 14: i != n)
    sum += p.plane_thickness * p.plane_thickness;
    ++count;
  }
  return count > 0 ? sum / count : 0.0;  // eq. (14), N - 1 = count
}

namespace {

// sigma_eps from the thicknesses of points[0 .. size-2] (the last is the query point).
double neighbourhoodSigma(const std::vector<SamePlanePoint>& points, int num_neighbors,
                          const SamePlaneOptions& options) {
  if (num_neighbors <= 3) {
    throw std::invalid_argument("sigmaEpsFromNeighbourhoods: needs more than 3 neighbours per F2F fit, got " +
                                std::to_string(num_neighbors));
  }
  if (options.covariance == CovarianceMode::kFixed) return options.sigma_eps;
  double sum = 0.0;
  const std::size_t count = points.empty() ? 0 : points.size() - 1;  // not the query point
  for (std::size_t i = 0; i < count; ++i) sum += points[i].plane_thickness;
  const double mean_gamma = count > 0 ? sum / static_cast<double>(count) : 0.0;
  const double k = num_neighbors;
  return std::max(std::sqrt(k / (k - 3.0) * mean_gamma), options.min_sigma_eps);  // E[Gamma_K] = (K-3)/K sigma^2
}

}  // namespace

double sigmaEpsFromNeighbourhoods(const SamePlaneMeasurement& measurement, int num_neighbors,
                                  const SamePlaneOptions& options) {
  return neighbourhoodSigma(measurement.points, num_neighbors, options);
}

namespace {

double measurementCovariance(const std::vector<SamePlanePoint>& points, int newest_id, const SamePlaneOptions& o) {
  if (o.covariance == CovarianceMode::kFixed) return covarianceFromSigmaEps(o.sigma_eps);
  const double adaptive = adaptiveCovariance(points, newest_id);
  // Floor: perfect (simulated, noise-free) planes would give infinite weight.
  return std::max(adaptive, covarianceFromSigmaEps(o.min_sigma_eps));
}

}  // namespace

std::vector<SamePlaneMeasurement> associateSamePlanePoints(const F2FResult& f2f,
                                                           const std::vector<Eigen::Vector3d>& query_points_r,
                                                           int newest_id, const Eigen::Isometry3d& T_w_rn,
                                                           const std::vector<F2FKeyframe>& keyframes,
                                                           const SamePlaneOptions& options,
                                                           const SamePlaneCulling& culling, SamePlaneStats* stats) {
  validate(options);
  if (f2f.query_begin.size() != query_points_r.size() + 1) {
    throw std::invalid_argument("associateSamePlanePoints: F2F result is for " +
                                std::to_string(f2f.query_begin.empty() ? 0 : f2f.query_begin.size() - 1) +
                                " query points, got " + std::to_string(query_points_r.size()));
  }
  if (f2f.by_query.size() != f2f.associations.size() || f2f.query_begin.back() != f2f.by_query.size()) {
    throw std::invalid_argument("associateSamePlanePoints: F2F result's by_query index (" +
                                std::to_string(f2f.by_query.size()) + " entries) does not cover its " +
                                std::to_string(f2f.associations.size()) + " associations");
  }
  for (const F2FKeyframe& kf : keyframes) {
    if (kf.id == newest_id) {
      throw std::invalid_argument("associateSamePlanePoints: newest keyframe id " + std::to_string(newest_id) +
                                  " is also among the searched keyframes");
    }
  }
  // The association's keyframe and neighbour, checked against the list (the
  // F2F result must come from associateFrameToFrame on these keyframes).
  auto neighborOf = [&](const F2FAssociation& f, int rank) -> const Eigen::Vector3d& {
    const bool listed = f.keyframe_index >= 0 && static_cast<std::size_t>(f.keyframe_index) < keyframes.size() &&
                        keyframes[static_cast<std::size_t>(f.keyframe_index)].id == f.keyframe;
    if (!listed) {
      throw std::invalid_argument("associateSamePlanePoints: F2F association to keyframe id " +
                                  std::to_string(f.keyframe) + " at list position " +
                                  std::to_string(f.keyframe_index) + ", which is not in the keyframes given");
    }
    const KeyframeMap* map = keyframes[static_cast<std::size_t>(f.keyframe_index)].map;
    if (map == nullptr || f.neighbor_indices[rank] >= map->points().size()) {
      throw std::invalid_argument("associateSamePlanePoints: F2F association to keyframe id " +
                                  std::to_string(f.keyframe) + ": neighbour index " +
                                  std::to_string(f.neighbor_indices[rank]) + " is not a point of its map");
    }
    return neighborPoint(f, keyframes, rank);
  };

  SamePlaneStats s;
  std::vector<SamePlaneMeasurement> measurements;
  std::vector<SamePlanePoint> points;
  std::vector<Eigen::Vector3d> points_w;
  const Eigen::Vector3d origin_w = T_w_rn.translation();  // the newest LiDAR centre: not on the plane it saw
  for (std::size_t qi = 0; qi < query_points_r.size(); ++qi) {
    const std::size_t begin = f2f.query_begin[qi], end = f2f.query_begin[qi + 1];
    if (begin == end) continue;
    ++s.queries;
    if (static_cast<int>(end - begin) + 1 < options.min_points) {
      ++s.too_few_keyframes;
      continue;
    }
    // 1.-2. one neighbour per keyframe of the chosen rank, and the query point last; eq. (8).
    points.clear();
    points_w.clear();
    for (std::size_t j = begin; j < end; ++j) {
      if (f2f.by_query[j] >= f2f.associations.size()) {
        throw std::invalid_argument("associateSamePlanePoints: F2F by_query[" + std::to_string(j) + "] = " +
                                    std::to_string(f2f.by_query[j]) + " is beyond its " +
                                    std::to_string(f2f.associations.size()) + " associations");
      }
      const F2FAssociation& f = f2f.associations[f2f.by_query[j]];
      if (f.num_neighbors < 1 || f.num_neighbors > kMaxF2FNeighbors) {
        throw std::invalid_argument("associateSamePlanePoints: F2F association with " +
                                    std::to_string(f.num_neighbors) + " neighbours");
      }
      const int rank = selectionRank(options.selection, f.num_neighbors);
      const Eigen::Vector3d& p_r = neighborOf(f, rank);
      points.push_back({f.keyframe, p_r, f.plane_thickness});
      points_w.push_back(keyframes[static_cast<std::size_t>(f.keyframe_index)].T_w_r * p_r);
    }
    points.push_back({newest_id, query_points_r[qi], 0.0});
    points_w.push_back(T_w_rn * query_points_r[qi]);

    // 3. the culling bound: eq. (7) from the covariance (paper), or the
    // points' noise (plane landmarks).
    const int num_neighbors = f2f.associations[f2f.by_query[begin]].num_neighbors;
    const double bound =
        options.outlier_sigmas * (culling.landmark_rule ? neighbourhoodSigma(points, num_neighbors, options)
                                                        : sigmaEpsFromCovariance(
                                                              measurementCovariance(points, newest_id, options)));

    // 4. fit, drop the worst point while it is beyond the bound; the fit and
    // the candidates are every point, or (landmark rule) all but the query.
    PlaneFitResult fit;
    bool rejected = false;
    while (true) {
      const std::size_t judged = culling.landmark_rule ? points_w.size() - 1 : points_w.size();
      fit = fitPlane(points_w.data(), static_cast<int>(judged), culling.method, origin_w, culling.options);
      if (!fit.ok()) {
        ++s.degenerate_plane;
        rejected = true;
        break;
      }
      std::size_t worst = 0;
      double worst_distance = -1.0;
      for (std::size_t i = 0; i < judged; ++i) {
        const double e = std::abs(fit.plane.distance(points_w[i]));
        if (e > worst_distance) {
          worst_distance = e;
          worst = i;
        }
      }
      if (worst_distance <= bound) break;
      ++s.outliers_removed;
      if (worst + 1 == points.size()) {  // the query point itself
        ++s.query_point_outlier;
        rejected = true;
        break;
      }
      points.erase(points.begin() + static_cast<std::ptrdiff_t>(worst));
      points_w.erase(points_w.begin() + static_cast<std::ptrdiff_t>(worst));
      if (static_cast<int>(points.size()) < options.min_points) {
        ++s.too_few_after_culling;
        rejected = true;
        break;
      }
    }
    if (rejected) continue;

    // 5. accepted; Sigma^R from the keyframes that are left.
    SamePlaneMeasurement m;
    m.query = static_cast<int>(qi);
    m.points = points;
    m.covariance = measurementCovariance(points, newest_id, options);
    m.sigma_gamma = std::sqrt(m.covariance);
    m.plane_w = fit.plane;
    m.plane_thickness = fit.thickness;
    measurements.push_back(std::move(m));
    ++s.accepted;
  }
  if (stats) {
    stats->queries += s.queries;
    stats->too_few_keyframes += s.too_few_keyframes;
    stats->degenerate_plane += s.degenerate_plane;
    stats->outliers_removed += s.outliers_removed;
    stats->query_point_outlier += s.query_point_outlier;
    stats->too_few_after_culling += s.too_few_after_culling;
    stats->accepted += s.accepted;
  }
  return measurements;
}

}  // namespace balins
