#include "tools/dataset/dataset_bag.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "tools/bag/bag_writer.h"
#include "tools/bag/message_writers.h"
#include "tools/bag/point_time_layout.h"
#include "tools/dataset/dataset.h"

namespace balins::dataset {

namespace {

enum class LidarLayout { kLivox, kVelodyne, kOuster };

struct Topics {
  const char* lidar;
  const char* lidar_frame;
  const char* imu;
  const char* imu_frame;
};

Topics topicsOf(LidarLayout layout) {
  switch (layout) {
    case LidarLayout::kLivox:
      return {"/livox/lidar", "livox_frame", "/livox/imu", "livox_frame"};
    case LidarLayout::kVelodyne:
      return {"/velodyne_points", "velodyne", "/imu/data", "imu_link"};
    case LidarLayout::kOuster:
      break;
  }
  return {"/ouster/points", "os_lidar", "/ouster/imu", "os_imu"};
}

LidarLayout layoutOf(const DatasetSensors& sensors, const DatasetBagOptions& options, const std::string& dir) {
  if (sensors.lidar_model.rfind("livox", 0) == 0) return LidarLayout::kLivox;
  if (sensors.lidar_model == "spinning") {
    return options.spinning_layout == SpinningBagLayout::kOuster ? LidarLayout::kOuster : LidarLayout::kVelodyne;
  }
  throw std::invalid_argument(dir + "/sensors.yaml: lidar.model '" + sensors.lidar_model +
                              "' has no driver layout to write a bag in (livox_* or spinning)");
}

// The setup that reads the bag back as the dataset describes itself.
config::SensorSetup setupFor(const DatasetSensors& s, LidarLayout layout, const std::string& source) {
  config::SensorSetup setup;
  setup.source = source;
  const Topics topics = topicsOf(layout);
  setup.lidar.topic = topics.lidar;
  setup.lidar.message = layout == LidarLayout::kLivox ? config::LidarMessage::kLivoxCustomMsg
                                                      : config::LidarMessage::kPointCloud2;
  setup.lidar.model = s.lidar_model;
  setup.lidar.frame_rate = s.lidar_rate;
  setup.lidar.scan_lines = s.scan_lines;
  setup.lidar.stamp = config::SweepStamp::kStart;  // Velodyne's end stamp counts back: times <= 0 need no shift
  if (layout == LidarLayout::kVelodyne) setup.lidar.point_time = {"time", "float32", 1.0, config::PointTimeReference::kRelative};
  if (layout == LidarLayout::kOuster) setup.lidar.point_time = {"t", "uint32", 1e-9, config::PointTimeReference::kRelative};
  setup.imu.topic = topics.imu;
  setup.imu.accel_unit = parseAccelUnit(s.accel_unit);
  setup.imu.axes = s.imu_axes;
  setup.imu.gravity = s.gravity;
  setup.imu.has_noise = true;
  setup.imu.noise = s.imu_noise;
  setup.has_extrinsic = true;
  setup.p_b_r = s.p_b_r;
  setup.q_b_r = s.q_b_r;
  setup.has_time_delay = true;
  setup.time_delay = s.time_delay;
  return setup;
}

// t - stamp in seconds without the rounding of a double near 1.7e9 s:
// t - sec is exact for t within a factor 2 of sec (Sterbenz).
double secondsAfter(double t, bag::Time stamp) {
  return (t - static_cast<double>(stamp.sec)) - 1e-9 * static_cast<double>(stamp.nsec);
}

// A point's time after its stamp in uint32 ns. The stamp is rounded to the
// nanosecond, so the earliest point may lie up to 0.5 ns before it: 0; a
// point further before the stamp is an error, not a time to clamp.
std::uint32_t nanoseconds(double seconds, const std::string& what) {
  const long long ns = std::llround(seconds * 1e9);
  if (ns < -1 || ns > 0xffffffffLL) {
    throw std::invalid_argument(what + ": " + std::to_string(seconds) + " s after the stamp does not fit uint32 ns");
  }
  return static_cast<std::uint32_t>(std::max(0LL, ns));
}

struct FrameSpan {
  double first = 0.0, last = 0.0;  // s, the earliest and latest point's offset
};

FrameSpan spanOf(const LidarFrame& f) {
  if (f.points.empty()) return {};
  FrameSpan s{f.points.front().time_offset, f.points.front().time_offset};
  for (const LidarPoint& p : f.points) {
    s.first = std::min(s.first, p.time_offset);
    s.last = std::max(s.last, p.time_offset);
  }
  return s;
}

std::vector<std::uint8_t> livoxMessage(const LidarFrame& f, const FrameSpan& span, std::uint32_t seq,
                                       const std::string& where) {
  // timebase at the frame's timestamp, or at its earliest point when one
  // lies before it (float32 offsets a rounding step below 0): offset_time is
  // unsigned.
  bag::RosHeader h{seq, bag::rosTime(f.timestamp, std::min(0.0, span.first)),
                   topicsOf(LidarLayout::kLivox).lidar_frame};
  const double residual = secondsAfter(f.timestamp, h.stamp);
  std::vector<bag::LivoxPoint> points;
  points.reserve(f.points.size());
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const LidarPoint& p = f.points[i];
    bag::LivoxPoint q;
    q.offset_time = nanoseconds(residual + p.time_offset, where + ", point " + std::to_string(i));
    q.x = static_cast<float>(p.p.x());
    q.y = static_cast<float>(p.p.y());
    q.z = static_cast<float>(p.p.z());
    q.reflectivity = static_cast<std::uint8_t>(std::clamp(std::lround(p.intensity), 0L, 255L));
    q.tag = p.tag;
    q.line = p.line;
    points.push_back(q);
  }
  const std::uint64_t timebase = static_cast<std::uint64_t>(h.stamp.sec) * 1000000000ull + h.stamp.nsec;
  return bag::encodeLivoxCustomMsg(h, timebase, 0, points);
}

template <class T>
void put(std::vector<std::uint8_t>& data, std::size_t at, T v) {
  std::memcpy(data.data() + at, &v, sizeof v);
}

// x y z intensity float32 at 0..15, then the layout's ring and time fields.
std::vector<std::uint8_t> cloudMessage(const LidarFrame& f, const FrameSpan& span, LidarLayout layout,
                                       std::uint32_t seq, const std::string& where) {
  const bool velodyne = layout == LidarLayout::kVelodyne;
  bag::RosHeader h{seq, bag::rosTime(f.timestamp, velodyne ? span.last : span.first), topicsOf(layout).lidar_frame};
  const double residual = secondsAfter(f.timestamp, h.stamp);
  std::vector<bag::PointFieldSpec> fields = {
      {"x", 0, bag::kFloat32}, {"y", 4, bag::kFloat32}, {"z", 8, bag::kFloat32}, {"intensity", 12, bag::kFloat32}};
  if (velodyne) {
    fields.push_back({"ring", 16, bag::kUint16});
    fields.push_back({"time", 18, bag::kFloat32});
  } else {
    fields.push_back({"t", 16, bag::kUint32});
    fields.push_back({"ring", 20, bag::kUint16});
  }
  constexpr std::uint32_t kStep = 22;
  std::vector<std::uint8_t> data(kStep * f.points.size());
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const LidarPoint& p = f.points[i];
    const std::size_t at = kStep * i;
    put(data, at + 0, static_cast<float>(p.p.x()));
    put(data, at + 4, static_cast<float>(p.p.y()));
    put(data, at + 8, static_cast<float>(p.p.z()));
    put(data, at + 12, p.intensity);
    if (velodyne) {
      put(data, at + 16, static_cast<std::uint16_t>(p.line));
      // <= 0 also when the stamp rounded the last point's time down by < 0.5 ns.
      put(data, at + 18, static_cast<float>(std::min(0.0, residual + p.time_offset)));
    } else {
      put(data, at + 16, nanoseconds(residual + p.time_offset, where + ", point " + std::to_string(i)));
      put(data, at + 20, static_cast<std::uint16_t>(p.line));
    }
  }
  return bag::encodePointCloud2(h, fields, kStep, static_cast<std::uint32_t>(f.points.size()), data);
}

}  // namespace

