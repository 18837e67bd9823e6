// What `balins run` keeps of the estimator's outputs: each output goes to its
// result file at once (ResultStreams), and events are echoed to stderr. The
// trajectories are not held (a long run would grow with them): the metrics
// at the end read the files (tools/eval/streamed_evaluation.h).
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "core/estimator.h"
#include "tools/cli/result_streams.h"

namespace balins::cli {

class RunRecorder {
 public:
  // Creates the streamed files in dir. quiet: no event echo.
  RunRecorder(const std::string& dir, const EstimatorOptions& options, bool quiet);
  // Sets every output callback of the estimator, which must outlive this
  // recorder's use (callbacks run inside the estimator's calls).
  void attach(Estimator& estimator);
  // After the estimator's finish(): the held events.
  void close();

  std::size_t realtimeCount() const { return realtime_count_; }
  // LM iterations (both steps) per window solve; NaN before the first.
  double iterationsPerWindow() const {
    return solved_windows_ > 0 ? double(lm_iterations_) / solved_windows_ : std::nan("");
  }
  std::size_t keyframeCount() const { return keyframe_count_; }
  const KeyframeEstimate& lastKeyframe() const { return last_keyframe_; }
  // The last event line ("" when none): the reason an initialization failed.
  const std::string& lastEvent() const { return last_event_; }

 private:
  void onEvent(const EstimatorEvent& event);

  ResultStreams streams_;
  std::size_t realtime_count_ = 0, keyframe_count_ = 0;
  long long lm_iterations_ = 0;
  int solved_windows_ = 0;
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
