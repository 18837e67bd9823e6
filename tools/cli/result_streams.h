// The streamed files of a `balins run` result folder: trajectory_realtime.txt,
// trajectory_keyframes.txt, states_keyframes.csv, calibration.csv, timings.csv
// and events.txt (columns, units and frames in docs/result_folder.md).
//
// Every line is written (LineFile: one write() per line) when the estimator
// produces it, so the files are complete up to the last output whatever
// ends the run (timings.csv gets each keyframe's line when its step is
// done, after its other outputs). One ordering needs care:
//   - events.txt is in time order, but the estimator reports some events
//     late (a LiDAR frame dropped when the IMU buffer no longer covers it,
//     the initialization dated to the end of the still period). An event is
//     held until the newest output time is `event_horizon` past it; one that
//     comes even later is written at once, and close() then rewrites the
//     file in time order.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/estimator_types.h"
#include "tools/cli/line_file.h"

namespace balins::cli {

class ResultStreams {
 public:
  // Creates (truncates) the six files in dir (which must exist) and writes
  // their headers. Throws std::runtime_error naming a file it cannot create.
  ResultStreams(const std::string& dir, double event_horizon);
  // Writes the events still held (a run that ends on an error keeps them).
  ~ResultStreams();
  ResultStreams(const ResultStreams&) = delete;
  ResultStreams& operator=(const ResultStreams&) = delete;

  void writeRealtime(const RealtimePose& pose);
  void writeKeyframe(const KeyframeEstimate& keyframe);
  void writeCalibration(const CalibrationEstimate& calibration);
  void writeTiming(const KeyframeTiming& timing);
  void writeEvent(const EstimatorEvent& event);
  // Writes the events still held; events.txt is then in time order.
  void close();

  // The event line as written (also what the CLI prints).
  static std::string eventLine(const EstimatorEvent& event);

 private:
  void advanceTime(double t);
  void releaseEvents(double up_to);

  std::string events_path_;
  LineFile realtime_, keyframes_, states_, calibration_, timings_, events_;
  double event_horizon_;
  double newest_time_;
  double last_event_time_;
  std::multimap<double, std::string> held_events_;
  bool events_out_of_order_ = false;
};

}  // namespace balins::cli
