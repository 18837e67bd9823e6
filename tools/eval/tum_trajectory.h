// TUM trajectory files: one pose per line, "t tx ty tz qx qy qz qw".
//
// t is in seconds on the data set's clock, (tx, ty, tz) is the position of
// the body in the world frame, (qx, qy, qz, qw) the Hamilton quaternion
// q_w_b. This is the format of the TUM RGB-D benchmark and of evo.
//
// Reading is strict (docs/design.md: errors never pass silently): a
// std::runtime_error names "file:line" and what was wrong for
//   - a line that is not exactly 8 numbers (after removing a '#' comment),
//   - NaN or infinite values,
//   - a quaternion whose norm differs from 1 by more than
//     kTumQuaternionNormTolerance (then it is not a rotation: usually the
//     columns are something else, e.g. Euler angles),
//   - a timestamp that is not strictly greater than the previous one
//     (unordered or duplicate),
//   - a file with no pose at all, or one that cannot be opened.
// Blank lines and lines starting with '#' are skipped. Accepted quaternions
// are normalized.
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace balins::eval {

struct StampedPose {
  double t = 0.0;                                        // s
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();       // m
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
};

using Trajectory = std::vector<StampedPose>;

// A quaternion written with 4 significant digits per component is off unit
// norm by at most about 2 * 5e-5 = 1e-4; 1e-3 accepts that with margin and
// still rejects anything that is not meant to be a unit quaternion.
constexpr double kTumQuaternionNormTolerance = 1e-3;

// Reads a TUM file. Throws std::runtime_error ("path:line: ...") on bad input.
Trajectory readTumTrajectory(const std::string& path);

// The same reading one pose at a time, for files too long to hold (the
// evaluation of a long run reads its trajectories several times instead).
class TumReader {
 public:
  explicit TumReader(const std::string& path);  // throws if it cannot be opened
  ~TumReader();
  TumReader(const TumReader&) = delete;
  TumReader& operator=(const TumReader&) = delete;
  // The next pose; false at the end of the file (which must have held one).
  bool next(StampedPose* pose);

 private:
  struct State;
  std::unique_ptr<State> state_;
};
// Same, from a stream; source_name is used in error messages.
Trajectory parseTumTrajectory(std::istream& in, const std::string& source_name);

// The header line of a written TUM file.
constexpr const char* kTumHeader = "# t tx ty tz qx qy qz qw";

// One pose as a TUM line, without the newline, numbers as below.
std::string formatTumLine(const StampedPose& pose);

// Writes a TUM file with a "# t tx ty tz qx qy qz qw" header. Every number is
// written as the shortest decimal string that reads back to the same double
// (std::to_chars), so timestamps keep their full precision. Throws
// std::runtime_error when the file cannot be written.
void writeTumTrajectory(const std::string& path, const Trajectory& trajectory);
void writeTumTrajectory(std::ostream& out, const Trajectory& trajectory);

}  // namespace balins::eval
