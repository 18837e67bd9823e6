#include "lidar/keyframe_map.h"

#include <limits>
#include <stdexcept>

#include <nanoflann.hpp>

#include "lidar/voxel_grid.h"

namespace balins {
namespace {

// nanoflann dataset adaptor over a float copy of the map's points: half the
// memory traffic of doubles (a 30k-point map then fits in L2). Float
// coordinates resolve ~1e-5 m at 100 m, far below the 0.5 m voxels; the
// distances returned are recomputed in double.
struct PointCloudAdaptor {
  std::vector<Eigen::Vector3f> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t index, std::size_t dim) const { return points[index][dim]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};

// k-nearest result set whose initial search radius is max_distance (the
// KNNResultSet of nanoflann starts at infinity): subtrees farther than the
// gate are never visited, which makes queries without neighbours cheap.
class BoundedKnnResultSet {
 public:
  using DistanceType = float;
  BoundedKnnResultSet(int capacity, float max_squared_distance, std::uint32_t* indices, float* distances)
      : capacity_(capacity), indices_(indices), distances_(distances) {
    distances_[capacity_ - 1] = max_squared_distance;
  }
  int size() const { return count_; }
  bool full() const { return count_ == capacity_; }
  float worstDist() const { return distances_[capacity_ - 1]; }
  bool addPoint(float distance, std::uint32_t index) {
    int i = count_;
    for (; i > 0 && distances_[i - 1] > distance; --i) {
      if (i < capacity_) {
        distances_[i] = distances_[i - 1];
        indices_[i] = indices_[i - 1];
      }
    }
    if (i < capacity_) {
      distances_[i] = distance;
      indices_[i] = index;
    }
    if (count_ < capacity_) ++count_;
    return true;
  }