SpinningBagLayout parseSpinningBagLayout(const std::string& name) {
  if (name == "velodyne") return SpinningBagLayout::kVelodyne;
  if (name == "ouster") return SpinningBagLayout::kOuster;
  throw std::invalid_argument("spinning LiDAR bag layout '" + name + "': velodyne or ouster");
}

std::string setupPathForBag(const std::string& bag_path) {
  const std::string ext = ".bag";
  const bool has_ext = bag_path.size() > ext.size() && bag_path.compare(bag_path.size() - ext.size(), ext.size(), ext) == 0;
  return (has_ext ? bag_path.substr(0, bag_path.size() - ext.size()) : bag_path) + ".sensors.yaml";
}

DatasetBagSummary writeDatasetBag(const std::string& dir, const std::string& bag_path,
                                  const DatasetBagOptions& options) {
  const Dataset ds = Dataset::open(dir);
  const LidarLayout layout = layoutOf(ds.sensors(), options, dir);
  const Topics topics = topicsOf(layout);
  // imu.csv's numbers in its own unit: the bag holds what the file holds.
  std::string unit;
  const std::vector<ImuSample> imu = readImuCsv(ds.imuPath(), &unit);

  DatasetBagSummary summary;
  summary.setup = setupFor(ds.sensors(), layout, setupPathForBag(bag_path));
  const std::string tmp = bag_path + ".partial";
  {
    bag::BagWriter writer(tmp, {options.compression});
    const std::uint32_t imu_conn = writer.addConnection(topics.imu, bag::imuMessageType());
    const std::uint32_t lidar_conn = writer.addConnection(
        topics.lidar, layout == LidarLayout::kLivox ? bag::livoxCustomMsgType("livox_ros_driver")
                                                    : bag::pointCloud2MessageType());
    std::size_t next_imu = 0;
    const auto writeImuUpTo = [&](double t) {
      for (; next_imu < imu.size() && imu[next_imu].t <= t; ++next_imu) {
        const ImuSample& s = imu[next_imu];
        const bag::RosHeader h{static_cast<std::uint32_t>(next_imu), bag::rosTime(s.t), topics.imu_frame};
        writer.write(imu_conn, h.stamp, bag::encodeImu(h, s.gyro, s.accel));
      }
    };
    for (std::size_t i = 0; i < ds.frameCount(); ++i) {
      const LidarFrame frame = ds.readFrame(i);
      const FrameSpan span = spanOf(frame);
      const std::string where = dir + "/lidar/" + ds.frameIndex(i).file;
      const auto seq = static_cast<std::uint32_t>(i);
      const std::vector<std::uint8_t> message = layout == LidarLayout::kLivox
                                                    ? livoxMessage(frame, span, seq, where)
                                                    : cloudMessage(frame, span, layout, seq, where);
      // Recorded when the sweep is complete, as a driver publishes it.
      writeImuUpTo(frame.timestamp + span.last);
      writer.write(lidar_conn, bag::rosTime(frame.timestamp, span.last), message);
    }
    writeImuUpTo(std::numeric_limits<double>::infinity());
    writer.close();
    summary.imu_messages = imu.size();
    summary.lidar_messages = ds.frameCount();
  }
  if (std::rename(tmp.c_str(), bag_path.c_str()) != 0) {
    throw DatasetError(tmp + ": cannot rename it to " + bag_path);
  }
  const std::string setup_path = setupPathForBag(bag_path);
  std::ofstream out(setup_path);
  out << "# The sensor setup of " << bag_path << ", written with it from " << dir
      << ":\n#   balins run " << bag_path << " --sensors " << setup_path << " --out RESULT_DIR\n"
      << config::sensorSetupToYaml(summary.setup);
  if (!out.flush()) throw DatasetError(setup_path + ": cannot write it");
  return summary;
}

}  // namespace balins::dataset
