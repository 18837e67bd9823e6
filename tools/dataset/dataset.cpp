#include "tools/dataset/dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "imu/gravity.h"
#include "imu/imu_input.h"

namespace balins::dataset {

namespace fs = std::filesystem;

// One line per gap, the first kListedGaps of them, then their count: a
// driver that drops samples all the time would otherwise fill the screen.
constexpr std::size_t kListedGaps = 10;

std::vector<std::string> imuGapWarnings(const std::string& path, const std::vector<ImuGap>& gaps, double limit) {
  std::vector<std::string> out;
  double longest = 0.0;
  for (const ImuGap& g : gaps) {
    longest = std::max(longest, g.duration);
    if (out.size() == kListedGaps) continue;
    out.push_back(path + ":" + std::to_string(g.line) + ": no IMU sample for " + formatDouble(g.duration) +
                  " s before t=" + formatDouble(g.t) + " s (more than " + formatDouble(limit) +
                  " s); passed on to the estimator, which bridges or restarts across it");
  }
  if (gaps.size() > kListedGaps) {
    out.push_back(path + ": " + std::to_string(gaps.size()) + " IMU gaps longer than " + formatDouble(limit) +
                  " s in all, the longest " + formatDouble(longest) + " s");
  }
  return out;
}

Dataset Dataset::open(const std::string& dir, const DatasetReadOptions& options) {
  Dataset ds;
  ds.dir_ = dir;
  if (!fs::is_directory(dir)) throw DatasetError(dir + ": not a dataset directory (missing or not a directory)");
  ds.sensors_ = readSensorsYaml((fs::path(dir) / "sensors.yaml").string());
  const std::string imu_path = ds.imuPath();
  std::string unit;
  ds.imu_gap_limit_ = options.imu_gap_warning > 0.0 ? options.imu_gap_warning : 10.0 / ds.sensors_.imu_rate;
  ds.hold_samples_ = options.hold_samples;
  if (options.hold_samples) {
    std::vector<ImuGap> gaps;
    ds.imu_ = readImuCsv(imu_path, &unit, ds.imu_gap_limit_, &gaps);
    ds.warnings_ = imuGapWarnings(imu_path, gaps, ds.imu_gap_limit_);
  } else {
    unit = ImuCsvReader(imu_path).accelUnit();
  }
  if (unit != ds.sensors_.accel_unit) {
    throw DatasetError(imu_path + ":1: header says accel unit '" + unit + "' but sensors.yaml says '" +
                       ds.sensors_.accel_unit + "'");
  }
  // The one unit conversion at the input boundary (imu/imu_input.h).
  ds.accel_unit_ = parseAccelUnit(unit);
  if (ds.accel_unit_ != AccelUnit::kMetersPerSecondSquared) {
    for (auto& s : ds.imu_) s = toSiUnits(s, ds.accel_unit_);
    ds.notes_.push_back(unitConversionNote(ds.accel_unit_));
  }
  if (options.hold_samples) {
    ds.frames_ = readFrameIndex(ds.frameIndexPath());
    ds.frame_count_ = ds.frames_.size();
    if (!ds.frames_.empty()) ds.last_frame_timestamp_ = ds.frames_.back().timestamp;
  } else {
    FrameIndexReader index(ds.frameIndexPath());
    for (FrameIndexEntry e; index.next(&e); ++ds.frame_count_) ds.last_frame_timestamp_ = e.timestamp;
  }
  const fs::path gt = fs::path(dir) / "groundtruth.txt";
  ds.has_groundtruth_ = fs::exists(gt);
  // Absolute: a result folder records it, and is read from other directories.
  if (ds.has_groundtruth_) ds.groundtruth_path_ = fs::absolute(gt).lexically_normal().string();
  if (ds.has_groundtruth_ && options.hold_samples) ds.groundtruth_ = eval::readTumTrajectory(gt.string());
  const fs::path truth = fs::path(dir) / "truth.yaml";
  if (fs::exists(truth)) {
    ds.truth_ = readTruthYaml(truth.string());
    ds.has_truth_ = true;
  }
  return ds;
}

std::string Dataset::imuPath() const { return (fs::path(dir_) / "imu.csv").string(); }

ImuSample Dataset::inSiUnits(const ImuSample& raw) const {
  return accel_unit_ == AccelUnit::kMetersPerSecondSquared ? raw : toSiUnits(raw, accel_unit_);
}

std::string Dataset::frameIndexPath() const { return (fs::path(dir_) / "lidar" / "index.csv").string(); }

LidarFrame Dataset::readFrame(const FrameIndexEntry& e) const {
  const std::size_t i = static_cast<std::size_t>(e.index);  // its position: checked by the index reader
  const std::string path = (fs::path(dir_) / "lidar" / e.file).string();
  int index = -1;
  LidarFrame f = readPlyFrame(path, &index);
  if (index != e.index) {
    throw DatasetError(path + ": frame_index " + std::to_string(index) + " but lidar/index.csv line " +
                       std::to_string(i + 2) + " says " + std::to_string(e.index));
  }
  if (f.timestamp != e.timestamp) {
    throw DatasetError(path + ": frame_timestamp " + formatDouble(f.timestamp) + " but lidar/index.csv line " +
                       std::to_string(i + 2) + " says " + formatDouble(e.timestamp));
  }
  if (f.points.size() != e.points) {
    throw DatasetError(path + ": " + std::to_string(f.points.size()) + " points but lidar/index.csv line " +
                       std::to_string(i + 2) + " says " + std::to_string(e.points));
  }
  return f;
}

DatasetWriter::DatasetWriter(const std::string& dir, const DatasetSensors& sensors) : dir_(dir), sensors_(sensors) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "lidar", ec);
  if (ec) throw DatasetError(dir + ": cannot create the dataset directory: " + ec.message());
  imuCsvHeader(sensors.accel_unit);  // validates the unit early
  writeSensorsYaml((fs::path(dir) / "sensors.yaml").string(), sensors);
}

void DatasetWriter::addImu(const ImuSample& sample) {
  ImuSample s = sample;
  if (sensors_.accel_unit == "g") s.accel /= kStandardGravity;
  imu_.push_back(s);
}

void DatasetWriter::addFrame(const LidarFrame& frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.ply", index_.size());
  writePlyFrame((fs::path(dir_) / "lidar" / name).string(), frame, static_cast<int>(index_.size()));
  index_.push_back({static_cast<int>(index_.size()), frame.timestamp, name, frame.points.size()});
}

void DatasetWriter::addGroundTruth(const GroundTruthState& state) { gt_.push_back(state); }

void DatasetWriter::finish(const DatasetTruth* truth) {
  writeImuCsv((fs::path(dir_) / "imu.csv").string(), imu_, sensors_.accel_unit);
  writeFrameIndex((fs::path(dir_) / "lidar" / "index.csv").string(), index_);
  if (!gt_.empty()) {
    eval::Trajectory tum;
    tum.reserve(gt_.size());
    for (const auto& s : gt_) tum.push_back({s.t, s.p_w_b, s.q_w_b});
    eval::writeTumTrajectory((fs::path(dir_) / "groundtruth.txt").string(), tum);
    writeGroundTruthStates((fs::path(dir_) / "groundtruth_states.csv").string(), gt_);
  }
  if (truth) writeTruthYaml((fs::path(dir_) / "truth.yaml").string(), *truth);
}

}  // namespace balins::dataset
