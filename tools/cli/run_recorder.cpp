#include "tools/cli/run_recorder.h"

#include <cstdio>

namespace balins::cli {

double eventHorizon(const EstimatorOptions& o) { return o.imu_buffer_duration + o.failure.max_frame_wait; }

RunRecorder::RunRecorder(const std::string& dir, const EstimatorOptions& options, bool quiet)
    : streams_(dir, eventHorizon(options)), quiet_(quiet) {}

void RunRecorder::attach(Estimator& e) {
  estimator_ = &e;
  // A keyframe's timing is appended after its other outputs: every callback
  // writes the timings that appeared since the last one.
  e.setRealtimeCallback([this](const RealtimePose& p) {
    streams_.writeNewTimings(estimator_->keyframeTimings());
    streams_.writeRealtime(p);
    ++realtime_count_;
  });
  e.setKeyframeCallback([this](const KeyframeEstimate& k) {
    streams_.writeNewTimings(estimator_->keyframeTimings());
    streams_.writeKeyframe(k);
    ++keyframe_count_;
    last_keyframe_ = k;
  });
  e.setCalibrationCallback([this](const CalibrationEstimate& c) {
    streams_.writeNewTimings(estimator_->keyframeTimings());
    streams_.writeCalibration(c);
  });
  e.setEventCallback([this](const EstimatorEvent& ev) { onEvent(ev); });
}

void RunRecorder::onEvent(const EstimatorEvent& ev) {
  streams_.writeNewTimings(estimator_->keyframeTimings());
  streams_.writeEvent(ev);
  last_event_ = ResultStreams::eventLine(ev);
  // Dropped frames and initialization progress can come by the thousand.
  const bool routine = ev.kind == EventKind::kFrameDropped || ev.kind == EventKind::kInitWaiting;
  if (quiet_ || (routine && ++printed_routine_events_ > 20)) return;
  std::fprintf(stderr, "  %s\n", last_event_.c_str());
}

void RunRecorder::close() {
  if (estimator_) streams_.writeNewTimings(estimator_->keyframeTimings());
  streams_.close();
}

}  // namespace balins::cli
