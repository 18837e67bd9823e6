#include "lidar/keyframe_map.h"

#include <stdexcept>
#include <string>

#include "lidar/voxel_grid.h"

namespace balins {

KeyframeMap::KeyframeMap(const KeyframeMapOptions& options) : options_(options) {
  if (!(options.voxel_size > 0.0)) {
    throw std::invalid_argument("KeyframeMapOptions.voxel_size must be > 0, got " +
                                std::to_string(options.voxel_size));
  }
  if (options.kd_leaf_size < 1) {
    throw std::invalid_argument("KeyframeMapOptions.kd_leaf_size must be >= 1, got " +
                                std::to_string(options.kd_leaf_size));
  }
}
KeyframeMap::~KeyframeMap() = default;
KeyframeMap::KeyframeMap(KeyframeMap&& other) noexcept
    : options_(other.options_),
      pending_(std::move(other.pending_)),
      tree_(std::move(other.tree_)),
      built_(other.built_) {
  other.built_ = false;
}
KeyframeMap& KeyframeMap::operator=(KeyframeMap&& other) noexcept {
  if (this != &other) {
    options_ = other.options_;
    pending_ = std::move(other.pending_);
    tree_ = std::move(other.tree_);
    built_ = other.built_;
    other.built_ = false;
  }
  return *this;
}

void KeyframeMap::addPoints(const std::vector<Eigen::Vector3d>& points_rf, const Eigen::Isometry3d& T_rk_rf) {
  pending_.reserve(pending_.size() + points_rf.size());
  for (const Eigen::Vector3d& p : points_rf) {
    if (p.allFinite()) pending_.push_back(T_rk_rf * p);
  }
}

void KeyframeMap::addFrame(const LidarFrame& frame, const Eigen::Isometry3d& T_rk_rf) {
  pending_.reserve(pending_.size() + frame.points.size());
  for (const LidarPoint& p : frame.points) {
    if (p.p.allFinite()) pending_.push_back(T_rk_rf * p.p);
  }
}

void KeyframeMap::build() {
  std::vector<Eigen::Vector3d> all = std::move(pending_);
  pending_.clear();
  all.insert(all.end(), tree_.points().begin(), tree_.points().end());
  // The tree keeps the points in its leaf order: indices from nearest() are
  // indices into points().
  tree_ = KdTree3d(voxelDownsample(all, options_.voxel_size), options_.kd_leaf_size);
  built_ = true;
}

int KeyframeMap::nearest(const Eigen::Vector3d& q, int k, double max_distance, std::uint32_t* indices,
                         double* squared_distances) const {
  if (!built_) throw std::logic_error("KeyframeMap::nearest called before build()");
  if (k <= 0) return 0;
  return tree_.nearest(q, k, max_distance * max_distance, indices, squared_distances);  // checks k <= kMaxK
}

std::vector<Eigen::Vector3d> selectQueryPoints(const LidarFrame& frame, const QueryPointOptions& options) {
  if (options.point_filter_num < 1) {
    throw std::invalid_argument("QueryPointOptions.point_filter_num must be >= 1, got " +
                                std::to_string(options.point_filter_num));
  }
  std::vector<Eigen::Vector3d> decimated;
  decimated.reserve(frame.points.size() / options.point_filter_num + 1);
  for (std::size_t i = 0; i < frame.points.size(); i += static_cast<std::size_t>(options.point_filter_num)) {
    decimated.push_back(frame.points[i].p);
  }
  return voxelDownsample(decimated, options.voxel_size);
}

}  // namespace balins
