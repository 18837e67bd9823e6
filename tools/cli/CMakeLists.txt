# The `balins` command line: one file per subcommand, dispatched by main.cpp.
add_executable(balins
  main.cpp
)
target_include_directories(balins PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(balins PRIVATE balins_warnings)
# `balins --version`: the project version and the git commit of the build.
add_custom_target(balins_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_commit.h
          -P ${PROJECT_SOURCE_DIR}/cmake/BalinsGitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_commit.h
  COMMENT "balins --version: git commit")
add_dependencies(balins balins_git_commit)
target_include_directories(balins PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(balins PRIVATE BALINS_VERSION="${PROJECT_VERSION}")
# Evaluation and plots (tools/eval).
target_sources(balins PRIVATE cmd_eval.cpp cmd_plot.cpp)
target_link_libraries(balins PRIVATE balins_eval)
# ROS1 bags (tools/bag).
target_sources(balins PRIVATE cmd_bag.cpp)
target_link_libraries(balins PRIVATE balins_bag)
# Simulator (tools/sim), and its sequences written as bags (tools/dataset/dataset_bag.h).
target_sources(balins PRIVATE cmd_simulate.cpp)
target_link_libraries(balins PRIVATE balins_sim balins_dataset_bag)
# The estimator (core/). The result files of `balins run` and its stop
# signals are a library of their own, so that tests link them.
add_library(balins_run_results STATIC line_file.cpp result_streams.cpp run_recorder.cpp stop_signals.cpp)
target_include_directories(balins_run_results PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(balins_run_results PUBLIC balins_core balins_eval PRIVATE balins_warnings)
target_sources(balins PRIVATE cmd_run.cpp run_input.cpp run_sensors.cpp bag_feed.cpp)
target_link_libraries(balins PRIVATE balins_core balins_core_yaml balins_sensor_setup balins_dataset balins_dataset_feed
  balins_bag balins_eval balins_run_results)
# Ablation runner, Tables IV/V/VI (tools/ablate).
target_sources(balins PRIVATE cmd_ablate.cpp)
target_link_libraries(balins PRIVATE balins_ablate)
