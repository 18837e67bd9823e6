// A dataset folder written as a ROS1 bag the way the drivers of its LiDAR
// publish it, with the sensor setup (docs/sensor_setup.md) that reads it
// back: `balins simulate --bag FILE`, and `balins run FILE --sensors SETUP`
// then needs no other flag.
//
//   LiDAR model  layout    LiDAR topic / type                        IMU topic
//   livox_*      livox     /livox/lidar  livox_ros_driver/CustomMsg  /livox/imu
//   spinning     velodyne  /velodyne_points  sensor_msgs/PointCloud2 /imu/data
//                          (x y z intensity float32, ring uint16, time float32 s;
//                          header.stamp at the sweep's last point, every time <= 0,
//                          as velodyne_pointcloud publishes a sweep)
//   spinning     ouster    /ouster/points  sensor_msgs/PointCloud2   /ouster/imu
//                          (x y z intensity float32, t uint32 ns, ring uint16;
//                          header.stamp at the sweep's first point, t >= 0, as ouster-ros)
//
// sensor_msgs/Imu carries imu.csv's numbers as they are, in its unit (g for
// a preset whose accelerometer reports g, as the Livox built-in IMUs do).
// Each message is recorded at its stamp, a LiDAR message when its sweep is
// complete (its last point), in time order.
//
// What the bag cannot hold exactly: times are whole nanoseconds (ROS time,
// offset_time, t), so a point's time moves by up to 0.5 ns, and by up to
// half a float32 step (3.7 ns at 0.1 s) in the Velodyne layout's `time`;
// a CustomMsg's reflectivity is the uint8 nearest the intensity. Positions
// are the PLY's float32 values, unchanged.
#pragma once

#include <string>

#include "core/config/sensor_setup.h"
#include "tools/bag/chunk_decompress.h"

namespace balins::dataset {

enum class SpinningBagLayout { kVelodyne, kOuster };
// "velodyne" / "ouster"; throws std::invalid_argument naming the choices.
SpinningBagLayout parseSpinningBagLayout(const std::string& name);

struct DatasetBagOptions {
  bag::ChunkCompression compression = bag::ChunkCompression::kNone;
  SpinningBagLayout spinning_layout = SpinningBagLayout::kVelodyne;  // for lidar.model spinning
};

struct DatasetBagSummary {
  std::size_t imu_messages = 0;
  std::size_t lidar_messages = 0;
  config::SensorSetup setup;  // what setupPath() holds
};

// FILE.bag -> FILE.sensors.yaml (any other name: FILE.sensors.yaml too).
std::string setupPathForBag(const std::string& bag_path);

// Writes the bag (through a temporary file beside it, renamed when complete)
// and its sensor setup. Throws DatasetError / bag::BagError naming the file
// and record of a problem; a LiDAR model other than livox_* or spinning is
// an std::invalid_argument (no driver layout to follow).
DatasetBagSummary writeDatasetBag(const std::string& dataset_dir, const std::string& bag_path,
                                  const DatasetBagOptions& options = {});

}  // namespace balins::dataset
