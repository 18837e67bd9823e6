// Embedding the balins estimator with recorded data: a ROS1 bag read without
// ROS through the optional balins::bag component, its sensor_msgs/Imu and
// sensor_msgs/PointCloud2 messages converted to balins inputs and pushed
// through the library API (balins::Estimator), as a robot program or an
// offline tool would do it. What it shows:
//   1. the options in code for the rig (extrinsic guess, IMU datasheet noise);
//   2. the messages in the order they were recorded, so each sweep arrives
//      after the IMU samples it spans, as it would live;
//   3. per-point times, in the END-OF-SWEEP case: the driver stamps each
//      cloud when its sweep ends (header.stamp) and gives every point's
//      `time` relative to that stamp, so all times are <= 0. A LidarFrame
//      wants the sweep start and offsets >= 0 (lidar/point_types.h); the
//      decoder gives exactly that (timestamp = stamp + the earliest time) and
//      the program checks that each sweep ends on its stamp;
//   4. the trajectory read back and compared with the recording's ground
//      truth.
// The same decoders work on a live system: a BagMessage is only the
// serialized bytes with their connection's type and md5 (tools/bag/bag_types.h),
// which a ROS1 node gets from a topic_tools::ShapeShifter subscription.
//
// Usage: replay_bag BAG GROUNDTRUTH_TUM
// The recording: tests/data/rosbag/sim_campus_spinning.bag (tests/data/README.md),
// 9 s of a simulated wheeled robot, 16-beam spinning LiDAR on
// /velodyne_points, ADIS16465 IMU on /imu/data.
// Exit status: 0 when the checks at the end pass, 1 when one fails, 2 on an
// error (bad file, missing topic, bad message: the message names it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/imu_decoder.h"
#include "tools/bag/message_types.h"
#include "tools/bag/pointcloud2_decoder.h"
#include "truth_trajectory.h"

