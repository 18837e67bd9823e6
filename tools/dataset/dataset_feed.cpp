#include "tools/dataset/dataset_feed.h"

#include <algorithm>
#include <limits>
#include <memory>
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

// The data set's IMU samples in order: from memory when it holds them, else
// read from imu.csv as they are taken.
class ImuSource {
 public:
  explicit ImuSource(const Dataset& ds) : ds_(ds) {
    if (!ds.holdsSamples()) reader_ = std::make_unique<ImuCsvReader>(ds.imuPath(), ds.imuGapLimit());
    advance();
  }
  bool has() const { return has_; }
  const ImuSample& peek() const { return current_; }
  void pop() { advance(); }
  // The gaps found so far (read as fed; a held data set reported them at open).
  std::vector<ImuGap> gaps() const { return reader_ ? reader_->gaps() : std::vector<ImuGap>{}; }

 private:
  void advance() {
    if (!reader_) {
      has_ = next_ < ds_.imu().size();
      if (has_) current_ = ds_.imu()[next_++];
      return;
    }
    ImuSample raw;
    has_ = reader_->next(&raw);
    if (has_) current_ = ds_.inSiUnits(raw);
  }

  const Dataset& ds_;
  std::unique_ptr<ImuCsvReader> reader_;
  std::size_t next_ = 0;
  ImuSample current_;
  bool has_ = false;
};

// The frame index entries in order: from memory, or read as taken.
class FrameEntries {
 public:
  explicit FrameEntries(const Dataset& ds) : ds_(ds) {
    if (!ds.holdsSamples()) reader_ = std::make_unique<FrameIndexReader>(ds.frameIndexPath());
  }
  bool next(FrameIndexEntry* e) {
    if (reader_) return reader_->next(e);
    if (next_ == ds_.frameCount()) return false;
    *e = ds_.frameIndex(next_++);
    return true;
  }

 private:
  const Dataset& ds_;
  std::unique_ptr<FrameIndexReader> reader_;
  std::size_t next_ = 0;
};

template <class ReadFrame>
double feed(const Dataset& ds, const ReadFrame& read_frame, Estimator& estimator, const FeedOptions& options) {
  ImuSource imu(ds);
  if (!imu.has()) throw std::invalid_argument(ds.directory() + ": the dataset has no IMU samples");
  const double t0 = imu.peek().t;
  const double t_stop = options.duration > 0.0 ? t0 + options.duration : std::numeric_limits<double>::infinity();
  // For the progress lines only: where the data ends.
  const double t_last = std::min(t_stop, ds.holdsSamples() ? ds.imu().back().t : ds.lastFrameTimestamp());
  const auto stopped = [&] { return options.stop && options.stop(); };
  bool fed_any = false;
  double last_fed = t0;
  const auto feedImu = [&] {
    last_fed = imu.peek().t;
    fed_any = true;
    measuredBy(options.estimator_cpu, [&] { estimator.addImu(imu.peek()); });
    imu.pop();
  };
  int last_decile = -1;
  FrameEntries entries(ds);
  for (FrameIndexEntry entry; entries.next(&entry);) {
    const std::size_t i = static_cast<std::size_t>(entry.index);
    const double ts = entry.timestamp;
    if (ts > t_stop || stopped()) break;
    const LidarFrame& frame = read_frame(entry);
    double t_end = frame.timestamp;
    for (const LidarPoint& p : frame.points) t_end = std::max(t_end, frame.timestamp + p.time_offset);
    while (imu.has() && imu.peek().t <= t_end && imu.peek().t <= t_stop) feedImu();
    if (!imu.has() && last_fed < ts) break;  // frames after the last IMU sample are not fed
    measuredBy(options.estimator_cpu, [&] { estimator.addLidarFrame(frame); });
    const int decile = static_cast<int>(10.0 * (ts - t0) / std::max(t_last - t0, 1e-9));
    if (options.progress && decile != last_decile) {
      last_decile = decile;
      options.progress((ts - t0) / std::max(t_last - t0, 1e-9),
                       "t=" + std::to_string(ts - t0).substr(0, 6) + " s, frame " + std::to_string(i) + ", " +
                           std::to_string(estimator.statistics().keyframes) + " keyframes");
    }
  }
  while (imu.has() && imu.peek().t <= t_stop && !stopped()) feedImu();
  if (options.warnings) {
    for (const std::string& w : imuGapWarnings(ds.imuPath(), imu.gaps(), ds.imuGapLimit())) {
      options.warnings->push_back(w);
    }
  }
  return fed_any ? last_fed - t0 : 0.0;
}

}  // namespace

double feedDataset(const Dataset& ds, Estimator& estimator, const FeedOptions& options) {
  LidarFrame frame;
  return feed(
      ds, [&](const FrameIndexEntry& e) -> const LidarFrame& { return frame = ds.readFrame(e); }, estimator, options);
}

double feedDataset(const Dataset& ds, const std::vector<LidarFrame>& frames, Estimator& estimator,
                   const FeedOptions& options) {
  if (frames.size() != ds.frameCount()) {
    throw std::invalid_argument(ds.directory() + ": " + std::to_string(frames.size()) + " frames given for " +
                                std::to_string(ds.frameCount()) + " in the index");
  }
  return feed(
      ds, [&](const FrameIndexEntry& e) -> const LidarFrame& { return frames[static_cast<std::size_t>(e.index)]; },
      estimator, options);
}

}  // namespace balins::dataset
