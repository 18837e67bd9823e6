#include "tools/cli/bag_feed.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "imu/gravity.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/imu_decoder.h"
#include "tools/bag/livox_decoder.h"
#include "tools/bag/message_types.h"

namespace balins::cli {

namespace {

std::string topicList(const bag::BagReader& reader) {
  std::string s;
  for (const bag::TopicInfo& t : reader.topics()) s += "\n  " + t.topic + " (" + t.type + ")";
  return s.empty() ? " none" : s;
}

bag::TopicInfo findTopic(const bag::BagReader& reader, const std::string& topic, const char* key) {
  if (topic.empty()) {
    throw std::invalid_argument(std::string("no ") + key + " in the sensor setup (or its flag); the bag's topics:" +
                                topicList(reader));
  }
  for (const bag::TopicInfo& t : reader.topics()) {
    if (t.topic == topic) return t;
  }
  throw std::invalid_argument(std::string(key) + " '" + topic + "' is not in the bag; its topics:" + topicList(reader));
}

// The LiDAR topic's type against the setup's lidar.message.
void checkLidarType(const bag::TopicInfo& t, config::LidarMessage expected) {
  const bag::LidarMessageKind kind = bag::lidarMessageKind(t.type);
  const bool ok = kind != bag::LidarMessageKind::kNotLidar &&
                  (expected == config::LidarMessage::kAuto ||
                   (expected == config::LidarMessage::kPointCloud2) == (kind == bag::LidarMessageKind::kPointCloud2));
  if (!ok) {
    throw std::invalid_argument("lidar.topic '" + t.topic + "' has type " + t.type +
                                ", which is not what lidar.message says (pointcloud2: sensor_msgs/PointCloud2, "
                                "livox_custom_msg: livox_ros_driver(2)/CustomMsg)");
  }
}

// What the feed reports: each warning once, on the console at once too.
struct FeedReport {
  std::vector<std::string>* warnings = nullptr;
  bool quiet = false;
  bool warned_no_time = false;
  void warn(const std::string& text) {
    warnings->push_back(text);
    if (!quiet) std::fprintf(stderr, "  WARNING %s\n", text.c_str());
  }
};

// Decodes one LiDAR message.
LidarFrame decodeLidar(const bag::BagMessage& m, const bag::PointCloud2Options& o, FeedReport& report) {
  if (bag::lidarMessageKind(m.connection->type) == bag::LidarMessageKind::kLivoxCustomMsg) {
    return bag::decodeLivoxCustomMsg(m);
  }
  bag::PointCloud2Stats stats;
  LidarFrame frame = bag::decodePointCloud2(m, o, &stats);
  if (stats.time_field.empty() && !report.warned_no_time) {
    report.warned_no_time = true;
    std::string fields;
    for (const std::string& f : stats.fields) fields += (fields.empty() ? "" : ", ") + f;
    report.warn("the LiDAR clouds have no per-point time (fields: " + fields +
                        "): points are not deskewed, each frame is placed at mid-sweep; if a field holds the time, "
                        "set lidar.point_time in the sensor setup");
  }
  return frame;
}

}  // namespace

bag::PointCloud2Options pointCloud2Options(const config::SensorSetup& setup) {
  const config::LidarSetup& l = setup.lidar;
  bag::PointCloud2Options o;
  if (l.point_time.isNone()) {
    o.time_format = bag::PointTimeFormat::kNone;
  } else if (!l.point_time.isAuto()) {
    o.time_format = bag::PointTimeFormat::kCustom;
    o.time_field = l.point_time.field;
    o.time_datatype = l.point_time.type;
    o.time_scale = l.point_time.seconds_per_unit;
    o.time_absolute = l.point_time.reference == config::PointTimeReference::kAbsolute;
  }
  o.ring_field = l.ring_field;
  o.intensity_field = l.intensity_field;
  o.stamp_at_sweep_end = l.stamp == config::SweepStamp::kEnd;
  o.sweep_duration = 1.0 / l.frame_rate;
  return o;
}

double feedBag(const std::string& path, const config::SensorSetup& setup, const BagFeedOptions& options,
               Estimator& estimator, std::vector<std::string>* warnings) {
  bag::BagReader reader(path);
  const std::string lidar_topic = setup.lidar.topic, imu_topic = setup.imu.topic;
  checkLidarType(findTopic(reader, lidar_topic, "lidar.topic"), setup.lidar.message);
  const bag::TopicInfo imu_info = findTopic(reader, imu_topic, "imu.topic");
  if (!bag::isImuType(imu_info.type)) {
    throw std::invalid_argument("imu.topic '" + imu_topic + "' has type " + imu_info.type + ", not sensor_msgs/Imu");
  }
  bag::ImuDecodeOptions imu_options;
  if (setup.imu.accel_unit == AccelUnit::kStandardGravity) imu_options.accel_scale = kStandardGravity;
  const bag::PointCloud2Options cloud_options = pointCloud2Options(setup);
  bag::MessageStream stream = reader.messages({lidar_topic, imu_topic});
  bag::BagMessage m;
  double t0 = -1.0, t_last = 0.0;
  std::size_t count = 0;
  FeedReport report{warnings, options.quiet};
  if (reader.recovery().used) report.warn(reader.recovery().summary(reader.fileSize()));
  while (!(options.stop && options.stop()) && stream.next(m)) {
    if (m.connection->topic == imu_topic) {
      const bag::ImuMessage im = bag::decodeImu(m, imu_options);
      if (t0 < 0.0) t0 = im.sample.t;
      if (options.duration > 0.0 && im.sample.t > t0 + options.duration) break;
      dataset::measuredBy(options.estimator_cpu, [&] { estimator.addImu(im.sample); });
      t_last = im.sample.t;
    } else {
      const LidarFrame frame = decodeLidar(m, cloud_options, report);
      dataset::measuredBy(options.estimator_cpu, [&] { estimator.addLidarFrame(frame); });
    }
    if (!options.quiet && ++count % 5000 == 0) {
      std::fprintf(stderr, "  [%3.0f%%] %d keyframes\n",
                   100.0 * static_cast<double>(stream.position()) / std::max<std::size_t>(stream.size(), 1),
                   estimator.statistics().keyframes);
    }
  }
  return t0 < 0.0 ? 0.0 : t_last - t0;
}

}  // namespace balins::cli
