#include "lidar/kd_tree.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include <nanoflann.hpp>

// nanoflann 1.3/1.4 expose the built tree (root_node, vAcc, Node) as public
// members; later versions renamed them. With another version the search is
// nanoflann's own knnSearch (same neighbours, slower). Define
// BALINS_FLAT_KD_TREE=0 to build that path here.
#ifndef BALINS_FLAT_KD_TREE
#if defined(NANOFLANN_VERSION) && NANOFLANN_VERSION >= 0x130 && NANOFLANN_VERSION < 0x150
#define BALINS_FLAT_KD_TREE 1
#else
#define BALINS_FLAT_KD_TREE 0
#endif
#endif

namespace balins {
namespace {

// nanoflann dataset adaptor over double points (the split values are then
// exact bounds of the coordinates searched).
struct PointCloud {
  const Eigen::Vector3d* points;
  std::size_t count;
  std::size_t kdtree_get_point_count() const { return count; }
  double kdtree_get_pt(std::size_t index, std::size_t dim) const { return points[index][dim]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};
using NanoflannTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                          PointCloud, 3, std::uint32_t>;

// A candidate neighbour as one 64-bit key: the bits of its squared distance
// rounded to float (non-negative, so its IEEE bit pattern orders as its
// value) above its index. Keeping the k smallest keys then needs no
// data-dependent branch (see walk()).
std::uint64_t candidateKey(double squared_distance, std::uint32_t index) {
  const auto rounded = static_cast<float>(squared_distance);
  std::uint32_t bits;
  std::memcpy(&bits, &rounded, sizeof bits);
  return (static_cast<std::uint64_t>(bits) << 32) | index;
}
float keyDistance(std::uint64_t key) {
  const auto bits = static_cast<std::uint32_t>(key >> 32);
  float squared_distance;
  std::memcpy(&squared_distance, &bits, sizeof squared_distance);
  return squared_distance;
}
constexpr std::uint32_t kNoIndex = 0xFFFFFFFFu;
// A key's distance d_f = fl(d) is within 2^-24 d of d: d <= d_f (1 + 2^-23).
// Subtrees are pruned against d_f times this, so rounding never prunes a
// subtree that holds a nearer point.
constexpr double kKeyRoundUp = 1.0 + 1.0 / (1 << 23);

}  // namespace

// Over KdTree3d::points_, whose buffer stays put when the tree is moved.
struct KdTree3d::Fallback {
  PointCloud cloud;  // before tree: the tree refers to it
  NanoflannTree tree;
  Fallback(const std::vector<Eigen::Vector3d>& points, int leaf_size)
      : cloud{points.data(), points.size()},
        tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size))) {}
};

KdTree3d::KdTree3d() = default;
KdTree3d::~KdTree3d() = default;
KdTree3d::KdTree3d(KdTree3d&&) noexcept = default;
KdTree3d& KdTree3d::operator=(KdTree3d&&) noexcept = default;

KdTree3d::KdTree3d(const std::vector<Eigen::Vector3d>& points, int leaf_size) {
  if (leaf_size < 1) throw std::invalid_argument("KdTree3d: leaf_size must be >= 1, got " + std::to_string(leaf_size));
  if (points.size() >= kNoIndex) {
    throw std::invalid_argument("KdTree3d: " + std::to_string(points.size()) + " points, at most 2^32 - 2");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw std::invalid_argument("KdTree3d: point " + std::to_string(i) + " is not finite");
    if (!(points[i].cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
      throw std::invalid_argument("KdTree3d: point " + std::to_string(i) + " is farther than 1e15 m from the origin");
    }
  }
  if (points.empty()) return;

#if BALINS_FLAT_KD_TREE
  const PointCloud cloud{points.data(), points.size()};
  const NanoflannTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size)));
  // Points in the tree's leaf order (vAcc: tree position -> input index), so
  // a leaf's points are one contiguous run.
  points_.resize(points.size());
  for (int a = 0; a < 3; ++a) box_low_[a] = box_high_[a] = points[0][a];
  for (std::size_t i = 0; i < points_.size(); ++i) {
    points_[i] = points[tree.vAcc[i]];
    for (int a = 0; a < 3; ++a) {
      box_low_[a] = std::min(box_low_[a], points_[i][a]);
      box_high_[a] = std::max(box_high_[a], points_[i][a]);
    }
  }
  // Depth-first copy of the nodes: a node's first child is the next node,
  // its second child is patched in when it is reached.
  struct ToCopy {
    const NanoflannTree::Node* node;
    std::int64_t parent;  // the node whose second child this is, or -1
    int depth;
  };
  std::vector<ToCopy> stack = {{tree.root_node, -1, 1}};
  while (!stack.empty()) {
    const ToCopy c = stack.back();
    stack.pop_back();
    const auto index = static_cast<std::uint32_t>(nodes_.size());
    if (c.parent >= 0) nodes_[static_cast<std::size_t>(c.parent)].second_child = index;
    depth_ = std::max(depth_, c.depth);
    Node node{};
    if (c.node->child1 == nullptr && c.node->child2 == nullptr) {
      node.dim = -1;
      node.leaf.begin = static_cast<std::uint32_t>(c.node->node_type.lr.left);
      node.leaf.end = static_cast<std::uint32_t>(c.node->node_type.lr.right);
      nodes_.push_back(node);
      continue;
    }
    node.dim = c.node->node_type.sub.divfeat;
    node.split.low = c.node->node_type.sub.divlow;
    node.split.high = c.node->node_type.sub.divhigh;
    nodes_.push_back(node);
    stack.push_back({c.node->child2, index, c.depth + 1});
    stack.push_back({c.node->child1, -1, c.depth + 1});
  }
