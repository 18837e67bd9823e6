// What `balins run` keeps of the estimator's outputs: each output goes to its
// result file at once (ResultStreams), the trajectories also stay in memory
// for the metrics computed at the end, and events are echoed to stderr.
#pragma once

#include <memory>
#include <string>

#include "core/estimator.h"
#include "tools/cli/result_streams.h"
#include "tools/eval/tum_trajectory.h"

namespace balins::cli {

class RunRecorder {
 public:
  // Creates the streamed files in dir. quiet: no event echo.
  RunRecorder(const std::string& dir, const EstimatorOptions& options, bool quiet);
  // Sets every output callback of the estimator, which must outlive this
  // recorder's use (callbacks run inside the estimator's calls).
  void attach(Estimator& estimator);
  // After the estimator's finish(): the last timings and held events.
  void close();

  const eval::Trajectory& realtime() const { return realtime_; }
  const eval::Trajectory& keyframes() const { return keyframes_; }
  const KeyframeEstimate& lastKeyframe() const { return last_keyframe_; }
  // The last event line ("" when none): the reason an initialization failed.
  const std::string& lastEvent() const { return last_event_; }

 private:
  void onEvent(const EstimatorEvent& event);

  ResultStreams streams_;
  const Estimator* estimator_ = nullptr;
  eval::Trajectory realtime_, keyframes_;
  KeyframeEstimate last_keyframe_;
  std::string last_event_;
  int printed_routine_events_ = 0;
  bool quiet_;
};

// How long an event may come after the estimator's newest output time: the
// latest report is a LiDAR frame dropped as older than the IMU buffer
// (imu_buffer_duration behind the newest sample), or one that waited
// max_frame_wait for IMU data.
double eventHorizon(const EstimatorOptions& options);

}  // namespace balins::cli
