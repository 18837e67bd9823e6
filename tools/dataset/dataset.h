// Reading and writing a whole dataset directory (layout: dataset_types.h).
//
// Reader:
//   auto ds = dataset::Dataset::open("out/campus_01");   // validates everything but the frames' bodies
//   ds.sensors()            DatasetSensors (sensors.yaml)
//   ds.imu()                std::vector<ImuSample>, SI units (accel in g converted once, noted in notes());
//                           empty when opened with hold_samples false (then fed from imu.csv as read)
//   ds.frameCount(), ds.frameIndex(i)  the index entries (timestamp on the LiDAR clock)
//   ds.readFrame(i)         LidarFrame, read and validated on demand (lidar/NNNNNN.ply)
//   ds.groundTruth()        TUM poses (eval::StampedPose) if groundtruth.txt exists
//   ds.groundTruthPath()    its absolute path ("" without ground truth)
//   ds.hasTruth(), ds.truth()  truth.yaml of simulated data (true extrinsic, t_d, ...)
//   ds.notes()              what the reader converted ("IMU acceleration read in g, scaled by 9.80665")
//   ds.warnings()           IMU gaps longer than 10 sample periods (passed on to the estimator)
// Every problem is a DatasetError naming the file and line / record.
//
// Writer (streaming: frames go to disk as they are added):
//   dataset::DatasetWriter w("out/x", sensors);   // creates out/x and out/x/lidar
//   w.addImu(sample) ...; w.addFrame(frame) ...; w.addGroundTruth(state) ...
//   w.finish(&truth);                              // imu.csv, index.csv, groundtruth files, truth.yaml
#pragma once

#include <string>
#include <vector>

#include "imu/imu_input.h"
#include "tools/dataset/dataset_io.h"
#include "tools/eval/tum_trajectory.h"

namespace balins::dataset {

struct DatasetReadOptions {
  // s; a larger gap between IMU samples gives a warning (<= 0: 10 nominal
  // periods). It is no error: the estimator bridges or restarts across it.
  double imu_gap_warning = 0.0;
  // false: open() holds neither imu.csv's samples (it reads only the
  // header) nor groundtruth.txt nor lidar/index.csv's entries (it checks
  // them and keeps their count); feedDataset reads both as it feeds and
  // reports the gaps then (FeedOptions::warnings), and an evaluation reads
  // groundTruthPath() itself. A long run then holds no per-sample data.
  bool hold_samples = true;
};

// One warning per IMU gap (path:line), the first ten, then their count.
std::vector<std::string> imuGapWarnings(const std::string& path, const std::vector<ImuGap>& gaps, double limit);

class Dataset {
 public:
  static Dataset open(const std::string& dir, const DatasetReadOptions& options = {});

  const std::string& directory() const { return dir_; }
  const DatasetSensors& sensors() const { return sensors_; }
  // Empty unless the samples are held (DatasetReadOptions::hold_samples).
  const std::vector<ImuSample>& imu() const { return imu_; }
  bool holdsSamples() const { return hold_samples_; }
  std::string imuPath() const;
  double imuGapLimit() const { return imu_gap_limit_; }
  // A sample of imu.csv in SI units (the one conversion at the input).
  ImuSample inSiUnits(const ImuSample& raw) const;
  std::size_t frameCount() const { return frame_count_; }
  double lastFrameTimestamp() const { return last_frame_timestamp_; }  // s; 0 without frames
  // Throws std::out_of_range unless the samples are held (the index then is
  // read as fed: FrameIndexReader on frameIndexPath()).
  const FrameIndexEntry& frameIndex(std::size_t i) const { return frames_.at(i); }
  std::string frameIndexPath() const;
  // Reads frame i (or the frame of an index entry); checks that its header
  // matches the index (timestamp, frame index, point count).
  LidarFrame readFrame(std::size_t i) const { return readFrame(frames_.at(i)); }
  LidarFrame readFrame(const FrameIndexEntry& entry) const;
  bool hasGroundTruth() const { return has_groundtruth_; }
  // Empty unless the samples are held.
  const eval::Trajectory& groundTruth() const { return groundtruth_; }
  // groundtruth.txt's absolute path; "" without ground truth.
  const std::string& groundTruthPath() const { return groundtruth_path_; }
  bool hasTruth() const { return has_truth_; }
  const DatasetTruth& truth() const { return truth_; }
  const std::vector<std::string>& notes() const { return notes_; }
  // What the user must know about the data: IMU gaps ("imu.csv:LINE: ...").
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::string dir_;
  DatasetSensors sensors_;
  std::vector<ImuSample> imu_;
  std::vector<FrameIndexEntry> frames_;
  std::size_t frame_count_ = 0;
  double last_frame_timestamp_ = 0.0;
  eval::Trajectory groundtruth_;
  std::string groundtruth_path_;
  bool has_groundtruth_ = false;
  bool hold_samples_ = true;
  double imu_gap_limit_ = 0.0;
  AccelUnit accel_unit_ = AccelUnit::kMetersPerSecondSquared;
  bool has_truth_ = false;
  DatasetTruth truth_;
  std::vector<std::string> notes_;
  std::vector<std::string> warnings_;
};

class DatasetWriter {
 public:
  // Creates dir and dir/lidar (existing files are overwritten).
  DatasetWriter(const std::string& dir, const DatasetSensors& sensors);

  // Samples in SI units; written in sensors.accel_unit.
  void addImu(const ImuSample& sample);
  void addFrame(const LidarFrame& frame);  // written immediately as lidar/NNNNNN.ply
  void addGroundTruth(const GroundTruthState& state);
  // Writes imu.csv, lidar/index.csv, groundtruth.txt + groundtruth_states.csv
  // (if any ground truth was added) and truth.yaml (if truth is given).
  void finish(const DatasetTruth* truth = nullptr);

  std::size_t framesWritten() const { return index_.size(); }

 private:
  std::string dir_;
  DatasetSensors sensors_;
  std::vector<ImuSample> imu_;
  std::vector<FrameIndexEntry> index_;
  std::vector<GroundTruthState> gt_;
};

}  // namespace balins::dataset
