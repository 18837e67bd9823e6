#include "core/config/sensor_setup.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace balins::config {

namespace {

template <class E>
using Names = std::vector<std::pair<const char*, E>>;

const Names<LidarMessage> kMessageNames = {
    {"auto", LidarMessage::kAuto}, {"pointcloud2", LidarMessage::kPointCloud2},
    {"livox_custom_msg", LidarMessage::kLivoxCustomMsg}};
const Names<SweepStamp> kStampNames = {{"start", SweepStamp::kStart}, {"end", SweepStamp::kEnd}};
const Names<PointTimeReference> kReferenceNames = {{"relative", PointTimeReference::kRelative},
                                                   {"absolute", PointTimeReference::kAbsolute}};
const Names<double> kUnitNames = {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"ns", 1e-9}};
const Names<AccelUnit> kAccelUnitNames = {{"m/s^2", AccelUnit::kMetersPerSecondSquared},
                                          {"g", AccelUnit::kStandardGravity}};
// sensor_msgs/PointField datatype names.
const std::vector<const char*> kDatatypeNames = {"int8",   "uint8",  "int16",   "uint16",
                                                 "int32",  "uint32", "float32", "float64"};

template <class E>
E readChoice(const YamlMap& m, const std::string& key, const Names<E>& names, E fallback) {
  if (!m.has(key)) return fallback;
  const std::string s = m.getString(key);
  std::string known;
  for (const auto& n : names) {
    if (s == n.first) return n.second;
    known += (known.empty() ? "" : ", ") + std::string(n.first);
  }
  m.fail(key, "unknown value '" + s + "' (expected one of: " + known + ")");
}

template <class E>
const char* nameOf(const Names<E>& names, E value) {
  for (const auto& n : names) {
    if (n.second == value) return n.first;
  }
  return "?";
}

double positive(const YamlMap& m, const std::string& key, double fallback) {
  const double v = m.getDouble(key, fallback);
  if (!(v > 0.0)) m.fail(key, "must be > 0");
  return v;
}

double nonNegative(const YamlMap& m, const std::string& key, double fallback) {
  const double v = m.getDouble(key, fallback);
  if (!(v >= 0.0)) m.fail(key, "must be >= 0");
  return v;
}

double nonNegative(const YamlMap& m, const std::string& key) {
  const double v = m.getDouble(key);
  if (!(v >= 0.0)) m.fail(key, "must be >= 0");
  return v;
}

// A field name, or "none" for "do not read it" (stored as "").
std::string optionalField(const YamlMap& m, const std::string& key, const std::string& fallback) {
  const std::string s = m.getString(key, fallback);
  if (s.empty()) m.fail(key, "must be a field name or none");
  return s == "none" ? std::string() : s;
}

PointTimeSetup readPointTime(const YamlMap& m) {
  PointTimeSetup t;
  t.field = m.getString("field", t.field);
  if (t.field.empty()) m.fail("field", "must be auto, none or a field name");
  const bool named = !t.isAuto() && !t.isNone();
  for (const char* key : {"type", "unit", "reference"}) {
    if (named && !m.has(key)) m.fail(key, "required with field '" + t.field + "' (unit and reference of the field)");
    if (!named && m.has(key)) m.fail(key, "only with a field name, not with field: " + t.field);
  }
  if (!named) return t;
  t.type = m.getString("type");
  bool known = false;
  std::string list;
  for (const char* d : kDatatypeNames) {
    known = known || t.type == d;
    list += (list.empty() ? "" : ", ") + std::string(d);
  }
  if (!known) m.fail("type", "unknown datatype '" + t.type + "' (expected one of: " + list + ")");
  t.seconds_per_unit = readChoice(m, "unit", kUnitNames, 1.0);
  t.reference = readChoice(m, "reference", kReferenceNames, t.reference);
  return t;
}

LidarSetup readLidar(const YamlMap& m) {
  LidarSetup l;
  l.topic = m.getString("topic", l.topic);
  l.message = readChoice(m, "message", kMessageNames, l.message);
  l.model = m.getString("model", l.model);
  l.frame_rate = positive(m, "frame_rate", l.frame_rate);
  l.scan_lines = m.getInt("scan_lines", l.scan_lines);
  if (l.scan_lines < 1 || l.scan_lines > 256) m.fail("scan_lines", "must be in 1..256");
  l.stamp = readChoice(m, "stamp", kStampNames, l.stamp);
  if (m.has("point_time")) l.point_time = readPointTime(m.getMap("point_time"));
  l.ring_field = optionalField(m, "ring_field", l.ring_field);
  l.intensity_field = optionalField(m, "intensity_field", l.intensity_field);
  return l;
}

ImuSetup readImu(const YamlMap& m) {
  ImuSetup i;
  i.topic = m.getString("topic", i.topic);
  i.accel_unit = readChoice(m, "accel_unit", kAccelUnitNames, i.accel_unit);
  i.axes = m.getString("axes", i.axes);
  i.gravity = positive(m, "gravity", i.gravity);
  i.has_noise = m.has("noise");
  if (i.has_noise) i.noise = readImuNoiseDatasheet(m.getMap("noise"));
  return i;
}

std::string number(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

}  // namespace

