#include "tools/dataset/dataset_io.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/config/sensor_setup.h"
#include "core/config/yaml_reader.h"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the PLY reader/writer assumes a little-endian host"
#endif

namespace balins::dataset {

namespace {

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& msg) {
  std::ostringstream os;
  os << path;
  if (line > 0) os << ":" << line;
  os << ": " << msg;
  throw DatasetError(os.str());
}

std::ofstream openOut(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw DatasetError(path + ": cannot open for writing");
  return out;
}

void closeOut(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw DatasetError(path + ": write failed");
}

std::ifstream openIn(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DatasetError(path + ": cannot open " + what + " (missing file?)");
  return in;
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// Parses a whole field as a finite double, else fails naming the column.
double parseNumber(const std::string& field, const std::string& path, std::size_t line, const std::string& column) {
  const char* b = field.c_str();
  while (*b == ' ') ++b;
  char* end = nullptr;
  const double v = std::strtod(b, &end);
  while (end && *end == ' ') ++end;
  if (end == b || (end && *end != '\0')) fail(path, line, "column '" + column + "': '" + field + "' is not a number");
  if (!std::isfinite(v)) fail(path, line, "column '" + column + "': non-finite value '" + field + "'");
  return v;
}

long long parseInteger(const std::string& field, const std::string& path, std::size_t line, const std::string& column) {
  const char* b = field.c_str();
  char* end = nullptr;
  const long long v = std::strtoll(b, &end, 10);
  if (end == b || *end != '\0') fail(path, line, "column '" + column + "': '" + field + "' is not an integer");
  return v;
}

// Reads the lines of a text file; skips nothing (callers handle headers).
std::vector<std::string> readLines(const std::string& path, const char* what) {
  std::ifstream in = openIn(path, what);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  return lines;
}

std::string vec3(const Eigen::Vector3d& v) {
  return "[" + formatDouble(v.x()) + ", " + formatDouble(v.y()) + ", " + formatDouble(v.z()) + "]";
}

std::string quatWxyz(const Eigen::Quaterniond& q) {
  return "{q_wxyz: [" + formatDouble(q.w()) + ", " + formatDouble(q.x()) + ", " + formatDouble(q.y()) + ", " +
         formatDouble(q.z()) + "]}";
}

// Converts a config reader error into a DatasetError (same message).
template <typename F>
auto withConfigErrors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const config::ConfigError& e) {
    throw DatasetError(e.what());
  }
}

}  // namespace

std::string formatDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// ------------------------------------------------------------------- imu.csv

std::string imuCsvHeader(const std::string& accel_unit) {
  if (accel_unit == "m/s^2") return "t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_m_s2,ay_m_s2,az_m_s2";
  if (accel_unit == "g") return "t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_g,ay_g,az_g";
  throw DatasetError("imu.csv: unknown accel unit '" + accel_unit + "' (m/s^2 or g)");
}

void writeImuCsv(const std::string& path, const std::vector<ImuSample>& samples, const std::string& accel_unit) {
  std::ofstream out = openOut(path);
  out << imuCsvHeader(accel_unit) << "\n";
  for (const auto& s : samples) {
    out << formatDouble(s.t);
    for (int i = 0; i < 3; ++i) out << "," << formatDouble(s.gyro[i]);
    for (int i = 0; i < 3; ++i) out << "," << formatDouble(s.accel[i]);
    out << "\n";
  }
  closeOut(out, path);
}

ImuCsvReader::ImuCsvReader(const std::string& path, double gap_limit)
    : path_(path), in_(openIn(path, "the IMU file")), gap_limit_(gap_limit) {
  std::string header;
  if (!std::getline(in_, header)) fail(path, 0, "empty file (expected a header line and samples)");
  if (!header.empty() && header.back() == '\r') header.pop_back();
  line_ = 1;
  if (header == imuCsvHeader("m/s^2")) {
    accel_unit_ = "m/s^2";
  } else if (header == imuCsvHeader("g")) {
    accel_unit_ = "g";
  } else {
    fail(path, 1, "unknown header '" + header + "', expected '" + imuCsvHeader("m/s^2") + "' or '" +
                      imuCsvHeader("g") + "'");
  }
}

