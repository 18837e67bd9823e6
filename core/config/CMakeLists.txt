# balins_config: the strict YAML reader (the only place yaml-cpp is linked).
# Generic: knows no estimator or simulator keys; see yaml_reader.h.
if(BALINS_WITH_YAML)
  add_library(balins_config yaml_reader.cpp)
  target_include_directories(balins_config PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_link_libraries(balins_config PUBLIC Eigen3::Eigen PRIVATE yaml-cpp balins_warnings)

  # balins_sensor_setup: a recording rig's description (sensor_setup.h), the
  # dataset's sensors.yaml noise keys included; needs the IMU types only.
  add_library(balins_sensor_setup sensor_setup.cpp)
  target_link_libraries(balins_sensor_setup PUBLIC balins_config balins_imu PRIVATE balins_warnings)
endif()
