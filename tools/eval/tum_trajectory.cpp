#include "tools/eval/tum_trajectory.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace balins::eval {
namespace {

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string> splitFields(const std::string& text) {
  std::vector<std::string> fields;
  std::istringstream in(text);
  std::string field;
  while (in >> field) fields.push_back(field);
  return fields;
}

// Parses one number; the whole field must be consumed ("1.5abc" is an error).
bool parseNumber(const std::string& field, double& value) {
  const char* begin = field.data();
  const char* end = begin + field.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars rejects a leading '+'
  const auto result = std::from_chars(begin, end, value);
  return result.ec == std::errc() && result.ptr == end;
}

void appendNumber(std::string& line, double value, std::chars_format format) {
  char buffer[400];  // fixed notation of the largest double needs < 330 chars
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value, format);
  if (result.ec != std::errc()) throw std::runtime_error("TUM writer: cannot format a number");
  line.append(buffer, result.ptr);
}

}  // namespace

Trajectory parseTumTrajectory(std::istream& in, const std::string& source_name) {
  static const char* kFieldNames[8] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  Trajectory trajectory;
  std::string text;
  int line_number = 0;
  while (std::getline(in, text)) {
    ++line_number;
    const auto hash = text.find('#');
    if (hash != std::string::npos) text.erase(hash);
    const auto fields = splitFields(text);
    if (fields.empty()) continue;
    if (fields.size() != 8) {
      fail(source_name, line_number,
           "expected 8 numbers (t tx ty tz qx qy qz qw), found " + std::to_string(fields.size()) +
               " fields");
    }
    double v[8];
    for (int i = 0; i < 8; ++i) {
      if (!parseNumber(fields[i], v[i])) {
        fail(source_name, line_number,
             std::string("field ") + kFieldNames[i] + " is not a number: '" + fields[i] + "'");
      }
      if (!std::isfinite(v[i])) {
        fail(source_name, line_number,
             std::string("field ") + kFieldNames[i] + " is not finite: '" + fields[i] + "'");
      }
    }
    StampedPose pose;
    pose.t = v[0];
    pose.p_w_b = Eigen::Vector3d(v[1], v[2], v[3]);
    pose.q_w_b = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);  // Eigen: (w, x, y, z)
    const double norm = pose.q_w_b.norm();
    if (std::abs(norm - 1.0) > kTumQuaternionNormTolerance) {
      std::ostringstream msg;
      msg << "quaternion (qx qy qz qw) has norm " << norm << ", expected 1 (tolerance "
          << kTumQuaternionNormTolerance << ")";
      fail(source_name, line_number, msg.str());
    }
    pose.q_w_b.normalize();
    if (!trajectory.empty() && !(pose.t > trajectory.back().t)) {
      std::string msg = pose.t == trajectory.back().t ? "duplicate" : "unordered";
      msg += " timestamp " + fields[0] + " after ";
      appendNumber(msg, trajectory.back().t, std::chars_format::fixed);
      fail(source_name, line_number, msg + " (timestamps must increase strictly)");
    }
    trajectory.push_back(pose);
  }
  if (in.bad()) fail(source_name, line_number, "read error");
  if (trajectory.empty()) {
    throw std::runtime_error(source_name + ": no pose found (expected lines 't tx ty tz qx qy qz qw')");
  }
  return trajectory;
}

Trajectory readTumTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open trajectory file");
  return parseTumTrajectory(in, path);
}

std::string formatTumLine(const StampedPose& pose) {
  std::string line;
  appendNumber(line, pose.t, std::chars_format::fixed);
  const double values[7] = {pose.p_w_b.x(), pose.p_w_b.y(), pose.p_w_b.z(), pose.q_w_b.x(),
                            pose.q_w_b.y(), pose.q_w_b.z(), pose.q_w_b.w()};
  for (double value : values) {
    line.push_back(' ');
    appendNumber(line, value, std::chars_format::general);
  }
  return line;
}

void writeTumTrajectory(std::ostream& out, const Trajectory& trajectory) {
  out << kTumHeader << "\n";
  for (const auto& pose : trajectory) out << formatTumLine(pose) << "\n";
}

void writeTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  writeTumTrajectory(out, trajectory);
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace balins::eval
