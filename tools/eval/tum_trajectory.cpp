#include "tools/eval/tum_trajectory.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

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

// The checks of every line; remembers the previous pose's time.
class TumLineParser {
 public:
  explicit TumLineParser(std::string source) : source_(std::move(source)) {}
  // False for a blank or comment line; throws on a bad one.
  bool parse(std::string text, StampedPose* pose);
  void finish(const std::istream& in) const;
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  int line_number_ = 0;
  bool has_previous_ = false;
  double previous_t_ = 0.0;
};

bool TumLineParser::parse(std::string text, StampedPose* pose) {
  static const char* kFieldNames[8] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  ++line_number_;
  const auto hash = text.find('#');
  if (hash != std::string::npos) text.erase(hash);
  const auto fields = splitFields(text);
  if (fields.empty()) return false;
  if (fields.size() != 8) {
    fail(source_, line_number_,
         "expected 8 numbers (t tx ty tz qx qy qz qw), found " + std::to_string(fields.size()) + " fields");
  }
  double v[8];
  for (int i = 0; i < 8; ++i) {
    if (!parseNumber(fields[i], v[i])) {
      fail(source_, line_number_, std::string("field ") + kFieldNames[i] + " is not a number: '" + fields[i] + "'");
    }
    if (!std::isfinite(v[i])) {
      fail(source_, line_number_, std::string("field ") + kFieldNames[i] + " is not finite: '" + fields[i] + "'");
    }
  }
  pose->t = v[0];
  pose->p_w_b = Eigen::Vector3d(v[1], v[2], v[3]);
  pose->q_w_b = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);  // Eigen: (w, x, y, z)
  const double norm = pose->q_w_b.norm();
  if (std::abs(norm - 1.0) > kTumQuaternionNormTolerance) {
    std::ostringstream msg;
    msg << "quaternion (qx qy qz qw) has norm " << norm << ", expected 1 (tolerance " << kTumQuaternionNormTolerance
        << ")";
    fail(source_, line_number_, msg.str());
  }
  pose->q_w_b.normalize();
  if (has_previous_ && !(pose->t > previous_t_)) {
    std::string msg = pose->t == previous_t_ ? "duplicate" : "unordered";
    msg += " timestamp " + fields[0] + " after ";
    appendNumber(msg, previous_t_, std::chars_format::fixed);
    fail(source_, line_number_, msg + " (timestamps must increase strictly)");
  }
  has_previous_ = true;
  previous_t_ = pose->t;
  return true;
}

void TumLineParser::finish(const std::istream& in) const {
  if (in.bad()) fail(source_, line_number_, "read error");
  if (!has_previous_) throw std::runtime_error(source_ + ": no pose found (expected lines 't tx ty tz qx qy qz qw')");
}

}  // namespace

Trajectory parseTumTrajectory(std::istream& in, const std::string& source_name) {
  TumLineParser parser(source_name);
  Trajectory trajectory;
  std::string text;
  StampedPose pose;
  while (std::getline(in, text)) {
    if (parser.parse(text, &pose)) trajectory.push_back(pose);
  }
  parser.finish(in);
  return trajectory;
}

Trajectory readTumTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open trajectory file");
  return parseTumTrajectory(in, path);
}

struct TumReader::State {
  explicit State(const std::string& path) : in(path), parser(path) {}
  std::ifstream in;
  TumLineParser parser;
  std::string text;
};

TumReader::TumReader(const std::string& path) : state_(std::make_unique<State>(path)) {
  if (!state_->in) throw std::runtime_error(path + ": cannot open trajectory file");
}

TumReader::~TumReader() = default;

bool TumReader::next(StampedPose* pose) {
  while (std::getline(state_->in, state_->text)) {
    if (state_->parser.parse(state_->text, pose)) return true;
  }
  state_->parser.finish(state_->in);
  return false;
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
