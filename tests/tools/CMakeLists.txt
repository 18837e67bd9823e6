# tests/tools: one balins_add_test block per area (bag, sim, eval, ...).

# Evaluation (tools/eval): TUM files, association, alignment, metrics, plots.
if(TARGET balins_eval)
  balins_add_test(test_eval
    SOURCES
      test_eval_tum.cpp
      test_eval_alignment.cpp
      test_eval_metrics.cpp
      test_eval_streamed.cpp
      test_eval_plots.cpp
      test_eval_json.cpp
      test_eval_result_folder.cpp
    LIBS balins_eval)
endif()

# The strict YAML reader of core/config (simulator, dataset and estimator configs).
if(TARGET balins_config)
  balins_add_test(test_sim_yaml_reader SOURCES test_sim_yaml_reader.cpp LIBS balins_config)
endif()

# Sensor setups (core/config/sensor_setup.h) and the presets of configs/sensors.
if(TARGET balins_sensor_setup AND TARGET balins_core_yaml)
  balins_add_test(test_sensor_setup SOURCES test_sensor_setup.cpp LIBS balins_sensor_setup balins_core_yaml)
  target_compile_definitions(test_sensor_setup PRIVATE BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# `balins run` on bags of every driver layout with a sensor setup (SLOW: real runs).
if(TARGET balins AND TARGET balins_sensor_setup)
  balins_add_test(test_run_bags SLOW SOURCES test_run_bags.cpp LIBS balins_sensor_setup balins_dataset balins_eval)
  target_compile_definitions(test_run_bags PRIVATE BALINS_EXECUTABLE="$<TARGET_FILE:balins>"
    BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BALINS_SETUP_BAG_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/write_setup_bags.py")
  add_dependencies(test_run_bags balins)
endif()

# ROS1 bag reader and writer, decoders and encoders (tools/bag).
if(TARGET balins_bag)
  balins_add_test(test_bag
    SOURCES
      test_bag_real.cpp
      test_bag_python.cpp
      test_bag_fuzz.cpp
      test_bag_errors.cpp
      test_bag_cut.cpp
      test_bag_point_time.cpp
      test_bag_writer.cpp
    LIBS balins_bag)
  target_compile_definitions(test_bag PRIVATE
    BALINS_BAG_WRITER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/write_test_bags.py")
  balins_add_test(test_bag_cut_all SLOW SOURCES test_bag_cut_all.cpp LIBS balins_bag)
endif()
if(TARGET balins_sim)
  balins_add_test(test_sim
    SOURCES test_sim_raycast.cpp test_sim_lidar.cpp test_sim_trajectory.cpp test_sim_imu.cpp
      test_sim_simulate.cpp
    LIBS balins_sim)
endif()
if(TARGET balins_dataset_feed)
  balins_add_test(test_dataset
    SOURCES test_dataset_io.cpp
    LIBS balins_dataset_feed)
endif()

# The result files of `balins run` (tools/cli): streamed lines, event order;
# and the run stopped by signals through the executable (SLOW: real runs).
if(TARGET balins_run_results)
  balins_add_test(test_run_results SOURCES test_run_result_streams.cpp LIBS balins_run_results)
  target_include_directories(test_run_results PRIVATE ${PROJECT_SOURCE_DIR})
  if(TARGET balins)
    balins_add_test(test_run_interrupt SLOW SOURCES test_run_interrupt.cpp LIBS balins_core balins_core_yaml balins_eval)
    target_include_directories(test_run_interrupt PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(test_run_interrupt PRIVATE BALINS_EXECUTABLE="$<TARGET_FILE:balins>"
                               BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(test_run_interrupt balins)
    if(TARGET balins_bag)
      balins_add_test(test_run_fuzz SOURCES test_run_fuzz.cpp LIBS balins_bag)
      target_compile_definitions(test_run_fuzz PRIVATE BALINS_EXECUTABLE="$<TARGET_FILE:balins>"
                                 BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                 BALINS_BAG_WRITER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/write_test_bags.py")
      add_dependencies(test_run_fuzz balins)
      balins_add_test(test_run_fuzz_dataset SLOW SOURCES test_run_fuzz_dataset.cpp LIBS balins_bag)
      target_compile_definitions(test_run_fuzz_dataset PRIVATE BALINS_EXECUTABLE="$<TARGET_FILE:balins>"
                                 BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      add_dependencies(test_run_fuzz_dataset balins)
    endif()
  endif()
endif()

# Ablation runner (tools/ablate): tables from hand-made run folders (fast), and
# an end-to-end smoke run through the balins executable (SLOW: real estimator runs).
if(TARGET balins_ablate)
  balins_add_test(test_ablate SOURCES test_ablate_tables.cpp LIBS balins_ablate)
  if(TARGET balins)
    balins_add_test(test_ablate_smoke SLOW SOURCES test_ablate_smoke.cpp LIBS balins_ablate)
    target_compile_definitions(test_ablate_smoke PRIVATE BALINS_EXECUTABLE="$<TARGET_FILE:balins>")
    add_dependencies(test_ablate_smoke balins)
  endif()
endif()

# Simulated sequences written as bags (balins simulate --bag): read by
# python3-rosbag and checked against their dataset folders (fast, also under
# the sanitizers), and run from the bag and from the folder (SLOW: estimator runs).
if(TARGET balins)
  balins_add_test(test_sim_bags SOURCES test_sim_bags.cpp LIBS balins_eval)
  balins_add_test(test_sim_bag_runs SLOW SOURCES test_sim_bag_runs.cpp LIBS balins_eval)
  foreach(t test_sim_bags test_sim_bag_runs)
    target_compile_definitions(${t} PRIVATE BALINS_EXECUTABLE="$<TARGET_FILE:balins>"
      BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      BALINS_CHECK_SIM_BAG_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/check_sim_bag.py")
    add_dependencies(${t} balins)
  endforeach()
endif()
