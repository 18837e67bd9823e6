#include "lidar/deskew.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace balins {

double frameEndTime(const LidarFrame& frame) {
  if (frame.points.empty()) throw std::invalid_argument("frameEndTime: frame at t = " +
                                                        std::to_string(frame.timestamp) + " s has no points");
  double max_offset = -std::numeric_limits<double>::infinity();
  for (const LidarPoint& p : frame.points) {
    if (std::isfinite(p.time_offset)) max_offset = std::max(max_offset, p.time_offset);
  }
  if (!std::isfinite(max_offset)) {
    throw std::invalid_argument("frameEndTime: frame at t = " + std::to_string(frame.timestamp) +
                                " s has no finite point time offset");
  }
  return frame.timestamp + max_offset;
}

namespace {

// Poses T_w_b on a uniform grid t0 + k h (IMU clock), interpolated between
// nodes (see deskewFrame in the header for the error bound).
class PoseGrid {
 public:
  PoseGrid(const PoseProvider& poses, double t0, double t1, double h) : t0_(t0), h_(h) {
    const auto n = static_cast<std::size_t>(std::ceil((t1 - t0) / h)) + 1;
    nodes_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      Eigen::Isometry3d T;
      Node& node = nodes_[k];
      node.ok = poses.poseAt(t0 + static_cast<double>(k) * h, &T);
      if (node.ok) {
        node.p = T.translation();
        node.q = Eigen::Quaterniond(T.linear());
      }
    }
    // Same hemisphere for consecutive nodes, so that nlerp takes the short way.
    for (std::size_t k = 1; k < n; ++k) {
      if (nodes_[k].ok && nodes_[k - 1].ok && nodes_[k].q.dot(nodes_[k - 1].q) < 0.0) nodes_[k].q.coeffs() *= -1.0;
    }
  }

  // False when t is outside the grid or a bracketing node is missing.
  bool poseAt(double t, Eigen::Isometry3d* T_w_b) const {
    const double u = (t - t0_) / h_;
    if (!(u >= 0.0)) return false;
    auto k = static_cast<std::size_t>(u);
    if (k + 1 >= nodes_.size()) {
      if (k + 1 == nodes_.size() && u == static_cast<double>(k) && nodes_[k].ok) {
        *T_w_b = makeIsometry(nodes_[k].q, nodes_[k].p);
        return true;
      }
      return false;
    }
    const Node& a = nodes_[k];
    const Node& b = nodes_[k + 1];
    if (!a.ok || !b.ok) return false;
    const double w = u - static_cast<double>(k);
    Eigen::Quaterniond q;
    q.coeffs() = (1.0 - w) * a.q.coeffs() + w * b.q.coeffs();
    *T_w_b = makeIsometry(q, (1.0 - w) * a.p + w * b.p);  // makeIsometry normalizes q
    return true;
  }

 private:
  struct Node {
    bool ok = false;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  };
  double t0_, h_;
  std::vector<Node> nodes_;
};

}  // namespace

LidarFrame deskewFrame(const LidarFrame& frame, double t_end, const PoseProvider& poses,
                       const Eigen::Isometry3d& T_b_r, double t_d, DeskewStats* stats, double pose_grid_step) {
  if (!(pose_grid_step >= 0.0) || !std::isfinite(pose_grid_step)) {
    throw std::invalid_argument("deskewFrame: pose_grid_step must be finite and >= 0");
  }
  Eigen::Isometry3d T_w_b_end;
  if (!poses.poseAt(t_end + t_d, &T_w_b_end)) {
    std::ostringstream os;
    os.precision(17);
    os << "deskewFrame: no IMU pose at the frame end time " << t_end << " s + t_d " << t_d
       << " s (frame timestamp " << frame.timestamp << " s)";
    throw std::out_of_range(os.str());
  }
  // p^r_end = T_rend_w T_w_r(t_i) p = T_r_b T_bend_w T_w_b(t_i) T_b_r p.
  const Eigen::Isometry3d T_rend_w = (T_w_b_end * T_b_r).inverse();
  DeskewStats s;
  LidarFrame out;
  out.timestamp = t_end;
  out.points.reserve(frame.points.size());
  // Points often share a time stamp (Livox sends them in packets): reuse the
  // pose of the previous point when the time is the same.
  std::unique_ptr<PoseGrid> grid;
  if (pose_grid_step > 0.0) {
    double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
    for (const LidarPoint& point : frame.points) {
      if (!std::isfinite(point.time_offset)) continue;
      t_min = std::min(t_min, point.time_offset);
      t_max = std::max(t_max, point.time_offset);
    }
    if (t_min <= t_max) {
      grid = std::make_unique<PoseGrid>(poses, frame.timestamp + t_min + t_d, frame.timestamp + t_max + t_d,
                                        pose_grid_step);
    }
  }
  double last_time = std::numeric_limits<double>::quiet_NaN();
  Eigen::Isometry3d T_rend_ri = Eigen::Isometry3d::Identity();
  bool last_ok = false;
  for (const LidarPoint& point : frame.points) {
    const double t_i = frame.timestamp + point.time_offset;
    if (!(t_i == last_time)) {
      Eigen::Isometry3d T_w_b_i;
      last_ok = std::isfinite(t_i) && ((grid && grid->poseAt(t_i + t_d, &T_w_b_i)) || poses.poseAt(t_i + t_d, &T_w_b_i));
      if (last_ok) T_rend_ri = T_rend_w * T_w_b_i * T_b_r;
      last_time = t_i;
    }
    if (!last_ok) {
      ++s.no_pose;
      continue;
    }
    LidarPoint q = point;
    q.p = T_rend_ri * point.p;
    q.time_offset = t_i - t_end;
    out.points.push_back(q);
    ++s.corrected;
  }
  if (stats) {
    stats->corrected += s.corrected;
    stats->no_pose += s.no_pose;
  }
  return out;
}

}  // namespace balins
