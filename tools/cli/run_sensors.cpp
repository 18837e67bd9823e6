#include "tools/cli/run_sensors.h"

#include <algorithm>
#include <stdexcept>

namespace balins::cli {

namespace {

// A setup file or section given (flags aside).
bool setupGiven(const SensorFlags& f) {
  config::SensorSetup unused;
  return !f.sensors_file.empty() || (!f.config_file.empty() && config::loadSensorSection(f.config_file, &unused));
}

}  // namespace

config::SensorSetup resolveSensorSetup(const SensorFlags& f) {
  config::SensorSetup setup;
  setup.source = "defaults";
  const bool in_config = !f.config_file.empty() && config::loadSensorSection(f.config_file, &setup);
  if (!f.sensors_file.empty()) {
    if (in_config) {
      throw std::invalid_argument("two sensor setups: --sensors " + f.sensors_file + " and the sensors: section of " +
                                  f.config_file + "; keep one");
    }
    setup = config::loadSensorSetup(f.sensors_file);
  }
  if (!f.lidar_topic.empty()) setup.lidar.topic = f.lidar_topic;
  if (!f.imu_topic.empty()) setup.imu.topic = f.imu_topic;
  if (!f.accel_unit.empty()) setup.imu.accel_unit = parseAccelUnit(f.accel_unit);
  return setup;
}

void applySensorSetup(const config::SensorSetup& s, EstimatorOptions* o) {
  if (s.imu.has_noise) o->imu_noise = s.imu.noise;
  o->gravity.magnitude = s.imu.gravity;
  if (s.has_extrinsic) {
    o->calibration.p_b_r = s.p_b_r;
    o->calibration.q_b_r = s.q_b_r;
  }
  if (s.has_time_delay) o->calibration.time_delay = s.time_delay;
  // A Livox numbers its beams 0..scan_lines-1 and the filter keeps lines below scan_lines.
  if (s.lidar.model.rfind("livox", 0) == 0) {
    o->preprocess.scan_lines = std::max(o->preprocess.scan_lines, s.lidar.scan_lines);
  }
  o->initialization.declared_unit = s.imu.accel_unit;
}

void checkFlagsForDataset(const SensorFlags& f, const std::string& dataset_accel_unit) {
  if (setupGiven(f)) {
    throw std::invalid_argument("a dataset folder describes its sensors in its own sensors.yaml; a sensor setup (" +
                                (f.sensors_file.empty() ? f.config_file + ", sensors:" : "--sensors " + f.sensors_file) +
                                ") is for bags");
  }
  if (!f.lidar_topic.empty() || !f.imu_topic.empty()) {
    throw std::invalid_argument("--lidar-topic / --imu-topic are for bags; a dataset folder has no topics");
  }
  if (!f.accel_unit.empty() && accelUnitName(parseAccelUnit(f.accel_unit)) != dataset_accel_unit) {
    throw std::invalid_argument("--accel-unit " + f.accel_unit + " disagrees with the dataset, whose imu.csv header and "
                                "sensors.yaml (imu.accel_unit) say " + dataset_accel_unit +
                                "; fix sensors.yaml and the imu.csv header if the data is in another unit");
  }
}

std::vector<std::string> defaultSensorWarnings(const config::SensorSetup& setup, const EstimatorOptions& o) {
  const EstimatorOptions d;
  std::vector<std::string> w;
  if (!setup.has_extrinsic && o.calibration.p_b_r == d.calibration.p_b_r && o.calibration.q_b_r.coeffs() == d.calibration.q_b_r.coeffs()) {
    w.push_back("the extrinsic guess is the default (identity rotation, zero offset): set extrinsic in the sensor setup "
                "or calibration.extrinsic in --config; the estimate starts from it");
  }
  const ImuNoiseDatasheet& n = o.imu_noise;
  const ImuNoiseDatasheet& dn = d.imu_noise;
  if (!setup.imu.has_noise && n.arw_deg_sqrt_h == dn.arw_deg_sqrt_h && n.vrw_m_s_sqrt_h == dn.vrw_m_s_sqrt_h &&
      n.gyro_bias_std_deg_h == dn.gyro_bias_std_deg_h && n.accel_bias_std_mgal == dn.accel_bias_std_mgal) {
    w.push_back("the IMU noise is the default (ADIS16465 datasheet): set imu.noise in the sensor setup or the imu "
                "section of --config for this IMU");
  }
  return w;
}

}  // namespace balins::cli
