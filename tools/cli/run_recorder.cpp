#include "tools/cli/run_recorder.h"

#include <cstdio>

namespace balins::cli {

double eventHorizon(const EstimatorOptions& o) { return o.imu_buffer_duration + o.failure.max_frame_wait; }

RunRecorder::RunRecorder(const std::string& dir, const EstimatorOptions& options, bool quiet)
    : streams_(dir, eventHorizon(options)), quiet_(quiet) {}

void RunRecorder::attach(Estimator& e) {
  e.setRealtimeCallback([this](const RealtimePose& p) {
    streams_.writeRealtime(p);
    ++realtime_count_;
  });
  e.setKeyframeCallback([this](const KeyframeEstimate& k) {
    streams_.writeKeyframe(k);
    ++keyframe_count_;
    last_keyframe_ = k;
  });
  e.setCalibrationCallback([this](const CalibrationEstimate& c) {
    streams_.writeCalibration(c);
  });
  e.setEventCallback([this](const EstimatorEvent& ev) { onEvent(ev); });
  e.setKeyframeTimingCallback([this](const KeyframeTiming& t) {
    streams_.writeTiming(t);
    if (t.first_termination == TerminationReason::kNotRun && t.second_termination == TerminationReason::kNotRun) return;
    lm_iterations_ += t.first_iterations + t.second_iterations;
    ++solved_windows_;
  });
}

void RunRecorder::onEvent(const EstimatorEvent& ev) {
  streams_.writeEvent(ev);
  last_event_ = ResultStreams::eventLine(ev);
  // Dropped frames and initialization progress can come by the thousand.
  const bool routine = ev.kind == EventKind::kFrameDropped || ev.kind == EventKind::kInitWaiting;
  if (quiet_ || (routine && ++printed_routine_events_ > 20)) return;
  std::fprintf(stderr, "  %s\n", last_event_.c_str());
}

void RunRecorder::close() { streams_.close(); }

}  // namespace balins::cli
