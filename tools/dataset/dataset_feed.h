// Feeding a dataset directory to the estimator: the one path that `balins
// run`, bench_estimator and the end-to-end tests share, so that they run the
// same thing.
//
//   EstimatorOptions o;
//   applySensors(ds.sensors(), &o);          // then the user's config over it
//   Estimator e(o);
//   feedDataset(ds, e, FeedOptions{});        // then e.finish()
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "tools/dataset/cpu_stopwatch.h"
#include "tools/dataset/dataset.h"

namespace balins::dataset {

// The estimator options a dataset's sensors.yaml fixes: IMU noise, gravity,
// the extrinsic and t_d guesses, and for Livox sensors the scan-lines filter
// (points of every line the sensor has are kept).
void applySensors(const DatasetSensors& sensors, EstimatorOptions* options);

struct FeedOptions {
  double duration = 0.0;  // s of data from the first IMU sample; <= 0: all of it
  // Called at every tenth of the data with the fraction done and a line to print.
  std::function<void(double fraction, const std::string& line)> progress;
  // Polled before each frame and each IMU sample after the last frame; true
  // stops the feeding there (`balins run` on SIGINT / SIGTERM).
  std::function<bool()> stop;
  // If set: receives the CPU time spent inside the estimator's calls.
  CpuStopwatch* estimator_cpu = nullptr;
  // If set: receives the IMU gap warnings of a data set whose samples are
  // read as fed (DatasetReadOptions::hold_samples false), after the feeding.
  std::vector<std::string>* warnings = nullptr;
};

// For each frame (in order, up to the duration and the last IMU sample): the
// IMU samples up to the frame's end time, then the frame; then the
// remaining IMU samples (from memory, or read from imu.csv as fed). Frames
// are read from disk one at a time, or taken from `frames` (all of the
// dataset's frames, read before: bench_estimator times the estimator only).
// Returns the duration fed (s): up to the last IMU sample fed. Does not call
// finish().
double feedDataset(const Dataset& ds, Estimator& estimator, const FeedOptions& options = {});
double feedDataset(const Dataset& ds, const std::vector<LidarFrame>& frames, Estimator& estimator,
                   const FeedOptions& options = {});

}  // namespace balins::dataset
