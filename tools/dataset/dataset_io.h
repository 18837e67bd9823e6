// Readers and writers of the single files of a dataset directory (see
// dataset_types.h for the layout). Every reader validates and throws
// DatasetError whose message starts with "path:line:" (text files) or
// "path:" plus the record (binary files) and says what was wrong.
#pragma once

#include <stdexcept>
#include <fstream>
#include <string>
#include <vector>

#include "imu/imu_types.h"
#include "lidar/point_types.h"
#include "tools/dataset/dataset_types.h"

namespace balins::dataset {

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- imu.csv
// Header of imu.csv for the given accel unit ("m/s^2" or "g").
std::string imuCsvHeader(const std::string& accel_unit);
void writeImuCsv(const std::string& path, const std::vector<ImuSample>& samples, const std::string& accel_unit);
// A step between two IMU samples longer than readImuCsv's gap_limit.
struct ImuGap {
  std::size_t line = 0;  // 1-based line of the sample after the gap
  double t = 0.0;        // s, that sample's time
  double duration = 0.0; // s, the step from the previous sample
};
// Reads the raw columns. *accel_unit receives the unit named by the header.
// Rejects: missing file, unknown header, a line that is not 7 numbers,
// NaN/inf, a timestamp not strictly after the previous one, an empty file.
// A gap is no error (a driver that dropped samples; the estimator bridges
// or restarts across it): each step longer than gap_limit (s; <= 0: none)
// is appended to *gaps when gaps is given.
std::vector<ImuSample> readImuCsv(const std::string& path, std::string* accel_unit, double gap_limit = 0.0,
                                  std::vector<ImuGap>* gaps = nullptr);

// The same reading one sample at a time, for a data set too long to hold
// (`balins run` feeds its samples as they are read). The header is read and
// checked by the constructor; next() throws DatasetError (path:line) on a
// bad line, and on an end of file before any sample.
class ImuCsvReader {
 public:
  ImuCsvReader(const std::string& path, double gap_limit = 0.0);
  const std::string& accelUnit() const { return accel_unit_; }
  bool next(ImuSample* sample);  // false at the end of the file
  const std::vector<ImuGap>& gaps() const { return gaps_; }

 private:
  std::string path_;
  std::ifstream in_;
  double gap_limit_;
  std::string accel_unit_;
  std::size_t line_ = 0;
  std::size_t count_ = 0;
  double previous_t_ = 0.0;
  std::vector<ImuGap> gaps_;
};

// ---- lidar/NNNNNN.ply
void writePlyFrame(const std::string& path, const LidarFrame& frame, int frame_index);
// Reads one frame; *frame_index receives the header's frame index. Rejects
// a missing file, a header that is not binary_little_endian or lacks x, y,
// z, time_offset or the frame_timestamp comment, a body shorter or longer
// than the vertex count says, non-finite values (naming the vertex).
LidarFrame readPlyFrame(const std::string& path, int* frame_index = nullptr);

// ---- lidar/index.csv
void writeFrameIndex(const std::string& path, const std::vector<FrameIndexEntry>& entries);
std::vector<FrameIndexEntry> readFrameIndex(const std::string& path);

// The same one entry at a time (a long sequence's index need not be held).
// The constructor checks the header; next() throws DatasetError (path:line).
class FrameIndexReader {
 public:
  explicit FrameIndexReader(const std::string& path);
  bool next(FrameIndexEntry* entry);  // false at the end of the file

 private:
  bool nextLine();
  std::string path_;
  std::ifstream in_;
  std::string text_;
  std::size_t line_ = 0;
  std::size_t count_ = 0;
  double previous_timestamp_ = 0.0;
};

// ---- sensors.yaml / truth.yaml
void writeSensorsYaml(const std::string& path, const DatasetSensors& sensors);
DatasetSensors readSensorsYaml(const std::string& path);  // strict (core/config reader)
void writeTruthYaml(const std::string& path, const DatasetTruth& truth);
DatasetTruth readTruthYaml(const std::string& path);

// ---- groundtruth_states.csv
void writeGroundTruthStates(const std::string& path, const std::vector<GroundTruthState>& states);
std::vector<GroundTruthState> readGroundTruthStates(const std::string& path);

// Shortest decimal string that reads back to the same double.
std::string formatDouble(double v);

}  // namespace balins::dataset
