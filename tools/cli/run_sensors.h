// The sensor setup of a `balins run` (core/config/sensor_setup.h): where it
// comes from, what it sets in the estimator options, and what a run on
// defaults should be warned about.
//
// Sources, later over earlier: the setup's defaults; the `sensors:` section
// of --config or the file of --sensors (one of them: two setups are an
// error); the flags --lidar-topic, --imu-topic, --accel-unit.
#pragma once

#include <string>
#include <vector>

#include "core/config/sensor_setup.h"
#include "core/estimator_options.h"

namespace balins::cli {

struct SensorFlags {
  std::string sensors_file;  // --sensors
  std::string config_file;   // --config (its `sensors:` section)
  std::string lidar_topic, imu_topic, accel_unit;  // "" when not given
};

// Throws config::ConfigError (file, line, key) or std::invalid_argument.
config::SensorSetup resolveSensorSetup(const SensorFlags& flags);

// Noise, gravity, extrinsic and t_d guesses, the scan-line filter of a Livox
// and the declared accelerometer unit (for the still-period unit check).
void applySensorSetup(const config::SensorSetup& setup, EstimatorOptions* options);

// A dataset folder describes its sensors itself (sensors.yaml, imu.csv's
// header): a setup or --accel-unit that disagrees with it is refused, one
// that agrees is accepted. Throws std::invalid_argument saying why.
void checkFlagsForDataset(const SensorFlags& flags, const std::string& dataset_accel_unit);

// One line per rig-dependent option that neither the setup nor --config
// set (still the estimator's built-in value): the extrinsic guess, the IMU noise.
std::vector<std::string> defaultSensorWarnings(const config::SensorSetup& setup, const EstimatorOptions& options);

}  // namespace balins::cli
