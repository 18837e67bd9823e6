# balins_core: the estimator and its configuration (docs/design.md, "Estimator").

add_subdirectory(config)

# The estimator (public API core/estimator.h). The YAML side (estimator_config)
# is in balins_core_config so that the estimator itself needs no yaml-cpp.
add_library(balins_core
  estimator_options.cpp
  prior_factors.cpp
  lidar_constraints.cpp
  calibration_random_walk.cpp
  calibration_observability.cpp
  degeneracy_projection.cpp
  sliding_window.cpp
  window_solver.cpp
  estimator.cpp
)
target_link_libraries(balins_core PUBLIC balins_imu balins_lidar balins_solver PRIVATE balins_warnings)

# EstimatorOptions <-> YAML (through the strict reader of core/config).
if(BALINS_WITH_YAML)
  add_library(balins_core_yaml estimator_config.cpp)
  target_link_libraries(balins_core_yaml PUBLIC balins_core PRIVATE balins_config balins_warnings)
endif()