bool ImuCsvReader::next(ImuSample* sample) {
  static const char* kCols[7] = {"t", "gx", "gy", "gz", "ax", "ay", "az"};
  std::string text;
  if (!std::getline(in_, text)) {
    if (count_ == 0) fail(path_, 0, "no IMU samples after the header");
    return false;
  }
  ++line_;
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (text.empty()) {
    if (in_.peek() == std::char_traits<char>::eof()) return next(sample);  // a trailing newline
    fail(path_, line_, "empty line");
  }
  const auto f = splitCsv(text);
  if (f.size() != 7) fail(path_, line_, "expected 7 comma-separated values, found " + std::to_string(f.size()));
  double v[7];
  for (int k = 0; k < 7; ++k) v[k] = parseNumber(f[k], path_, line_, kCols[k]);
  ImuSample s;
  s.t = v[0];
  s.gyro = Eigen::Vector3d(v[1], v[2], v[3]);
  s.accel = Eigen::Vector3d(v[4], v[5], v[6]);
  if (count_ > 0) {
    const double dt = s.t - previous_t_;
    if (!(dt > 0.0)) {
      fail(path_, line_, "timestamp " + formatDouble(s.t) + " is not after the previous one (" +
                             formatDouble(previous_t_) + ")");
    }
    if (gap_limit_ > 0.0 && dt > gap_limit_) gaps_.push_back({line_, s.t, dt});
  }
  ++count_;
  previous_t_ = s.t;
  *sample = s;
  return true;
}

std::vector<ImuSample> readImuCsv(const std::string& path, std::string* accel_unit, double gap_limit,
                                  std::vector<ImuGap>* gaps) {
  ImuCsvReader reader(path, gap_limit);
  *accel_unit = reader.accelUnit();
  std::vector<ImuSample> samples;
  ImuSample s;
  while (reader.next(&s)) samples.push_back(s);
  if (gaps) *gaps = reader.gaps();
  return samples;
}

// ------------------------------------------------------------------ PLY frames

namespace {
// How a property's bytes are read; decided once from the header's type name
// (comparing the type strings for every point was ~10 % of `balins run`).
enum class PlyKind { kDouble, kFloat, kUint8, kUint16, kUint32, kSkipped };

PlyKind plyKind(const std::string& t) {
  if (t == "double" || t == "float64") return PlyKind::kDouble;
  if (t == "float" || t == "float32") return PlyKind::kFloat;
  if (t == "uchar" || t == "uint8") return PlyKind::kUint8;
  if (t == "ushort" || t == "uint16") return PlyKind::kUint16;
  if (t == "uint" || t == "uint32") return PlyKind::kUint32;
  return PlyKind::kSkipped;  // other types are skipped by the reader (read as 0)
}

struct PlyProperty {
  std::string name;
  std::string type;  // float, double, uchar
  std::size_t offset = 0;
  PlyKind kind = PlyKind::kSkipped;
};

std::size_t plyTypeSize(const std::string& t) {
  if (t == "float" || t == "float32" || t == "int" || t == "uint" || t == "int32" || t == "uint32") return 4;
  if (t == "double" || t == "float64") return 8;
  if (t == "uchar" || t == "uint8" || t == "char" || t == "int8") return 1;
  if (t == "ushort" || t == "short" || t == "uint16" || t == "int16") return 2;
  return 0;
}

double readProperty(const char* rec, const PlyProperty& p) {
  switch (p.kind) {
    case PlyKind::kDouble: {
      double v;
      std::memcpy(&v, rec + p.offset, 8);
      return v;
    }
    case PlyKind::kFloat: {
      float v;
      std::memcpy(&v, rec + p.offset, 4);
      return v;
    }
    case PlyKind::kUint8:
      return static_cast<unsigned char>(rec[p.offset]);
    case PlyKind::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, rec + p.offset, 2);
      return v;
    }
    case PlyKind::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, rec + p.offset, 4);
      return v;
    }
    case PlyKind::kSkipped:
      break;
  }
  return 0.0;
}
}  // namespace

