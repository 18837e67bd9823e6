// Feeding a ROS1 bag to the estimator as a sensor setup describes it: the
// topics and their types checked against the bag, the LiDAR decoded with the
// setup's per-point time, ring and intensity fields, the IMU in its declared
// unit (docs/sensor_setup.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/config/sensor_setup.h"
#include "core/estimator.h"
#include "tools/bag/pointcloud2_decoder.h"
#include "tools/dataset/cpu_stopwatch.h"

namespace balins::cli {

struct BagFeedOptions {
  double duration = 0.0;  // s of IMU data to use (0: all)
  bool quiet = false;     // no progress lines
  // Polled before each message; true stops the feeding (`balins run` on
  // SIGINT / SIGTERM).
  std::function<bool()> stop;
  dataset::CpuStopwatch* estimator_cpu = nullptr;  // if set: CPU time inside the estimator's calls
};

// The PointCloud2 decoding the setup asks for.
bag::PointCloud2Options pointCloud2Options(const config::SensorSetup& setup);

// Feeds every message of the setup's two topics in time order and returns
// the IMU time span fed (s). Throws std::invalid_argument for a missing
// topic or a type other than the setup says (listing the bag's topics),
// bag::BagError for bad data. *warnings receives what the run should report
// (a cloud without per-point time, points dropped as non-finite).
double feedBag(const std::string& path, const config::SensorSetup& setup, const BagFeedOptions& options,
               Estimator& estimator, std::vector<std::string>* warnings);

}  // namespace balins::cli
