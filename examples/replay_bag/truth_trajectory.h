// The ground truth of the example's recording: a TUM file
// (`t tx ty tz qx qy qz qw` per line, '#' comments), positions interpolated
// linearly between its samples.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace replay_example {

class TruthTrajectory {
 public:
  // Throws std::runtime_error naming the file and line of a bad record.
  explicit TruthTrajectory(const std::string& path);

  // p_w_b at t, between the two samples around it; false outside the file's
  // time span or across a gap longer than max_gap (s).
  bool positionAt(double t, Eigen::Vector3d* p_w_b, double max_gap = 0.05) const;
  std::size_t size() const { return t_.size(); }

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_;
};

}  // namespace replay_example