namespace {

const char* const kLidarTopic = "/velodyne_points";
const char* const kImuTopic = "/imu/data";

// ---- 1. The rig, in code (what a sensor setup file says for `balins run`).
balins::EstimatorOptions rigOptions() {
  balins::EstimatorOptions options;
  options.model = balins::MeasurementModel::kBaLins;
  options.imu_noise = balins::robotAdis16465Noise();  // the IMU's datasheet figures
  // The LiDAR 30 cm above the IMU and 10 cm ahead, axes aligned (CAD
  // values), refined online; one clock for both sensors.
  options.calibration.p_b_r = Eigen::Vector3d(0.1, 0.0, 0.3);
  options.calibration.q_b_r = Eigen::Quaterniond::Identity();
  options.calibration.time_delay = 0.0;
  return options;
}

// ---- 3. How this driver writes per-point time: `time` float32, seconds
// relative to header.stamp (the Velodyne layout), stamp at the sweep end.
// Naming the layout instead of kAuto makes a cloud from another driver an
// error rather than a guess.
balins::bag::PointCloud2Options cloudOptions() {
  balins::bag::PointCloud2Options o;
  o.time_format = balins::bag::PointTimeFormat::kVelodyne;
  // Relative times need no shift whatever the stamp marks; stamp_at_sweep_end
  // is for drivers that stamp the end but count times from the start.
  o.stamp_at_sweep_end = false;
  o.start_at_earliest_point = true;  // LidarFrame::timestamp = the sweep start
  return o;
}

// What the conversion of the sweeps looked like.
struct SweepReport {
  int frames = 0;
  std::size_t points = 0, dropped_non_finite = 0;
  double max_end_to_stamp = 0.0;  // s, |last point time - header.stamp|, over every sweep
  double min_offset = std::numeric_limits<double>::infinity();
  double first_stamp = 0.0, first_start = 0.0, first_end = 0.0;
};

double lastPointTime(const balins::LidarFrame& frame) {
  double last = 0.0;
  for (const balins::LidarPoint& p : frame.points) last = std::max(last, p.time_offset);
  return frame.timestamp + last;
}

balins::LidarFrame decodeSweep(const balins::bag::BagMessage& m, SweepReport* report) {
  balins::bag::PointCloud2Stats stats;
  balins::LidarFrame frame = balins::bag::decodePointCloud2(m, cloudOptions(), &stats);
  balins::bag::ByteReader in = balins::bag::messageReader(m);
  const double stamp = balins::bag::readRosHeader(in).stamp.toSec();
  const double end = lastPointTime(frame);
  if (report->frames++ == 0) {
    report->first_stamp = stamp;
    report->first_start = frame.timestamp;
    report->first_end = end;
  }
  report->points += frame.points.size();
  report->dropped_non_finite += stats.dropped_non_finite;
  report->max_end_to_stamp = std::max(report->max_end_to_stamp, std::abs(end - stamp));
  for (const balins::LidarPoint& p : frame.points) report->min_offset = std::min(report->min_offset, p.time_offset);
  return frame;
}

// Both topics must be there with the types this program decodes.
void requireTopics(const balins::bag::BagReader& reader) {
  bool lidar = false, imu = false;
  for (const balins::bag::TopicInfo& t : reader.topics()) {
    lidar = lidar || (t.topic == kLidarTopic && t.type == "sensor_msgs/PointCloud2");
    imu = imu || (t.topic == kImuTopic && t.type == "sensor_msgs/Imu");
  }
  if (!lidar || !imu) {
    throw std::runtime_error(std::string("the bag needs ") + kLidarTopic + " (sensor_msgs/PointCloud2) and " +
                             kImuTopic + " (sensor_msgs/Imu); run `balins bag info` on it for its topics");
  }
}

// ---- 2. Every message of the two topics in record order, into the estimator.
SweepReport replay(const std::string& path, balins::Estimator& estimator) {
  balins::bag::BagReader reader(path);
  requireTopics(reader);
  balins::bag::MessageStream stream = reader.messages({kLidarTopic, kImuTopic});
  SweepReport report;
  balins::bag::BagMessage m;
  while (stream.next(m)) {
    if (m.connection->topic == kImuTopic) {
      estimator.addImu(balins::bag::decodeImu(m).sample);  // REP-145 units: rad/s, m/s^2
    } else {
      estimator.addLidarFrame(decodeSweep(m, &report));  // the estimator copies the frame
    }
  }
  estimator.finish();  // flushes the keyframes still in the window
  return report;
}

struct PositionErrors {
  int count = 0, outside_truth = 0;
  double sum_sq = 0.0, max = 0.0;
  bool finite = true;
  void add(const replay_example::TruthTrajectory& truth, double t, const Eigen::Vector3d& p_w_b) {
    Eigen::Vector3d p_true;
    if (!truth.positionAt(t, &p_true)) {
      ++outside_truth;
      return;
    }
    const double e = (p_w_b - p_true).norm();
    finite = finite && std::isfinite(e);
    ++count;
    sum_sq += e * e;
    max = std::max(max, e);
  }
  double rmse() const { return count > 0 ? std::sqrt(sum_sq / count) : std::numeric_limits<double>::quiet_NaN(); }
};

// ---- 4. The keyframe trajectory, one line per keyframe.
void printTrajectory(const std::vector<balins::KeyframeEstimate>& keyframes,
                     const replay_example::TruthTrajectory& truth) {
  std::printf("keyframe trajectory (w: gravity-aligned, origin and yaw of the IMU at initialization)\n");
  std::printf("  %3s %14s %8s %8s %8s   %8s\n", "id", "t (s)", "x (m)", "y (m)", "z (m)", "error (m)");
  for (const balins::KeyframeEstimate& k : keyframes) {
    Eigen::Vector3d p_true;
    const bool known = truth.positionAt(k.t, &p_true);
    std::printf("  %3d %14.3f %8.3f %8.3f %8.3f   %8.3f\n", k.id, k.t, k.p_w_b.x(), k.p_w_b.y(), k.p_w_b.z(),
                known ? (k.p_w_b - p_true).norm() : std::nan(""));
  }
}

// Frames are dropped until the static initialization has finished (the
// still period at the start); after it, none should be.
struct EventWatch {
  double initialized_at = std::nan("");
  double last_drop = -std::numeric_limits<double>::infinity();
  int drops = 0;
  void onEvent(const balins::EstimatorEvent& e) {
    if (e.kind == balins::EventKind::kInitialized) initialized_at = e.t;
    if (e.kind == balins::EventKind::kFrameDropped) {
      ++drops;
      last_drop = std::max(last_drop, e.t);
      return;
    }
    std::printf("event at t=%.3f s: %s: %s\n", e.t, balins::toString(e.kind), e.message.c_str());
  }
};

void printReport(const SweepReport& sweeps, const balins::EstimatorStatistics& stats, const EventWatch& events,
                 const PositionErrors& keyframe, const PositionErrors& realtime) {
  std::printf("first sweep: header.stamp %.6f s, first point %.6f s, last point %.6f s "
              "(LidarFrame::timestamp = the first point)\n",
              sweeps.first_stamp, sweeps.first_start, sweeps.first_end);
  std::printf("%d sweeps, %zu points (%zu non-finite dropped), %d IMU samples; %d frames processed, %d dropped "
              "(the last at t=%.3f s, LiDAR clock; initialized at t=%.3f s), %d keyframes\n",
              sweeps.frames, sweeps.points, sweeps.dropped_non_finite, stats.imu_samples, stats.frames_processed,
              events.drops, events.last_drop, events.initialized_at, stats.keyframes);
  std::printf("position error against the ground truth, no alignment: keyframes RMSE %.4f m (max %.4f, %d poses), "
              "real-time RMSE %.4f m (max %.4f, %d poses)\n",
              keyframe.rmse(), keyframe.max, keyframe.count, realtime.rmse(), realtime.max, realtime.count);
}

// ---- Checks (the exit status, for CI): 0 when all pass, else 1.
//  - End of sweep: the latest point of every sweep must fall on its
//    header.stamp. 1 us is above the rounding of the times (a double at an
//    epoch time of 1.7e9 s: 2.4e-7 s; a float32 time within 0.1 s: 7e-9 s)
//    and far below the error this check is for, a stamp taken for the sweep
//    start (0.1 s).
//  - Accuracy: no alignment is needed, both world frames start at the
//    initial still pose (gravity-aligned, the IMU's yaw there). The bound
//    is 20 mm, the range noise of the simulated LiDAR: an estimate at the
//    level of its measurements. Measured on this recording: 4.4 mm
//    (keyframes) and 6.7 mm (real time); the same sweeps read without their
//    per-point times 60 and 76 mm, with the stamp taken for the sweep start
//    296 and 283 mm. So the bound fails each conversion mistake and leaves
//    the right one three times its error.
int checkResults(const balins::Estimator& estimator, const SweepReport& sweeps, const EventWatch& events,
                 std::size_t keyframes, const PositionErrors& keyframe, const PositionErrors& realtime) {
  int exit_status = 0;
  const auto check = [&exit_status](bool ok, const char* what) {
    std::printf("check %-64s %s\n", what, ok ? "ok" : "FAILED");
    if (!ok) exit_status = 1;
  };
  const balins::EstimatorStatistics& stats = estimator.statistics();
  check(sweeps.frames > 0 && sweeps.max_end_to_stamp < 1e-6, "every sweep ends on its header.stamp (within 1 us)");
  check(sweeps.min_offset >= 0.0, "every per-point time offset >= 0 (from the sweep start)");
  check(estimator.isInitialized(), "estimator initialized");
  check(stats.frames_processed + stats.frames_dropped == sweeps.frames && events.last_drop <= events.initialized_at,
        "every sweep after the initialization processed");
  check(keyframes > static_cast<std::size_t>(estimator.options().window_size), "more keyframes than one window");
  check(realtime.finite && keyframe.finite && realtime.count > 0 && keyframe.count > 0, "every output finite");
  constexpr double kBound = 0.02;  // m
  check(realtime.rmse() < kBound, "real-time position RMSE < 20 mm");
  check(keyframe.rmse() < kBound, "keyframe position RMSE < 20 mm");
  return exit_status;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: replay_bag BAG GROUNDTRUTH_TUM\n");
    return 2;
  }
  int exit_status = 0;
  try {
    const replay_example::TruthTrajectory truth(argv[2]);
    balins::Estimator estimator(rigOptions());
    // Outputs by callback, on this thread, inside addImu / addLidarFrame / finish.
    std::vector<balins::KeyframeEstimate> keyframes;
    estimator.setKeyframeCallback([&keyframes](const balins::KeyframeEstimate& k) { keyframes.push_back(k); });
    EventWatch events;
    estimator.setEventCallback([&events](const balins::EstimatorEvent& e) { events.onEvent(e); });
    PositionErrors realtime, keyframe;
    estimator.setRealtimeCallback(
        [&](const balins::RealtimePose& pose) { realtime.add(truth, pose.t, pose.p_w_b); });

    const SweepReport sweeps = replay(argv[1], estimator);
    for (const balins::KeyframeEstimate& k : keyframes) keyframe.add(truth, k.t, k.p_w_b);
    printTrajectory(keyframes, truth);
    printReport(sweeps, estimator.statistics(), events, keyframe, realtime);
    exit_status = checkResults(estimator, sweeps, events, keyframes.size(), keyframe, realtime);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "replay_bag: %s\n", e.what());
    return 2;
  }
  std::printf("replay_bag: %s\n", exit_status == 0 ? "passed" : "FAILED");
  return exit_status;
}
