# core/: the estimator. Unit tests (no files) and end-to-end tests on
# simulated sequences (need the simulator of tools/sim).
balins_add_test(test_core
  SOURCES test_prior_factors.cpp test_calibration_random_walk.cpp test_estimator_api.cpp test_estimator_config.cpp
          test_sliding_window.cpp test_calibration_observability.cpp test_degeneracy_projection.cpp
  LIBS balins_core balins_core_yaml balins_config)
target_include_directories(test_core PRIVATE ${PROJECT_SOURCE_DIR})

if(TARGET balins_sim AND TARGET balins_dataset)
  balins_add_test(test_core_smoke
    SOURCES test_estimator_smoke.cpp
    LIBS balins_core balins_sim balins_dataset balins_dataset_feed balins_eval)
  target_compile_definitions(test_core_smoke PRIVATE BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(test_core_smoke PRIVATE ${PROJECT_SOURCE_DIR})
  balins_add_test(test_core_e2e SLOW
    SOURCES test_estimator_e2e.cpp
    LIBS balins_core balins_sim balins_dataset balins_dataset_feed balins_eval)
  target_compile_definitions(test_core_e2e PRIVATE BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(test_core_e2e PRIVATE ${PROJECT_SOURCE_DIR})
  balins_add_test(test_core_faults SLOW
    SOURCES test_estimator_faults.cpp
    LIBS balins_core balins_sim balins_dataset balins_dataset_feed balins_eval)
  target_compile_definitions(test_core_faults PRIVATE BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(test_core_faults PRIVATE ${PROJECT_SOURCE_DIR})
  balins_add_test(test_core_calibration SLOW
    SOURCES test_estimator_calibration.cpp
    LIBS balins_core balins_sim balins_dataset balins_dataset_feed balins_eval)
  target_compile_definitions(test_core_calibration PRIVATE BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(test_core_calibration PRIVATE ${PROJECT_SOURCE_DIR})
endif()