ImuNoiseDatasheet readImuNoiseDatasheet(const YamlMap& noise) {
  ImuNoiseDatasheet d;
  if (noise.has("preset")) {
    try {
      d = imuNoisePreset(noise.getString("preset"));
    } catch (const std::invalid_argument& e) {
      noise.fail("preset", e.what());
    }
    return d;
  }
  d.arw_deg_sqrt_h = nonNegative(noise, "arw_deg_sqrt_h");
  d.vrw_m_s_sqrt_h = nonNegative(noise, "vrw_m_s_sqrt_h");
  d.gyro_bias_std_deg_h = nonNegative(noise, "gyro_bias_std_deg_h");
  d.accel_bias_std_mgal = nonNegative(noise, "accel_bias_std_mgal");
  d.correlation_time_h = positive(noise, "correlation_time_h", d.correlation_time_h);
  // Not stated in the file: 0, i.e. the estimator keeps its own initial bias prior.
  d.gyro_turn_on_bias_deg_h = nonNegative(noise, "gyro_turn_on_bias_deg_h", 0.0);
  d.accel_turn_on_bias_mg = nonNegative(noise, "accel_turn_on_bias_mg", 0.0);
  return d;
}

SensorSetup readSensorSetup(const YamlMap& map, const std::string& source) {
  SensorSetup s;
  s.source = source;
  if (map.has("lidar")) s.lidar = readLidar(map.getMap("lidar"));
  if (map.has("imu")) s.imu = readImu(map.getMap("imu"));
  s.has_extrinsic = map.has("extrinsic");
  if (s.has_extrinsic) {
    const YamlMap ext = map.getMap("extrinsic");
    s.p_b_r = ext.getVector3("p_b_r");
    s.q_b_r = ext.getRotation("R_b_r");
  }
  s.has_time_delay = map.has("time_delay");
  s.time_delay = map.getDouble("time_delay", s.time_delay);
  if (std::abs(s.time_delay) > 1.0) map.fail("time_delay", "must be within +-1 s (a LiDAR sweep lasts ~0.1 s)");
  return s;
}

SensorSetup loadSensorSetup(const std::string& path) {
  const YamlDocument doc = YamlDocument::loadFile(path);
  SensorSetup s = readSensorSetup(doc.root(), path);
  doc.requireAllConsumed();
  return s;
}

SensorSetup parseSensorSetup(const std::string& text, const std::string& source_name) {
  const YamlDocument doc = YamlDocument::parse(text, source_name);
  SensorSetup s = readSensorSetup(doc.root(), source_name);
  doc.requireAllConsumed();
  return s;
}

bool loadSensorSection(const std::string& config_path, SensorSetup* setup) {
  const YamlDocument doc = YamlDocument::loadFile(config_path);
  if (!doc.root().has("sensors")) return false;
  *setup = readSensorSetup(doc.root().getMap("sensors"), config_path + " (sensors)");
  doc.requireAllConsumedUnder("sensors");
  return true;
}

std::string sensorSetupToYaml(const SensorSetup& s) {
  std::ostringstream os;
  const LidarSetup& l = s.lidar;
  const PointTimeSetup& t = l.point_time;
  const auto field = [](const std::string& f) { return f.empty() ? std::string("none") : f; };
  os << "# balins sensor setup (core/config/sensor_setup.h)\nlidar:\n"
     << "  topic: \"" << l.topic << "\"\n  message: " << nameOf(kMessageNames, l.message) << "\n  model: " << l.model
     << "\n  frame_rate: " << number(l.frame_rate) << "\n  scan_lines: " << l.scan_lines
     << "\n  stamp: " << nameOf(kStampNames, l.stamp) << "\n  point_time: {field: " << t.field;
  if (!t.isAuto() && !t.isNone()) {
    os << ", type: " << t.type << ", unit: " << nameOf(kUnitNames, t.seconds_per_unit)
       << ", reference: " << nameOf(kReferenceNames, t.reference);
  }
  os << "}\n  ring_field: " << field(l.ring_field) << "\n  intensity_field: " << field(l.intensity_field)
     << "\nimu:\n  topic: \"" << s.imu.topic << "\"\n  accel_unit: " << nameOf(kAccelUnitNames, s.imu.accel_unit)
     << "\n  axes: " << s.imu.axes << "\n  gravity: " << number(s.imu.gravity) << "\n";
  if (s.imu.has_noise) {
    const ImuNoiseDatasheet& n = s.imu.noise;
    os << "  noise: {arw_deg_sqrt_h: " << number(n.arw_deg_sqrt_h) << ", vrw_m_s_sqrt_h: " << number(n.vrw_m_s_sqrt_h)
       << ", gyro_bias_std_deg_h: " << number(n.gyro_bias_std_deg_h)
       << ", accel_bias_std_mgal: " << number(n.accel_bias_std_mgal)
       << ", correlation_time_h: " << number(n.correlation_time_h)
       << ", gyro_turn_on_bias_deg_h: " << number(n.gyro_turn_on_bias_deg_h)
       << ", accel_turn_on_bias_mg: " << number(n.accel_turn_on_bias_mg) << "}\n";
  }
  if (s.has_extrinsic) {
    os << "extrinsic: {p_b_r: [" << number(s.p_b_r.x()) << ", " << number(s.p_b_r.y()) << ", " << number(s.p_b_r.z())
       << "], R_b_r: {q_wxyz: [" << number(s.q_b_r.w()) << ", " << number(s.q_b_r.x()) << ", "
       << number(s.q_b_r.y()) << ", " << number(s.q_b_r.z()) << "]}}\n";
  }
  if (s.has_time_delay) os << "time_delay: " << number(s.time_delay) << "\n";
  return os.str();
}

}  // namespace balins::config
