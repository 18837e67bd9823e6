# balins_eval: TUM trajectories, association, Umeyama alignment, ATE/ARE/RPE/
# end-to-end metrics, their table/JSON reports, and SVG plots.
add_library(balins_eval
  alignment.cpp
  argument_parsing.cpp
  association.cpp
  json_value.cpp
  line_plot.cpp
  metrics_report.cpp
  result_folder.cpp
  svg_writer.cpp
  streamed_evaluation.cpp
  trajectory_metrics.cpp
  trajectory_plots.cpp
  tum_trajectory.cpp
)
target_include_directories(balins_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(balins_eval PUBLIC balins_solver Eigen3::Eigen PRIVATE balins_warnings)
