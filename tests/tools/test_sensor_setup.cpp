// Sensor setups (core/config/sensor_setup.h): every preset of configs/sensors
// loads, mistakes are errors naming file, line and key with the allowed
// values, a `sensors:` section of an estimator config is read by the setup
// reader and skipped by the estimator reader, and the writer reads back.
#include <catch2/catch.hpp>

#include <filesystem>

#include "core/config/sensor_setup.h"
#include "core/estimator_config.h"

using namespace balins::config;
using Catch::Contains;

namespace {

const std::string kPresets = std::string(BALINS_SOURCE_DIR) + "/configs/sensors";

SensorSetup parse(const std::string& text) { return parseSensorSetup(text, "setup.yaml"); }

}  // namespace

TEST_CASE("sensor setup: every preset loads and names its topics", "[config][sensor_setup]") {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kPresets)) {
    if (entry.path().extension() != ".yaml") continue;
    INFO(entry.path());
    const SensorSetup s = loadSensorSetup(entry.path().string());
    CHECK(!s.lidar.topic.empty());
    CHECK(!s.imu.topic.empty());
    CHECK(s.lidar.message != LidarMessage::kAuto);  // a preset says what its driver publishes
    ++count;
  }
  CHECK(count >= 9);  // Livox driver 1 and 2 (CustomMsg, PointCloud2), Ouster, Velodyne, Hesai, R3LIVE, WHU-Helmet
  const SensorSetup r3live = loadSensorSetup(kPresets + "/r3live.yaml");
  CHECK(r3live.imu.accel_unit == balins::AccelUnit::kStandardGravity);
  CHECK(r3live.imu.has_noise);
  CHECK(r3live.imu.noise.vrw_m_s_sqrt_h == 1.0);  // the published R3LIVE figure (imu_noise.h)
  CHECK(r3live.has_extrinsic);
  const SensorSetup livox2 = loadSensorSetup(kPresets + "/livox_ros_driver2_pointcloud2.yaml");
  CHECK(livox2.lidar.point_time.field == "timestamp");
  CHECK(livox2.lidar.point_time.seconds_per_unit == 1e-9);
  CHECK(livox2.lidar.point_time.reference == PointTimeReference::kAbsolute);
  CHECK(!livox2.has_extrinsic);
  CHECK(!livox2.imu.has_noise);
}

TEST_CASE("sensor setup: mistakes name the file, line and key", "[config][sensor_setup]") {
  CHECK_THROWS_WITH(parse("lidar:\n  topic: /a\n  stamp: middle\n"),
                    Contains("setup.yaml:3") && Contains("lidar.stamp") && Contains("start, end"));
  CHECK_THROWS_WITH(parse("imu:\n  accel_unit: mps\n"), Contains("imu.accel_unit") && Contains("m/s^2, g"));
  CHECK_THROWS_WITH(parse("lidar:\n  point_time: {field: stamp_ns}\n"),
                    Contains("lidar.point_time.type") && Contains("required with field 'stamp_ns'"));
  CHECK_THROWS_WITH(parse("lidar:\n  point_time: {field: auto, unit: ns}\n"), Contains("only with a field name"));
  CHECK_THROWS_WITH(parse("lidar:\n  point_time: {field: s, type: double, unit: s, reference: absolute}\n"),
                    Contains("unknown datatype 'double'") && Contains("float64"));
  CHECK_THROWS_WITH(parse("lidar:\n  point_time: {field: s, type: float64, unit: sec, reference: absolute}\n"),
                    Contains("lidar.point_time.unit") && Contains("s, ms, us, ns"));
  CHECK_THROWS_WITH(parse("imu:\n  topic: /imu\n  rate: 200\n"), Contains("setup.yaml:3") && Contains("imu.rate"));
  CHECK_THROWS_WITH(parse("extrinsic: {p_b_r: [0, 0, 0], R_b_r: [1, 0, 0, 0]}\n"), Contains("extrinsic.R_b_r"));
  CHECK_THROWS_WITH(parse("imu:\n  noise: {preset: adis}\n"), Contains("imu.noise.preset") && Contains("r3live"));
  const SensorSetup named = parse("lidar:\n  point_time: {field: ts, type: uint32, unit: us, reference: relative}\n"
                                  "  ring_field: none\n");
  CHECK(named.lidar.point_time.seconds_per_unit == 1e-6);
  CHECK(named.lidar.ring_field.empty());
  CHECK(!named.has_time_delay);
}

TEST_CASE("sensor setup: a sensors: section of an estimator config", "[config][sensor_setup]") {
  const std::string path = std::string(BALINS_TEST_TMP_DIR) + "/config_with_sensors.yaml";
  const auto write = [&](const std::string& text) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    REQUIRE(f);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  };
  write("model: ff_lins\nsensors:\n  lidar: {topic: /points}\n  imu: {topic: /imu, accel_unit: g}\n");
  SensorSetup s;
  REQUIRE(loadSensorSection(path, &s));
  CHECK(s.lidar.topic == "/points");
  CHECK(s.imu.accel_unit == balins::AccelUnit::kStandardGravity);
  CHECK(balins::loadEstimatorConfig(path).model == balins::MeasurementModel::kFfLins);
  // Each reader checks its own part: a typo inside the section, and one outside it.
  write("sensors:\n  lidar: {topc: /points}\n");
  CHECK_THROWS_WITH(loadSensorSection(path, &s), Contains(":2") && Contains("sensors.lidar.topc"));
  write("sensors:\n  lidar: {topic: /points}\nwindow_sise: 5\n");
  CHECK(loadSensorSection(path, &s));
  CHECK_THROWS_WITH(balins::loadEstimatorConfig(path), Contains("window_sise"));
  write("model: ba_lins\n");
  CHECK_FALSE(loadSensorSection(path, &s));
}

TEST_CASE("sensor setup: the writer reads back to the same setup", "[config][sensor_setup]") {
  const SensorSetup a = loadSensorSetup(kPresets + "/r3live.yaml");
  const SensorSetup b = parse(sensorSetupToYaml(a));
  CHECK(b.lidar.topic == a.lidar.topic);
  CHECK(b.lidar.message == a.lidar.message);
  CHECK(b.lidar.scan_lines == a.lidar.scan_lines);
  CHECK(b.imu.accel_unit == a.imu.accel_unit);
  CHECK(b.imu.noise.arw_deg_sqrt_h == a.imu.noise.arw_deg_sqrt_h);
  CHECK(b.imu.noise.gyro_turn_on_bias_deg_h == a.imu.noise.gyro_turn_on_bias_deg_h);
  CHECK(b.p_b_r == a.p_b_r);
  CHECK(b.q_b_r.coeffs() == a.q_b_r.coeffs());
  const SensorSetup c = loadSensorSetup(kPresets + "/ouster.yaml");
  const SensorSetup d = parse(sensorSetupToYaml(c));
  CHECK(d.lidar.point_time.field == "t");
  CHECK(d.lidar.point_time.type == "uint32");
  CHECK(d.lidar.point_time.seconds_per_unit == 1e-9);
  CHECK(!d.has_extrinsic);
  CHECK(!d.imu.has_noise);
}
