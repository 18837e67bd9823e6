// EstimatorOptions from and to YAML (the strict reader of core/config).
//
// Every key of EstimatorOptions has a YAML name; the layout is
//   model: ba_lins | ff_lins
//   window_size: 10
//   imu:          {preset | arw_deg_sqrt_h, vrw_m_s_sqrt_h, gyro_bias_std_deg_h,
//                  accel_bias_std_mgal, correlation_time_h; gravity, max_gap,
//                  max_bridged_gap, buffer_duration, reintegration_sigma}
//   initialization: {window, min_still_duration, gyro_std_max, accel_std_max,
//                  gyro_mean_max, accel_norm_tolerance, gyro_mean_change_max,
//                  accel_mean_change_max, wait_for_motion, max_wait (0: forever)}
//   lidar:        {min_range, max_range, livox_tag_filter, scan_lines,
//                  point_filter_num, map_voxel_size, query_point_filter_num,
//                  query_voxel_size}
//   keyframe:     {max_interval, max_translation, max_rotation_deg}
//   association:  {num_neighbors, max_neighbor_distance, max_neighbor_plane_distance,
//                  max_point_distance, max_distance_over_sqrt_range}
//   measurement:  {covariance: adaptive|fixed, sigma_eps, min_sigma_eps,
//                  point_selection: nearest|second|middle|furthest,
//                  jacobian: paper|with_plane_terms,
//                  plane_fit: algebraic|total_least_squares, outlier_sigmas,
//                  min_points, point_to_plane_sigma, ba_point_to_plane_warmup}
//   optimization: {first_iterations, second_iterations, cull_outliers, outlier_chi2,
//                  huber_delta, num_threads, first_estimate_jacobians}
//   calibration:  {extrinsic: {p: [x, y, z], q_wxyz: [w, x, y, z] | R: [9]},
//                  time_delay, estimate_extrinsic, estimate_time_delay,
//                  hold_until_window_full, td_min_speed, td_reset_threshold,
//                  extrinsic_prior_position_std, extrinsic_prior_rotation_std_deg}
//   priors:       {position_std, attitude_std_deg, velocity_std, gyro_bias_std,
//                  accel_bias_std, gyro_bias_bound_deg_h, accel_bias_bound_mgal}
//   failure:      {min_lidar_constraints, degeneracy_eigen_ratio,
//                  max_position_correction, max_rotation_correction_deg,
//                  max_speed, max_frame_wait, max_lidar_gap}
//   sensors:      a sensor setup (core/config/sensor_setup.h), not read here
// Every key is optional: an absent key keeps the value of `base`. Unknown
// keys, wrong types, bare-quaternion rotations and out-of-range values are
// config::ConfigError naming the file, line and key path.
#pragma once

#include <string>

#include "core/estimator_options.h"

namespace balins {

// Reads a YAML file over `base`. Throws config::ConfigError.
EstimatorOptions loadEstimatorConfig(const std::string& path, const EstimatorOptions& base = {});
// Same from text (source_name stands for the file name in messages).
EstimatorOptions parseEstimatorConfig(const std::string& text, const std::string& source_name,
                                      const EstimatorOptions& base = {});

// The complete options as YAML that parseEstimatorConfig reads back to the
// same values (the "resolved config" of a run).
std::string estimatorConfigToYaml(const EstimatorOptions& options);

}  // namespace balins