#else
  points_ = points;
  for (int a = 0; a < 3; ++a) {
    box_low_[a] = points_[0][a];
    box_high_[a] = points_[0][a];
    for (const Eigen::Vector3d& p : points_) {
      box_low_[a] = std::min(box_low_[a], p[a]);
      box_high_[a] = std::max(box_high_[a], p[a]);
    }
  }
  fallback_ = std::make_unique<Fallback>(points_, leaf_size);
#endif
}

// nanoflann's k-NN search (KDTreeSingleIndexAdaptor::searchLevel with eps =
// 0), on the flat tree. A subtree is visited when its lower bound on the
// squared distance, mindist, is not above the current k-th distance; mindist
// is kept as nanoflann keeps it, the sum over coordinates of the squared
// offsets of the query from the gaps crossed on the way down (one per
// coordinate, the latest). The query's side of each gap is visited first.
//
// What differs from nanoflann, measured with bench_association (5-NN, 10 maps
// of 26k points, leaves of <= 20 points; a search visits ~21 nodes, 4
// leaves and 37 points):
//  - the k best are kept as k sorted 64-bit keys (candidateKey): a new
//    point passes through them as a min/max pair per slot, with no branch.
//    nanoflann's result set shifts entries in a loop whose length depends on
//    the data, mispredicted for most of the points scanned: this alone cut
//    the search time by a third (8.7 -> 5.6 ms in one process);
//  - the recursion becomes a loop over an explicit stack of deferred
//    subtrees (each with its mindist and offsets), on 24-byte nodes in one
//    array;
//  - one array of double points serves the search and its callers (the
//    association reads the neighbours' coordinates next): with a float copy
//    for the search, reading the double coordinates afterwards missed the
//    cache once per neighbour (a quarter of the search's time).
// Tried without gain (A/B in one process): skipping the push of subtrees
// already beyond the k-th distance, tight leaf boxes checked before a
// leaf's scan, a bit mask of the points below the k-th distance, prefetching
// deferred nodes, 16-byte nodes with float bounds, float points, two
// searches interleaved, leaf sizes 4-40, the queries in Morton order, a
// branch-free descent (the side picked by index or mask: 10-15 % slower, as
// each level then waits for the previous one instead of being predicted),
// a distance check before the merge outside the first leaf, and the
// distances and keys of two points at a time with SSE2 intrinsics (11 %
// slower).
double KdTree3d::boxOffsets(const Eigen::Vector3d& q, double* offset) const {
  double sum = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double e = std::max({box_low_[a] - q[a], q[a] - box_high_[a], 0.0});
    offset[a] = e * e;
    sum += offset[a];
  }
  return sum;
}

