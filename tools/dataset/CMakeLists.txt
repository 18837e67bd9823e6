# balins_dataset: writer and validating reader of balins' dataset directory
# format (dataset_types.h). Reads sensors.yaml through core/config.
add_library(balins_dataset dataset_io.cpp dataset.cpp)
target_include_directories(balins_dataset PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(balins_dataset PUBLIC balins_eval balins_imu Eigen3::Eigen PRIVATE balins_config balins_sensor_setup balins_warnings)

# Feeding a dataset to the estimator (balins run, bench_estimator, the core tests).
if(TARGET balins_core)
  add_library(balins_dataset_feed dataset_feed.cpp)
  target_link_libraries(balins_dataset_feed PUBLIC balins_dataset balins_core PRIVATE balins_warnings)
endif()

# A dataset folder as a ROS1 bag in its LiDAR driver's layout, with its sensor
# setup (balins simulate --bag).
add_library(balins_dataset_bag dataset_bag.cpp)
target_link_libraries(balins_dataset_bag PUBLIC balins_dataset balins_bag balins_sensor_setup PRIVATE balins_warnings)
