// A sensor setup: everything balins needs to know about one recording rig
// that is not an estimator tuning knob (docs/sensor_setup.md). Read from a
// YAML file of its own (`balins run --sensors FILE`) or from the `sensors:`
// section of an estimator config (`--config FILE`), strictly: an unknown key,
// a wrong type or a value outside the allowed set is a config::ConfigError
// naming the file, the line and the key.
//
//   lidar:
//     topic: /livox/lidar          # bag topic
//     message: auto                # auto | pointcloud2 | livox_custom_msg (checked against the bag)
//     model: livox_avia            # livox_* raises the estimator's scan-line filter to scan_lines
//     frame_rate: 10               # Hz
//     scan_lines: 6
//     stamp: start                 # header.stamp marks the start | end of the sweep
//     point_time:                  # PointCloud2 per-point time
//       field: auto                # auto (known driver layouts) | none | a field name
//       type: float64              # with a name: int8 .. float64, checked against the cloud
//       unit: ns                   # with a name: s | ms | us | ns
//       reference: absolute        # with a name: relative (to the stamp) | absolute
//     ring_field: ring             # a field name, or none
//     intensity_field: intensity   # a field name, or none
//   imu:
//     topic: /livox/imu
//     accel_unit: g                # m/s^2 | g
//     axes: FLU                    # informational: the estimator needs no axis rule
//     gravity: 9.80665             # m/s^2
//     noise: {preset: r3live}      # or arw_deg_sqrt_h, vrw_m_s_sqrt_h, gyro_bias_std_deg_h,
//                                  #    accel_bias_std_mgal [, correlation_time_h,
//                                  #    gyro_turn_on_bias_deg_h, accel_turn_on_bias_mg]
//   extrinsic: {p_b_r: [x, y, z], R_b_r: {q_wxyz: [w, x, y, z]}}   # guess of T_b_r
//   time_delay: 0.0                # s, guess of t_d (t_imu = t_lidar + t_d)
//
// Every key has a default except that noise, extrinsic and time_delay may be
// absent: has_noise / has_extrinsic / has_time_delay then say so, and a run
// warns that it uses the estimator's defaults for them.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/config/yaml_reader.h"
#include "imu/imu_input.h"
#include "imu/imu_noise.h"

namespace balins::config {

enum class LidarMessage { kAuto, kPointCloud2, kLivoxCustomMsg };
enum class SweepStamp { kStart, kEnd };
enum class PointTimeReference { kRelative, kAbsolute };

// How a PointCloud2 carries each point's time.
struct PointTimeSetup {
  std::string field = "auto";     // "auto": match the known driver layouts; "none": no per-point time
  std::string type;               // datatype name (int8 .. float64); with a field name only
  double seconds_per_unit = 1.0;  // from unit: s 1, ms 1e-3, us 1e-6, ns 1e-9
  PointTimeReference reference = PointTimeReference::kRelative;
  bool isAuto() const { return field == "auto"; }
  bool isNone() const { return field == "none"; }
};

struct LidarSetup {
  std::string topic;
  LidarMessage message = LidarMessage::kAuto;
  std::string model = "other";
  double frame_rate = 10.0;  // Hz
  int scan_lines = 1;
  SweepStamp stamp = SweepStamp::kStart;
  PointTimeSetup point_time;
  std::string ring_field = "ring";            // "" for none
  std::string intensity_field = "intensity";  // "" for none
};

struct ImuSetup {
  std::string topic;
  AccelUnit accel_unit = AccelUnit::kMetersPerSecondSquared;
  std::string axes = "FLU";
  double gravity = 9.80665;  // m/s^2
  bool has_noise = false;
  ImuNoiseDatasheet noise;
};

struct SensorSetup {
  std::string source;  // the file (and section) it was read from, for messages
  LidarSetup lidar;
  ImuSetup imu;
  bool has_extrinsic = false;
  Eigen::Vector3d p_b_r = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_b_r = Eigen::Quaterniond::Identity();
  bool has_time_delay = false;
  double time_delay = 0.0;  // s
};

// A whole file holding a setup at its root.
SensorSetup loadSensorSetup(const std::string& path);
SensorSetup parseSensorSetup(const std::string& text, const std::string& source_name);
// The `sensors:` section of an estimator config; false (and *setup untouched)
// when the file has none. Keys outside the section are left to the
// estimator config reader.
bool loadSensorSection(const std::string& config_path, SensorSetup* setup);

// Reads the setup keys of `map` (the root or a `sensors:` section); the
// caller checks that nothing else is left in the document.
SensorSetup readSensorSetup(const YamlMap& map, const std::string& source);
// Datasheet noise figures of `noise` (a `preset` or the numbers); shared by
// sensor setups and the dataset's sensors.yaml.
ImuNoiseDatasheet readImuNoiseDatasheet(const YamlMap& noise);

// The setup as YAML that loadSensorSetup reads back (written beside a run's results).
std::string sensorSetupToYaml(const SensorSetup& setup);

}  // namespace balins::config