template <int kFixed>
void KdTree3d::walk(const Eigen::Vector3d& q, int k_runtime, std::uint64_t* keys) const {
  const int k = kFixed > 0 ? kFixed : k_runtime;
  struct Deferred {
    std::uint32_t node;
    double mindist;
    double offset[3];
  };
  // At most one deferred subtree per level of the current path.
  Deferred local[64];
  std::vector<Deferred> large;
  Deferred* stack = local;
  if (depth_ >= 64) {
    large.resize(static_cast<std::size_t>(depth_) + 1);
    stack = large.data();
  }
  int size = 1;
  Deferred& root = stack[0];
  root.node = 0;
  root.mindist = boxOffsets(q, root.offset);
  const Node* nodes = nodes_.data();
  const Eigen::Vector3d* points = points_.data();
  const double qx = q.x(), qy = q.y(), qz = q.z();
  while (size > 0) {
    // The popped entry is read field by field, and each field of a pushed
    // one is written once: the entries popped first were pushed just
    // before, and a copy of the whole struct compiled to 16-byte loads
    // spanning several smaller stores still in flight, which the CPU cannot
    // forward from (a stall per pop: the search took ~1.06x as long, A/B in
    // one process).
    --size;
    const double mindist = stack[size].mindist;
    if (mindist > kKeyRoundUp * keyDistance(keys[k - 1])) continue;
    std::uint32_t n = stack[size].node;
    const double offset[3] = {stack[size].offset[0], stack[size].offset[1], stack[size].offset[2]};
    while (nodes[n].dim >= 0) {
      const Node& node = nodes[n];
      const int dim = node.dim;
      const double v = q[dim];
      const bool first_child_first = (v - node.split.low) + (v - node.split.high) < 0;
      const double cut = first_child_first ? (v - node.split.high) * (v - node.split.high)
                                           : (v - node.split.low) * (v - node.split.low);
      Deferred& other = stack[size++];
      other.node = first_child_first ? node.second_child : n + 1;
      other.mindist = mindist + cut - offset[dim];
      other.offset[0] = dim == 0 ? cut : offset[0];
      other.offset[1] = dim == 1 ? cut : offset[1];
      other.offset[2] = dim == 2 ? cut : offset[2];
      n = first_child_first ? n + 1 : node.second_child;
    }
    const Node& leaf = nodes[n];
    for (std::uint32_t i = leaf.leaf.begin; i < leaf.leaf.end; ++i) {
      // (scalar: Eigen's squaredNorm of a 3-vector difference took twice the instructions)
      const double dx = points[i].x() - qx, dy = points[i].y() - qy, dz = points[i].z() - qz;
      std::uint64_t key = candidateKey(dx * dx + dy * dy + dz * dz, i);
      for (int j = 0; j < k; ++j) {  // written as selects: GCC then emits cmov, not branches
        const bool smaller = key < keys[j];
        const std::uint64_t low = smaller ? key : keys[j];
        const std::uint64_t high = smaller ? keys[j] : key;
        keys[j] = low;
        key = high;
      }
    }
  }
}

int KdTree3d::nearest(const Eigen::Vector3d& q, int k, double max_squared_distance, std::uint32_t* indices,
                      double* squared_distances) const {
  if (k < 1 || k > kMaxK) {
    throw std::invalid_argument("KdTree3d::nearest: k must be in [1, " + std::to_string(kMaxK) + "], got " +
                                std::to_string(k));
  }
  if (points_.empty() || !q.allFinite() || !(max_squared_distance > 0.0)) return 0;
  if (!(q.cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
    // Beyond the float-safe range: exact only when the gate excludes every
    // point (the usual case: a query from a diverged pose).
    double offset[3];
    if (boxOffsets(q, offset) >= max_squared_distance) return 0;
    throw std::invalid_argument("KdTree3d::nearest: the query is farther than 1e15 m from the origin and the gate "
                                "reaches the points");
  }
  std::uint32_t found[kMaxK];
  int count = 0;
  if (fallback_) {
    double unused[kMaxK];
    count = static_cast<int>(fallback_->tree.knnSearch(q.data(), static_cast<std::size_t>(k), found, unused));
  } else {
    // Empty slots hold the gate (rounded up, so nothing below it is refused
    // here; the exact gate is applied below).
    std::uint64_t keys[kMaxK];
    std::fill(keys, keys + k, candidateKey(max_squared_distance * kKeyRoundUp, kNoIndex));
    if (k == 5) {  // the association's k: the slot loop unrolled
      walk<5>(q, k, keys);
    } else {
      walk<0>(q, k, keys);
    }
    for (; count < k && static_cast<std::uint32_t>(keys[count]) != kNoIndex; ++count) {
      found[count] = static_cast<std::uint32_t>(keys[count]);
    }
  }
  // The exact distances, the gate, and the order by them (float rounding
  // may have swapped near-ties).
  int kept = 0;
  for (int i = 0; i < count; ++i) {
    const double d2 = (points_[found[i]] - q).squaredNorm();
    if (!(d2 < max_squared_distance)) continue;
    int j = kept++;
    for (; j > 0 && squared_distances[j - 1] > d2; --j) {
      squared_distances[j] = squared_distances[j - 1];
      indices[j] = indices[j - 1];
    }
    squared_distances[j] = d2;
    indices[j] = found[i];
  }
  return kept;
}

}  // namespace balins