 private:
  int capacity_;
  int count_ = 0;
  std::uint32_t* indices_;
  float* distances_;
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloudAdaptor>,
                                                   PointCloudAdaptor, 3, std::uint32_t>;

// nanoflann 1.3/1.4 expose the built tree (root_node, root_bbox, vAcc, Node)
// as public members; 1.5 renamed them. With them, build() stores the points
// in the tree's leaf order and the search below walks the tree itself; with
// another version, the stock findNeighbors is used on the Morton-ordered
// points. Both give the same neighbours in the same order (the walk is the
// same algorithm in the same float arithmetic).
#if defined(NANOFLANN_VERSION) && NANOFLANN_VERSION >= 0x130 && NANOFLANN_VERSION < 0x150
#define BALINS_OWN_KD_WALK 1
#else
#define BALINS_OWN_KD_WALK 0
#endif

#if BALINS_OWN_KD_WALK
// The k-NN walk of nanoflann's KDTreeSingleIndexAdaptor::searchLevel (eps =
// 0), step for step: descend into the child on the query's side first, then
// visit the other child when its incrementally updated box distance
// mindistsq is <= the current k-th distance; in a leaf, every point closer
// than the k-th distance at the leaf's entry goes to the result set. The
// differences are only in the memory layout: the points are in leaf order,
// so a leaf is one contiguous run of floats, read without the index
// indirection (vAcc is the identity after build()). Measured on the
// association benchmark: ~8 % less time per search than findNeighbors on the
// Morton-ordered points, identical results.
using KdNode = KdTree::Node;
struct KdWalk {
  const Eigen::Vector3f* points;  // leaf order
  const float* q;
  BoundedKnnResultSet* result;
  void visit(const KdNode* node, float mindistsq, float* dists) const {
    if (node->child1 == nullptr && node->child2 == nullptr) {
      const float worst = result->worstDist();
      const std::size_t end = node->node_type.lr.right;
      for (std::size_t i = node->node_type.lr.left; i < end; ++i) {
        const Eigen::Vector3f& p = points[i];
        const float dx = q[0] - p.x(), dy = q[1] - p.y(), dz = q[2] - p.z();
        const float d = dx * dx + dy * dy + dz * dz;  // nanoflann's L2_Simple order of operations
        if (d < worst) result->addPoint(d, static_cast<std::uint32_t>(i));
      }
      return;
    }
    const int dim = node->node_type.sub.divfeat;
    const float val = q[dim];
    const float low = node->node_type.sub.divlow, high = node->node_type.sub.divhigh;
    const bool first_is_child1 = (val - low) + (val - high) < 0;
    const KdNode* best = first_is_child1 ? node->child1 : node->child2;
    const KdNode* other = first_is_child1 ? node->child2 : node->child1;
    const float cut = first_is_child1 ? (val - high) * (val - high) : (val - low) * (val - low);
    visit(best, mindistsq, dists);
    const float saved = dists[dim];
    mindistsq = mindistsq + cut - saved;
    dists[dim] = cut;
    if (mindistsq <= result->worstDist()) visit(other, mindistsq, dists);
    dists[dim] = saved;
  }
};
#endif

}  // namespace

struct KeyframeMap::Index {
  PointCloudAdaptor adaptor;
  KdTree tree;
  static PointCloudAdaptor floatCopy(const std::vector<Eigen::Vector3d>& points) {
    PointCloudAdaptor a;
    a.points.reserve(points.size());
    for (const auto& p : points) a.points.push_back(p.cast<float>());
    return a;
  }
  Index(const std::vector<Eigen::Vector3d>& points, int leaf_size)
      : adaptor(floatCopy(points)),
        tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size))) {}
};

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
// The index owns its float copy (the tree refers to Index::adaptor, which
// stays put on the heap when the unique_ptr moves).
KeyframeMap::KeyframeMap(KeyframeMap&& other) noexcept
    : options_(other.options_),
      points_(std::move(other.points_)),
      pending_(std::move(other.pending_)),
      index_(std::move(other.index_)),
      built_(other.built_) {
  other.built_ = false;
}
KeyframeMap& KeyframeMap::operator=(KeyframeMap&& other) noexcept {
  if (this != &other) {
    options_ = other.options_;
    points_ = std::move(other.points_);
    pending_ = std::move(other.pending_);
    index_ = std::move(other.index_);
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
  all.insert(all.end(), points_.begin(), points_.end());
  index_.reset();
  points_ = voxelDownsample(all, options_.voxel_size);
  index_ = std::make_unique<Index>(points_, options_.kd_leaf_size);
#if BALINS_OWN_KD_WALK
  // Relabel the points in the tree's leaf order (vAcc, the permutation the
  // build left behind) and make vAcc the identity: every leaf is then one
  // contiguous run, in the float copy and in points_ (the double
  // recomputation of the k found points reads one or two cache lines per
  // leaf). The tree itself (node ranges, split values) is untouched, so a
  // search visits the same points in the same order as before: only the
  // indices are renamed. points() is then in leaf order, which is as
  // spatially coherent as the Morton order it replaces.
  std::vector<std::uint32_t>& order = index_->tree.vAcc;
  std::vector<Eigen::Vector3d> leaf_ordered(points_.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    leaf_ordered[i] = points_[order[i]];
    index_->adaptor.points[i] = leaf_ordered[i].cast<float>();
    order[i] = static_cast<std::uint32_t>(i);
  }
  points_ = std::move(leaf_ordered);
#endif
  built_ = true;
}

int KeyframeMap::nearest(const Eigen::Vector3d& q, int k, double max_distance, int* indices,
                         double* squared_distances) const {
  if (!built_) throw std::logic_error("KeyframeMap::nearest called before build()");
  if (k <= 0 || points_.empty() || !q.allFinite()) return 0;
  constexpr int kMaxK = 64;
  if (k > kMaxK) throw std::invalid_argument("KeyframeMap::nearest: k must be <= 64, got " + std::to_string(k));
  std::uint32_t found_indices[kMaxK];
  float found_distances[kMaxK];
  BoundedKnnResultSet result(k, static_cast<float>(max_distance * max_distance), found_indices, found_distances);
  const Eigen::Vector3f qf = q.cast<float>();
#if BALINS_OWN_KD_WALK
  // nanoflann's computeInitialDistances: the query's distance to the root box.
  float dists[3] = {0.0f, 0.0f, 0.0f};
  float mindistsq = 0.0f;
  const auto& box = index_->tree.root_bbox;
  for (int a = 0; a < 3; ++a) {
    if (qf[a] < box[a].low) dists[a] = (qf[a] - box[a].low) * (qf[a] - box[a].low);
    if (qf[a] > box[a].high) dists[a] = (qf[a] - box[a].high) * (qf[a] - box[a].high);
    mindistsq += dists[a];
  }
  // A query farther than the gate from the map's bounding box has no
  // neighbour: skip the walk (which always descends to one leaf).
  if (mindistsq > result.worstDist()) return 0;
  const KdWalk walk{index_->adaptor.points.data(), qf.data(), &result};
  walk.visit(index_->tree.root_node, mindistsq, dists);
#else
  index_->tree.findNeighbors(result, qf.data(), nanoflann::SearchParams());
#endif
  const int n = result.size();
  // Exact distances in double, re-sorted (float rounding may swap near-ties),
  // and the gate applied in double.
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    const double d2 = (points_[found_indices[i]] - q).squaredNorm();
    if (!(d2 < max_distance * max_distance)) continue;
    int j = kept++;
    for (; j > 0 && squared_distances[j - 1] > d2; --j) {
      squared_distances[j] = squared_distances[j - 1];
      indices[j] = indices[j - 1];
    }
    squared_distances[j] = d2;
    indices[j] = static_cast<int>(found_indices[i]);
  }
  return kept;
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
