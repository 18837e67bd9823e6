// What `balins run` was given, decided by content and never by the file
// name: a ROS1 bag starts with "#ROSBAG V2.0"; a balins dataset folder holds
// sensors.yaml, imu.csv and lidar/index.csv (docs/dataset_format.md). Inputs
// balins cannot read yet get an error that says what they are: a ROS2 bag
// folder (metadata.yaml, *.db3 or *.mcap inside), a ROS2 SQLite file, an
// MCAP file, a ROS1 bag of another version.
#pragma once

#include <string>

namespace balins::cli {

enum class InputKind { kRos1Bag, kDatasetFolder };

// Throws std::invalid_argument naming the path and what was found there.
InputKind detectInput(const std::string& path);

}  // namespace balins::cli
