// Test helper: simulate a sequence of configs/sim/ and run the estimator on it.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/dataset_feed.h"
#include "tools/eval/trajectory_metrics.h"
#include "tools/sim/simulation.h"

namespace balins::test {

struct DatasetRun {
  eval::Trajectory realtime;
  eval::Trajectory keyframes;
  std::vector<EstimatorEvent> events;
  CalibrationEstimate calibration;
  std::vector<CalibrationEstimate> calibration_history;  // after every solve
  EstimatorStatistics statistics;
  std::vector<KeyframeTiming> timings;  // kept by the estimator (no timing callback)
  bool initialized = false;
};

// Simulates configs/sim/<name>.yaml (duration overridden if > 0) into dir.
inline std::string simulateSequence(const std::string& name, double duration, const std::string& dir,
                                    unsigned long long seed = 1) {
  sim::SimConfig config = sim::loadSimConfig(std::string(BALINS_SOURCE_DIR) + "/configs/sim/" + name + ".yaml");
  if (duration > 0.0) config.duration = duration;
  sim::simulate(config, seed, dir);
  return dir;
}

// Options from the dataset's sensors and the feeding of `balins run`
// (tools/dataset/dataset_feed.h), then `tune`; data up to max_time (s of the
// IMU clock) only.
template <class Tune>
DatasetRun runDataset(const dataset::Dataset& ds, Tune tune,
                      double max_time = std::numeric_limits<double>::infinity()) {
  EstimatorOptions o;
  dataset::applySensors(ds.sensors(), &o);
  tune(o);
  Estimator e(o);
  DatasetRun run;
  e.setRealtimeCallback([&](const RealtimePose& p) { run.realtime.push_back({p.t, p.p_w_b, p.q_w_b}); });
  e.setKeyframeCallback([&](const KeyframeEstimate& k) { run.keyframes.push_back({k.t, k.p_w_b, k.q_w_b}); });
  e.setEventCallback([&](const EstimatorEvent& ev) { run.events.push_back(ev); });
  e.setCalibrationCallback([&](const CalibrationEstimate& c) { run.calibration_history.push_back(c); });
  dataset::FeedOptions feed;
  if (std::isfinite(max_time)) feed.duration = max_time - ds.imu().front().t;
  dataset::feedDataset(ds, e, feed);
  e.finish();
  run.calibration = e.calibration();
  run.statistics = e.statistics();
  run.timings = e.keyframeTimings();
  run.initialized = e.isInitialized();
  return run;
}

inline bool allFinite(const eval::Trajectory& t) {
  for (const auto& p : t) {
    if (!std::isfinite(p.t) || !p.p_w_b.allFinite() || !p.q_w_b.coeffs().allFinite()) return false;
  }
  return true;
}

}  // namespace balins::test
