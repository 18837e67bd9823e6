# balins_ablate: the ablation runner behind `balins ablate` (plans, variant
# option files, child processes, run-folder outcomes, Tables IV/V/VI).
add_library(balins_ablate
  ablate_plan.cpp
  ablate_runner.cpp
  ablate_tables.cpp
  file_utils.cpp
  process_pool.cpp
  run_outcome.cpp
  table_figures.cpp
  table_files.cpp
)
target_include_directories(balins_ablate PUBLIC ${PROJECT_SOURCE_DIR})
# Names in --suite / --variants are also looked up in the source tree's configs/.
target_compile_definitions(balins_ablate PRIVATE BALINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# core reads the YAML overlays (only core reads YAML); eval reads the metrics JSON.
target_link_libraries(balins_ablate PUBLIC balins_core_yaml balins_eval PRIVATE balins_warnings)