void writePlyFrame(const std::string& path, const LidarFrame& frame, int frame_index) {
  std::ofstream out = openOut(path);
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment balins lidar frame; point time = frame_timestamp + time_offset (s)\n"
      << "comment frame_timestamp " << formatDouble(frame.timestamp) << "\n"
      << "comment frame_index " << frame_index << "\n"
      << "element vertex " << frame.points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\nproperty float intensity\n"
      << "property float time_offset\nproperty uchar line\nproperty uchar tag\nend_header\n";
  // Vertex layout: 5 float32 (x, y, z, intensity, time_offset) + 2 uchar = 22 bytes.
  std::vector<char> buf(frame.points.size() * 22);
  char* w = buf.data();
  for (const auto& p : frame.points) {
    const float v[5] = {static_cast<float>(p.p.x()), static_cast<float>(p.p.y()), static_cast<float>(p.p.z()),
                        p.intensity, static_cast<float>(p.time_offset)};
    std::memcpy(w, v, 20);
    w[20] = static_cast<char>(p.line);
    w[21] = static_cast<char>(p.tag);
    w += 22;
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  closeOut(out, path);
}

LidarFrame readPlyFrame(const std::string& path, int* frame_index) {
  std::ifstream in = openIn(path, "the LiDAR frame");
  std::string line;
  std::size_t ln = 0;
  auto next = [&]() {
    if (!std::getline(in, line)) fail(path, ln, "truncated PLY header (no end_header)");
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  next();
  if (line != "ply") fail(path, 1, "not a PLY file (first line '" + line + "')");
  bool have_ts = false, have_format = false;
  double ts = 0.0;
  long long n_vertex = -1;
  int index = -1;
  std::vector<PlyProperty> props;
  std::size_t stride = 0;
  for (;;) {
    next();
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "end_header") break;
    if (kw == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian") fail(path, ln, "format '" + fmt + "' not supported (binary_little_endian)");
      have_format = true;
    } else if (kw == "comment") {
      std::string key, val;
      ls >> key >> val;
      if (key == "frame_timestamp") {
        ts = parseNumber(val, path, ln, "frame_timestamp");
        have_ts = true;
      } else if (key == "frame_index") {
        index = static_cast<int>(parseInteger(val, path, ln, "frame_index"));
      }
    } else if (kw == "element") {
      std::string name, count;
      ls >> name >> count;
      if (name != "vertex") fail(path, ln, "unexpected element '" + name + "' (only vertex)");
      n_vertex = parseInteger(count, path, ln, "vertex count");
      if (n_vertex < 0) fail(path, ln, "negative vertex count");
    } else if (kw == "property") {
      PlyProperty p;
      ls >> p.type >> p.name;
      const std::size_t sz = plyTypeSize(p.type);
      if (sz == 0) fail(path, ln, "unsupported property type '" + p.type + "'");
      p.offset = stride;
      p.kind = plyKind(p.type);
      stride += sz;
      props.push_back(p);
    } else {
      fail(path, ln, "unexpected header line '" + line + "'");
    }
  }
  if (!have_format) fail(path, 0, "PLY header has no format line");
  if (!have_ts) fail(path, 0, "PLY header lacks the 'comment frame_timestamp <s>' line");
  if (n_vertex < 0) fail(path, 0, "PLY header lacks 'element vertex N'");
  auto find = [&](const std::string& name, bool required) -> const PlyProperty* {
    for (const auto& p : props) {
      if (p.name == name) return &p;
    }
    if (required) fail(path, 0, "PLY header lacks the vertex property '" + name + "'");
    return nullptr;
  };
  const PlyProperty* px = find("x", true);
  const PlyProperty* py = find("y", true);
  const PlyProperty* pz = find("z", true);
  const PlyProperty* pt = find("time_offset", true);
  const PlyProperty* pi = find("intensity", false);
  const PlyProperty* pl = find("line", false);
  const PlyProperty* pg = find("tag", false);
  const std::size_t body = static_cast<std::size_t>(n_vertex) * stride;
  std::vector<char> buf(body);
  in.read(buf.data(), static_cast<std::streamsize>(body));
  if (static_cast<std::size_t>(in.gcount()) != body) {
    fail(path, 0, "truncated: header promises " + std::to_string(n_vertex) + " vertices (" + std::to_string(body) +
                      " bytes), file has " + std::to_string(in.gcount()) + " bytes of data");
  }
  if (in.peek() != std::char_traits<char>::eof()) fail(path, 0, "trailing bytes after the last vertex");
  LidarFrame frame;
  frame.timestamp = ts;
  frame.points.resize(static_cast<std::size_t>(n_vertex));
  for (std::size_t k = 0; k < frame.points.size(); ++k) {
    const char* rec = buf.data() + k * stride;
    LidarPoint& p = frame.points[k];
    p.p = Eigen::Vector3d(readProperty(rec, *px), readProperty(rec, *py), readProperty(rec, *pz));
    p.time_offset = readProperty(rec, *pt);
    p.intensity = pi ? static_cast<float>(readProperty(rec, *pi)) : 0.0f;
    p.line = pl ? static_cast<std::uint8_t>(readProperty(rec, *pl)) : 0;
    p.tag = pg ? static_cast<std::uint8_t>(readProperty(rec, *pg)) : 0;
    if (!p.p.allFinite() || !std::isfinite(p.time_offset) || !std::isfinite(p.intensity)) {
      fail(path, 0, "vertex " + std::to_string(k) + ": non-finite value");
    }
  }
  if (frame_index) *frame_index = index;
  return frame;
}

// ------------------------------------------------------------------ index.csv

void writeFrameIndex(const std::string& path, const std::vector<FrameIndexEntry>& entries) {
  std::ofstream out = openOut(path);
  out << "index,timestamp_s,file,points\n";
  for (const auto& e : entries) {
    out << e.index << "," << formatDouble(e.timestamp) << "," << e.file << "," << e.points << "\n";
  }
  closeOut(out, path);
}

FrameIndexReader::FrameIndexReader(const std::string& path) : path_(path), in_(openIn(path, "the frame index")) {
  if (!nextLine() || text_ != "index,timestamp_s,file,points") {
    fail(path, 1, "expected the header 'index,timestamp_s,file,points'");
  }
}

bool FrameIndexReader::nextLine() {
  if (!std::getline(in_, text_)) return false;
  ++line_;
  if (!text_.empty() && text_.back() == '\r') text_.pop_back();
  return true;
}

bool FrameIndexReader::next(FrameIndexEntry* entry) {
  if (!nextLine()) return false;
  const std::size_t ln = line_;
  if (text_.empty() && in_.peek() == std::char_traits<char>::eof()) return false;  // a trailing newline
  const auto f = splitCsv(text_);
  if (f.size() != 4) fail(path_, ln, "expected 4 comma-separated values, found " + std::to_string(f.size()));
  FrameIndexEntry e;
  e.index = static_cast<int>(parseInteger(f[0], path_, ln, "index"));
  e.timestamp = parseNumber(f[1], path_, ln, "timestamp_s");
  e.file = f[2];
  const long long n = parseInteger(f[3], path_, ln, "points");
  if (n < 0) fail(path_, ln, "negative point count");
  e.points = static_cast<std::size_t>(n);
  if (e.index != static_cast<int>(count_)) {
    fail(path_, ln, "frame index " + std::to_string(e.index) + ", expected " + std::to_string(count_));
  }
  if (e.file.empty() || e.file.find('/') != std::string::npos) fail(path_, ln, "file '" + e.file + "' must be a plain name");
  if (count_ > 0 && !(e.timestamp > previous_timestamp_)) {
    fail(path_, ln, "timestamp " + formatDouble(e.timestamp) + " is not after the previous frame's (" +
                        formatDouble(previous_timestamp_) + ")");
  }
  ++count_;
  previous_timestamp_ = e.timestamp;
  *entry = std::move(e);
  return true;
}

std::vector<FrameIndexEntry> readFrameIndex(const std::string& path) {
  FrameIndexReader reader(path);
  std::vector<FrameIndexEntry> out;
  FrameIndexEntry e;
  while (reader.next(&e)) out.push_back(e);
  out.shrink_to_fit();
  return out;
}

// ---------------------------------------------------------------- sensors.yaml

namespace {
// The number under key (required), checked >= 0.
double nonNegative(const config::YamlMap& m, const std::string& key) {
  const double value = m.getDouble(key);
  if (value < 0.0) m.fail(key, "must be >= 0, found " + formatDouble(value));
  return value;
}

}  // namespace

void writeSensorsYaml(const std::string& path, const DatasetSensors& s) {
  std::ofstream out = openOut(path);
  out << "# balins dataset: sensor description. Extrinsic and time delay are initial GUESSES.\n"
      << "imu:\n"
      << "  rate: " << formatDouble(s.imu_rate) << "            # Hz\n"
      << "  accel_unit: " << s.accel_unit << "      # unit of the accel columns of imu.csv (m/s^2 | g)\n"
      << "  axes: " << s.imu_axes << "\n"
      << "  gravity: " << formatDouble(s.gravity) << "     # m/s^2\n"
      << "  noise:\n"
      << "    arw_deg_sqrt_h: " << formatDouble(s.imu_noise.arw_deg_sqrt_h) << "\n"
      << "    vrw_m_s_sqrt_h: " << formatDouble(s.imu_noise.vrw_m_s_sqrt_h) << "\n"
      << "    gyro_bias_std_deg_h: " << formatDouble(s.imu_noise.gyro_bias_std_deg_h) << "\n"
      << "    accel_bias_std_mgal: " << formatDouble(s.imu_noise.accel_bias_std_mgal) << "\n"
      << "    correlation_time_h: " << formatDouble(s.imu_noise.correlation_time_h) << "\n"
      << "    gyro_turn_on_bias_deg_h: " << formatDouble(s.imu_noise.gyro_turn_on_bias_deg_h)
      << "   # datasheet 1-sigma turn-on bias (repeatability); 0: not stated\n"
      << "    accel_turn_on_bias_mg: " << formatDouble(s.imu_noise.accel_turn_on_bias_mg) << "\n"
      << "lidar:\n"
      << "  model: " << s.lidar_model << "\n"
      << "  frame_rate: " << formatDouble(s.lidar_rate) << "      # Hz\n"
      << "  scan_lines: " << s.scan_lines << "\n"
      << "  min_range: " << formatDouble(s.min_range) << "     # m\n"
      << "  max_range: " << formatDouble(s.max_range) << "     # m\n"
      << "  range_noise_std: " << formatDouble(s.range_noise_std) << "   # m\n"
      << "extrinsic:   # T_b_r: the LiDAR frame r in the IMU frame b\n"
      << "  p_b_r: " << vec3(s.p_b_r) << "\n"
      << "  R_b_r: " << quatWxyz(s.q_b_r) << "\n"
      << "time_delay: " << formatDouble(s.time_delay) << "   # t_d (s): t_imu = t_lidar + t_d\n";
  closeOut(out, path);
}

DatasetSensors readSensorsYaml(const std::string& path) {
  return withConfigErrors([&] {
    auto doc = config::YamlDocument::loadFile(path);
    const auto root = doc.root();
    DatasetSensors s;
    const auto imu = root.getMap("imu");
    s.imu_rate = imu.getDouble("rate");
    if (!(s.imu_rate > 0.0)) imu.fail("rate", "must be > 0");
    s.accel_unit = imu.getString("accel_unit");
    if (s.accel_unit != "m/s^2" && s.accel_unit != "g") imu.fail("accel_unit", "must be m/s^2 or g");
    s.imu_axes = imu.getString("axes", s.imu_axes);
    s.gravity = imu.getDouble("gravity", s.gravity);
    s.imu_noise = config::readImuNoiseDatasheet(imu.getMap("noise"));
    const auto lidar = root.getMap("lidar");
    s.lidar_model = lidar.getString("model");
    s.lidar_rate = lidar.getDouble("frame_rate");
    if (!(s.lidar_rate > 0.0)) lidar.fail("frame_rate", "must be > 0");
    s.scan_lines = lidar.getInt("scan_lines", s.scan_lines);
    s.min_range = lidar.getDouble("min_range", s.min_range);
    s.max_range = lidar.getDouble("max_range", s.max_range);
    s.range_noise_std = lidar.getDouble("range_noise_std", s.range_noise_std);
    const auto ext = root.getMap("extrinsic");
    s.p_b_r = ext.getVector3("p_b_r");
    s.q_b_r = ext.getRotation("R_b_r");
    s.time_delay = root.getDouble("time_delay", 0.0);
    doc.requireAllConsumed();
    return s;
  });
}

namespace {
void writeImuErrorTruth(std::ostream& out, const ImuErrorTruth& e) {
  out << "imu_errors:   # the TRUE IMU errors of this run (sensors.yaml has the datasheet figures)\n"
      << "  gyro_turn_on_bias_rad_s: " << vec3(e.gyro_turn_on_bias) << "   # drawn once, constant over the run\n"
      << "  accel_turn_on_bias_m_s2: " << vec3(e.accel_turn_on_bias) << "\n"
      << "  gyro_turn_on_bias_std_deg_h: " << formatDouble(e.gyro_turn_on_bias_std_deg_h)
      << "   # the 1 sigma they were drawn from\n"
      << "  accel_turn_on_bias_std_mg: " << formatDouble(e.accel_turn_on_bias_std_mg) << "\n"
      << "  gyro_scale_factor_ppm: " << vec3(e.gyro_scale_factor_ppm) << "   # x, y, z\n"
      << "  accel_scale_factor_ppm: " << vec3(e.accel_scale_factor_ppm) << "\n"
      << "  gyro_misalignment_deg: " << vec3(e.gyro_misalignment_deg) << "   # axis pairs xy, xz, yz\n"
      << "  accel_misalignment_deg: " << vec3(e.accel_misalignment_deg) << "\n"
      << "  in_run_bias: {enabled: " << (e.in_run_bias ? "true" : "false")
      << ", gyro_bias_std_deg_h: " << formatDouble(e.gyro_bias_std_deg_h)
      << ", accel_bias_std_mgal: " << formatDouble(e.accel_bias_std_mgal)
      << ", correlation_time_h: " << formatDouble(e.correlation_time_h) << "}   # Gauss-Markov\n";
}

ImuErrorTruth readImuErrorTruth(const config::YamlMap& m) {
  ImuErrorTruth e;
  e.gyro_turn_on_bias = m.getVector3("gyro_turn_on_bias_rad_s");
  e.accel_turn_on_bias = m.getVector3("accel_turn_on_bias_m_s2");
  e.gyro_turn_on_bias_std_deg_h = nonNegative(m, "gyro_turn_on_bias_std_deg_h");
  e.accel_turn_on_bias_std_mg = nonNegative(m, "accel_turn_on_bias_std_mg");
  e.gyro_scale_factor_ppm = m.getVector3("gyro_scale_factor_ppm");
  e.accel_scale_factor_ppm = m.getVector3("accel_scale_factor_ppm");
  e.gyro_misalignment_deg = m.getVector3("gyro_misalignment_deg");
  e.accel_misalignment_deg = m.getVector3("accel_misalignment_deg");
  const auto gm = m.getMap("in_run_bias");
  e.in_run_bias = gm.getBool("enabled");
  e.gyro_bias_std_deg_h = nonNegative(gm, "gyro_bias_std_deg_h");
  e.accel_bias_std_mgal = nonNegative(gm, "accel_bias_std_mgal");
  e.correlation_time_h = gm.getDouble("correlation_time_h");
  if (!(e.correlation_time_h > 0.0)) gm.fail("correlation_time_h", "must be > 0");
  return e;
}
}  // namespace

void writeTruthYaml(const std::string& path, const DatasetTruth& t) {
  std::ofstream out = openOut(path);
  out << "# balins simulator: the TRUE values behind this dataset (not for the estimator's input).\n"
      << "sequence: " << t.sequence << "\n"
      << "seed: " << t.seed << "\n"
      << "extrinsic:   # T_b_r: the LiDAR frame r in the IMU frame b\n"
      << "  p_b_r: " << vec3(t.p_b_r) << "\n"
      << "  R_b_r: " << quatWxyz(t.q_b_r) << "\n"
      << "time_delay: " << formatDouble(t.time_delay) << "   # t_d (s): t_imu = t_lidar + t_d\n"
      << "gravity: " << formatDouble(t.gravity) << "\n"
      << "earth_rotation: {enabled: " << (t.earth_rotation ? "true" : "false")
      << ", latitude_deg: " << formatDouble(t.latitude_deg) << ", w_x_azimuth_deg: " << formatDouble(t.w_x_azimuth_deg)
      << "}\n"
      << "still_start: " << formatDouble(t.still_start) << "   # s of stillness at the start\n"
      << "distance: " << formatDouble(t.distance) << "   # m travelled\n";
  writeImuErrorTruth(out, t.imu_errors);
  closeOut(out, path);
}

DatasetTruth readTruthYaml(const std::string& path) {
  return withConfigErrors([&] {
    auto doc = config::YamlDocument::loadFile(path);
    const auto root = doc.root();
    DatasetTruth t;
    t.sequence = root.getString("sequence");
    {
      const std::string seed = root.getString("seed");
      try {
        t.seed = std::stoull(seed);
      } catch (const std::exception&) {
        root.fail("seed", "expected a non-negative integer, found '" + seed + "'");
      }
    }
    const auto ext = root.getMap("extrinsic");
    t.p_b_r = ext.getVector3("p_b_r");
    t.q_b_r = ext.getRotation("R_b_r");
    t.time_delay = root.getDouble("time_delay");
    t.gravity = root.getDouble("gravity");
    const auto er = root.getMap("earth_rotation");
    t.earth_rotation = er.getBool("enabled");
    t.latitude_deg = er.getDouble("latitude_deg");
    t.w_x_azimuth_deg = er.getDouble("w_x_azimuth_deg");
    t.still_start = root.getDouble("still_start");
    t.distance = root.getDouble("distance");
    if (root.has("imu_errors")) t.imu_errors = readImuErrorTruth(root.getMap("imu_errors"));  // absent in older files
    doc.requireAllConsumed();
    return t;
  });
}

// ---------------------------------------------------- groundtruth_states.csv

void writeGroundTruthStates(const std::string& path, const std::vector<GroundTruthState>& states) {
  std::ofstream out = openOut(path);
  out << "t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz\n";
  for (const auto& s : states) {
    out << formatDouble(s.t);
    for (int i = 0; i < 3; ++i) out << "," << formatDouble(s.p_w_b[i]);
    for (int i = 0; i < 4; ++i) out << "," << formatDouble(s.q_w_b.coeffs()[i]);
    for (int i = 0; i < 3; ++i) out << "," << formatDouble(s.v_w[i]);
    for (int i = 0; i < 3; ++i) out << "," << formatDouble(s.bg[i]);
    for (int i = 0; i < 3; ++i) out << "," << formatDouble(s.ba[i]);
    out << "\n";
  }
  closeOut(out, path);
}

std::vector<GroundTruthState> readGroundTruthStates(const std::string& path) {
  const auto lines = readLines(path, "the ground-truth states");
  if (lines.empty() || lines[0] != "t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz") {
    fail(path, 1, "expected the header 't,px,py,pz,qx,qy,qz,qw,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz'");
  }
  std::vector<GroundTruthState> out;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::size_t ln = i + 1;
    if (lines[i].empty() && i + 1 == lines.size()) break;
    const auto f = splitCsv(lines[i]);
    if (f.size() != 17) fail(path, ln, "expected 17 comma-separated values, found " + std::to_string(f.size()));
    double v[17];
    for (int k = 0; k < 17; ++k) v[k] = parseNumber(f[k], path, ln, "column " + std::to_string(k + 1));
    GroundTruthState s;
    s.t = v[0];
    s.p_w_b = Eigen::Vector3d(v[1], v[2], v[3]);
    s.q_w_b = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    if (std::abs(s.q_w_b.norm() - 1.0) > 1e-6) fail(path, ln, "quaternion is not unit");
    s.q_w_b.normalize();
    s.v_w = Eigen::Vector3d(v[8], v[9], v[10]);
    s.bg = Eigen::Vector3d(v[11], v[12], v[13]);
    s.ba = Eigen::Vector3d(v[14], v[15], v[16]);
    if (!out.empty() && !(s.t > out.back().t)) fail(path, ln, "timestamp is not after the previous one");
    out.push_back(s);
  }
  return out;
}

}  // namespace balins::dataset
