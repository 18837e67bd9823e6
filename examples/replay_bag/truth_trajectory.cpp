#include "truth_trajectory.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace replay_example {

TruthTrajectory::TruthTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the ground-truth file");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double t = 0.0, q[4];
    Eigen::Vector3d p;
    if (!(fields >> t >> p.x() >> p.y() >> p.z() >> q[0] >> q[1] >> q[2] >> q[3])) {
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": not a TUM pose (t tx ty tz qx qy qz qw): '" + line + "'");
    }
    if (!t_.empty() && !(t > t_.back())) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": time " + std::to_string(t) +
                               " s does not increase");
    }
    t_.push_back(t);
    p_.push_back(p);
  }
  if (t_.size() < 2) throw std::runtime_error(path + ": fewer than two poses");
}

bool TruthTrajectory::positionAt(double t, Eigen::Vector3d* p_w_b, double max_gap) const {
  const auto after = std::lower_bound(t_.begin(), t_.end(), t);
  if (after == t_.end()) return false;
  const std::size_t j = static_cast<std::size_t>(after - t_.begin());
  if (t_[j] == t) {
    *p_w_b = p_[j];
    return true;
  }
  if (j == 0 || t_[j] - t_[j - 1] > max_gap) return false;
  const double s = (t - t_[j - 1]) / (t_[j] - t_[j - 1]);
  *p_w_b = (1.0 - s) * p_[j - 1] + s * p_[j];
  return true;
}

}  // namespace replay_example
