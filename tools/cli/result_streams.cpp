#include "tools/cli/result_streams.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <exception>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tools/eval/tum_trajectory.h"

namespace balins::cli {
namespace {

constexpr const char* kCalibrationHeader = "t,px,py,pz,qx,qy,qz,qw,time_delay,extrinsic_free,time_delay_free";
constexpr const char* kTimingsHeader =
    "keyframe,t,map_update_s,association_s,first_solve_s,outlier_culling_s,second_solve_s,"
    "marginalization_s,total_s,first_iterations,second_iterations,lidar_factors,culled_factors,"
    "first_termination,second_termination,held_calibration_directions";
constexpr const char* kEventsHeader = "# t kind message";
// The columns of the groundtruth_states.csv balins simulate writes, so that
// the two compare column by column.
constexpr const char* kStatesHeader = "t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz";

std::string statesLine(const KeyframeEstimate& k) {
  std::ostringstream os;
  os << std::setprecision(17) << k.t;
  const auto put = [&os](const auto& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) os << "," << v[i];
  };
  put(k.p_w_b);
  put(k.q_w_b.coeffs());  // x, y, z, w
  put(k.v_w);
  put(k.bg);
  put(k.ba);
  return os.str();
}

std::string calibrationLine(const CalibrationEstimate& e) {
  std::ostringstream os;
  os << std::setprecision(17) << e.t << "," << e.p_b_r.x() << "," << e.p_b_r.y() << "," << e.p_b_r.z() << ","
     << e.q_b_r.x() << "," << e.q_b_r.y() << "," << e.q_b_r.z() << "," << e.q_b_r.w() << "," << e.time_delay << ","
     << e.extrinsic_free << "," << e.time_delay_free;
  return os.str();
}

std::string timingLine(const KeyframeTiming& k) {
  std::ostringstream os;
  os << k.keyframe << "," << std::setprecision(17) << k.t << std::setprecision(9) << "," << k.map_update << ","
     << k.association << "," << k.first_solve << "," << k.outlier_culling << "," << k.second_solve << ","
     << k.marginalization << "," << k.total << "," << k.first_iterations << "," << k.second_iterations << ","
     << k.lidar_factors << "," << k.culled_factors << "," << terminationToken(k.first_termination) << ","
     << terminationToken(k.second_termination) << "," << k.held_calibration_directions;
  return os.str();
}

LineFile withHeader(const std::string& path, const char* header) {
  LineFile f(path);
  f.writeLine(header);
  return f;
}

}  // namespace

ResultStreams::ResultStreams(const std::string& dir, double event_horizon)
    : events_path_(dir + "/events.txt"),
      realtime_(withHeader(dir + "/trajectory_realtime.txt", eval::kTumHeader)),
      keyframes_(withHeader(dir + "/trajectory_keyframes.txt", eval::kTumHeader)),
      states_(withHeader(dir + "/states_keyframes.csv", kStatesHeader)),
      calibration_(withHeader(dir + "/calibration.csv", kCalibrationHeader)),
      timings_(withHeader(dir + "/timings.csv", kTimingsHeader)),
      events_(withHeader(events_path_, kEventsHeader)),
      event_horizon_(event_horizon),
      newest_time_(-std::numeric_limits<double>::infinity()),
      last_event_time_(-std::numeric_limits<double>::infinity()) {}

ResultStreams::~ResultStreams() {
  try {
    releaseEvents(std::numeric_limits<double>::infinity());
  } catch (const std::exception&) {
    // A destructor must not throw; the write error was the disk's, and the
    // run is ending on another error already.
  }
}

std::string ResultStreams::eventLine(const EstimatorEvent& event) {
  std::string message = event.message;
  std::replace(message.begin(), message.end(), '\n', ' ');  // one event, one line
  char t[64];
  std::snprintf(t, sizeof t, "%.6f", event.t);
  return std::string(t) + " " + toString(event.kind) + " " + message;
}

void ResultStreams::writeRealtime(const RealtimePose& p) {
  realtime_.writeLine(eval::formatTumLine({p.t, p.p_w_b, p.q_w_b}));
  advanceTime(p.t);
}

void ResultStreams::writeKeyframe(const KeyframeEstimate& k) {
  keyframes_.writeLine(eval::formatTumLine({k.t, k.p_w_b, k.q_w_b}));
  states_.writeLine(statesLine(k));
}

void ResultStreams::writeCalibration(const CalibrationEstimate& c) { calibration_.writeLine(calibrationLine(c)); }

void ResultStreams::writeTiming(const KeyframeTiming& timing) { timings_.writeLine(timingLine(timing)); }

void ResultStreams::writeEvent(const EstimatorEvent& event) {
  if (event.t < last_event_time_) {
    // Later than the horizon allowed for: written now, put in order by close().
    events_.writeLine(eventLine(event));
    events_out_of_order_ = true;
    return;
  }
  held_events_.emplace(event.t, eventLine(event));
  advanceTime(event.t);
}

void ResultStreams::advanceTime(double t) {
  if (!(t > newest_time_)) return;
  newest_time_ = t;
  releaseEvents(newest_time_ - event_horizon_);
}

void ResultStreams::releaseEvents(double up_to) {
  while (!held_events_.empty() && held_events_.begin()->first <= up_to) {
    const auto it = held_events_.begin();
    events_.writeLine(it->second);
    last_event_time_ = it->first;
    held_events_.erase(it);
  }
}

namespace {

// events.txt's lines sorted by their time (stable: same-time events keep
// their order), read back from the file: the written events are not kept in
// memory, which would grow with the run, for a rewrite that is rare.
std::string eventsInTimeOrder(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::pair<double, std::string>> events;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    if (!line.empty()) events.emplace_back(std::strtod(line.c_str(), nullptr), line);
  }
  std::stable_sort(events.begin(), events.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string text = std::string(kEventsHeader) + "\n";
  for (const auto& e : events) text += e.second + "\n";
  return text;
}

}  // namespace

void ResultStreams::close() {
  releaseEvents(std::numeric_limits<double>::infinity());
  if (!events_out_of_order_) return;
  events_ = LineFile();
  writeFileAtomically(events_path_, eventsInTimeOrder(events_path_));
  events_out_of_order_ = false;
}

}  // namespace balins::cli
