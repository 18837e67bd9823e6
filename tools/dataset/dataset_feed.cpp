#include "tools/dataset/dataset_feed.h"

#include <algorithm>
#include <stdexcept>

namespace balins::dataset {

void applySensors(const DatasetSensors& s, EstimatorOptions* o) {
  o->imu_noise = s.imu_noise;
  o->gravity.magnitude = s.gravity;
  o->calibration.p_b_r = s.p_b_r;
  o->calibration.q_b_r = s.q_b_r;
  o->calibration.time_delay = s.time_delay;
  // imu.csv was converted to SI in this unit: the still-period check names it.
  o->initialization.declared_unit = parseAccelUnit(s.accel_unit);
  if (s.lidar_model.rfind("livox", 0) == 0) o->preprocess.scan_lines = std::max(o->preprocess.scan_lines, s.scan_lines);
}

namespace {

template <class ReadFrame>
double feed(const Dataset& ds, const ReadFrame& read_frame, Estimator& estimator, const FeedOptions& options) {
  const std::vector<ImuSample>& imu = ds.imu();
  if (imu.empty()) throw std::invalid_argument(ds.directory() + ": the dataset has no IMU samples");
  const double t0 = imu.front().t;
  const double t_stop = options.duration > 0.0 ? t0 + options.duration : imu.back().t;
  const auto stopped = [&] { return options.stop && options.stop(); };
  std::size_t next_imu = 0;
  int last_decile = -1;
  for (std::size_t i = 0; i < ds.frameCount(); ++i) {
    const double ts = ds.frameIndex(i).timestamp;
    if (ts > t_stop || stopped()) break;
    const LidarFrame& frame = read_frame(i);
    double t_end = frame.timestamp;
    for (const LidarPoint& p : frame.points) t_end = std::max(t_end, frame.timestamp + p.time_offset);
    while (next_imu < imu.size() && imu[next_imu].t <= t_end && imu[next_imu].t <= t_stop) {
      measuredBy(options.estimator_cpu, [&] { estimator.addImu(imu[next_imu++]); });
    }
    measuredBy(options.estimator_cpu, [&] { estimator.addLidarFrame(frame); });
    const int decile = static_cast<int>(10.0 * (ts - t0) / std::max(t_stop - t0, 1e-9));
    if (options.progress && decile != last_decile) {
      last_decile = decile;
      options.progress((ts - t0) / (t_stop - t0), "t=" + std::to_string(ts - t0).substr(0, 6) + " s, frame " +
                                                      std::to_string(i) + ", " +
                                                      std::to_string(estimator.statistics().keyframes) + " keyframes");
    }
  }
  while (next_imu < imu.size() && imu[next_imu].t <= t_stop && !stopped()) {
    measuredBy(options.estimator_cpu, [&] { estimator.addImu(imu[next_imu++]); });
  }
  return next_imu > 0 ? imu[next_imu - 1].t - t0 : 0.0;
}

}  // namespace

double feedDataset(const Dataset& ds, Estimator& estimator, const FeedOptions& options) {
  LidarFrame frame;
  return feed(
      ds, [&](std::size_t i) -> const LidarFrame& { return frame = ds.readFrame(i); }, estimator, options);
}

double feedDataset(const Dataset& ds, const std::vector<LidarFrame>& frames, Estimator& estimator,
                   const FeedOptions& options) {
  if (frames.size() != ds.frameCount()) {
    throw std::invalid_argument(ds.directory() + ": " + std::to_string(frames.size()) + " frames given for " +
                                std::to_string(ds.frameCount()) + " in the index");
  }
  return feed(
      ds, [&](std::size_t i) -> const LidarFrame& { return frames[i]; }, estimator, options);
}

}  // namespace balins::dataset
