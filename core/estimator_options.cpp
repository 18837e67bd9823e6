#include "core/estimator_options.h"

#include <cmath>
#include <stdexcept>

#include "core/estimator_types.h"

namespace balins {

const char* toString(MeasurementModel model) {
  switch (model) {
    case MeasurementModel::kBaLins:
      return "ba_lins";
    case MeasurementModel::kFfLins:
      return "ff_lins";
  }
  return "?";
}

MeasurementModel parseMeasurementModel(const std::string& name) {
  if (name == "ba_lins") return MeasurementModel::kBaLins;
  if (name == "ff_lins") return MeasurementModel::kFfLins;
  throw std::invalid_argument("unknown measurement model '" + name + "' (expected ba_lins or ff_lins)");
}

const char* toString(BaFormulation formulation) {
  switch (formulation) {
    case BaFormulation::kThickness:
      return "thickness";
    case BaFormulation::kThicknessCurvature:
      return "thickness_curvature";
    case BaFormulation::kPlaneLandmarks:
      return "plane_landmarks";
  }
  return "?";
}

const char* toString(EventKind kind) {
  switch (kind) {
    case EventKind::kInitialized:
      return "initialized";
    case EventKind::kInitWaiting:
      return "init_waiting";
    case EventKind::kFrameDropped:
      return "frame_dropped";
    case EventKind::kFewConstraints:
      return "few_constraints";
    case EventKind::kDegenerate:
      return "degenerate";
    case EventKind::kSolveRejected:
      return "solve_rejected";
    case EventKind::kTimeDelayReset:
      return "time_delay_reset";
    case EventKind::kImuGap:
      return "imu_gap";
    case EventKind::kLidarGap:
      return "lidar_gap";
    case EventKind::kReinitialized:
      return "reinitialized";
  }
  return "?";
}

namespace {

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("EstimatorOptions.") + field + ": " + what);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

void validate(const EstimatorOptions& o) {
  require(o.window_size >= 2, "window_size", "must be >= 2");
  require(positive(o.imu_max_gap), "imu_max_gap", "must be > 0");
  require(positive(o.imu_buffer_duration) && o.imu_buffer_duration >= 1.0, "imu_buffer_duration",
          "must be >= 1 s (deskewing and re-propagation look back in time)");
  require(positive(o.reintegration_sigma), "reintegration_sigma", "must be > 0");
  require(positive(o.point_to_plane_sigma), "point_to_plane_sigma", "must be > 0");
  require(o.optimization.first_iterations >= 0, "optimization.first_iterations", "must be >= 0");
  require(o.optimization.second_iterations >= 0, "optimization.second_iterations", "must be >= 0");
  require(o.optimization.first_iterations + o.optimization.second_iterations > 0, "optimization",
          "at least one iteration is needed");
  require(positive(o.optimization.outlier_chi2), "optimization.outlier_chi2", "must be > 0");
  require(positive(o.optimization.huber_delta), "optimization.huber_delta", "must be > 0");
  require(nonNegative(o.optimization.min_cost_change), "optimization.min_cost_change", "must be >= 0");
  require(positive(o.optimization.initial_lambda), "optimization.initial_lambda", "must be > 0");
  require(nonNegative(o.optimization.exact_robust_curvature_below) && o.optimization.exact_robust_curvature_below < 1.0,
          "optimization.exact_robust_curvature_below", "must be in [0, 1)");
  require(nonNegative(o.deskew_pose_step) && o.deskew_pose_step <= 0.05, "lidar.deskew_pose_step",
          "must be in [0, 0.05] s (0: exact)");
  require(o.optimization.num_threads >= 1, "optimization.num_threads", "must be >= 1");
  require(o.calibration.q_b_r.coeffs().allFinite() && std::abs(o.calibration.q_b_r.norm() - 1.0) < 1e-3,
          "calibration.q_b_r", "must be a unit quaternion");
  require(o.calibration.p_b_r.allFinite(), "calibration.p_b_r", "must be finite");
  require(std::isfinite(o.calibration.time_delay), "calibration.time_delay", "must be finite");
  require(nonNegative(o.calibration.td_min_speed), "calibration.td_min_speed", "must be >= 0");
  require(positive(o.calibration.td_reset_threshold), "calibration.td_reset_threshold", "must be > 0");
  require(positive(o.calibration.extrinsic_prior_position_std), "calibration.extrinsic_prior_position_std",
          "must be > 0");
  require(positive(o.calibration.extrinsic_prior_rotation_std_deg), "calibration.extrinsic_prior_rotation_std_deg",
          "must be > 0");
  require(nonNegative(o.calibration.min_information_ratio), "calibration.min_information_ratio",
          "must be >= 0 (0: no observability test)");
  require(positive(o.calibration.time_delay_guess_std), "calibration.time_delay_guess_std", "must be > 0");
  require(nonNegative(o.calibration.correction_chi2), "calibration.correction_chi2", "must be >= 0");
  require(nonNegative(o.calibration.extrinsic_random_walk_position), "calibration.extrinsic_random_walk_position",
          "must be >= 0 (0: no walk)");
  require(nonNegative(o.calibration.extrinsic_random_walk_rotation_deg),
          "calibration.extrinsic_random_walk_rotation_deg", "must be >= 0 (0: no walk)");
  require(nonNegative(o.calibration.time_delay_random_walk), "calibration.time_delay_random_walk",
          "must be >= 0 (0: no walk)");
  require(positive(o.priors.position_std), "priors.position_std", "must be > 0");
  require(positive(o.priors.attitude_std_deg), "priors.attitude_std_deg", "must be > 0");
  require(positive(o.priors.velocity_std), "priors.velocity_std", "must be > 0");
  require(nonNegative(o.priors.gyro_bias_std), "priors.gyro_bias_std", "must be >= 0 (0: the IMU's in-run bias std)");
  require(nonNegative(o.priors.accel_bias_std), "priors.accel_bias_std",
          "must be >= 0 (0: the IMU's turn-on bias figure)");
  require(positive(o.priors.gyro_bias_bound_deg_h), "priors.gyro_bias_bound_deg_h", "must be > 0");
  require(positive(o.priors.accel_bias_bound_mgal), "priors.accel_bias_bound_mgal", "must be > 0");
  require(o.failure.min_lidar_constraints >= 0, "failure.min_lidar_constraints", "must be >= 0");
  require(nonNegative(o.failure.degeneracy_eigen_ratio), "failure.degeneracy_eigen_ratio", "must be >= 0");
  require(positive(o.failure.max_position_correction), "failure.max_position_correction", "must be > 0");
  require(positive(o.failure.max_rotation_correction_deg), "failure.max_rotation_correction_deg", "must be > 0");
  require(positive(o.failure.max_speed), "failure.max_speed", "must be > 0");
  require(positive(o.failure.max_frame_wait), "failure.max_frame_wait", "must be > 0");
  require(positive(o.failure.max_lidar_gap), "failure.max_lidar_gap", "must be > 0");
  require(o.imu_max_bridged_gap >= o.imu_max_gap && std::isfinite(o.imu_max_bridged_gap), "imu_max_bridged_gap",
          "must be finite and >= imu.max_gap");
  require(o.query.point_filter_num >= 1, "query.point_filter_num", "must be >= 1");
  require(positive(o.query.voxel_size), "query.voxel_size", "must be > 0");
  require(positive(o.map.voxel_size), "map.voxel_size", "must be > 0");
  require(positive(o.keyframe.max_interval), "keyframe.max_interval", "must be > 0");
  require(positive(o.keyframe.max_translation), "keyframe.max_translation", "must be > 0");
  require(positive(o.keyframe.max_rotation_deg), "keyframe.max_rotation_deg", "must be > 0");
  require(!o.ba.second_order_curvature, "ba.second_order_curvature",
          "is set by formulation (kThicknessCurvature), not directly");
  require(o.formulation != BaFormulation::kThicknessCurvature || o.ba.fit == PlaneFitMethod::kTotalLeastSquares,
          "formulation", "thickness_curvature needs the total-least-squares plane fit (measurement.plane_fit)");
  try {
    validate(o.preprocess);
    validate(o.association);
    validate(o.same_plane);
    (void)toSi(o.imu_noise);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("EstimatorOptions: ") + e.what());
  }
}

BiasStds initialBiasStds(const EstimatorOptions& o) {
  const ImuNoise noise = toSi(o.imu_noise);
  BiasStds stds;
  stds.gyro = o.priors.gyro_bias_std > 0.0 ? o.priors.gyro_bias_std : noise.gyro_bias_std;
  if (o.priors.accel_bias_std > 0.0) {
    stds.accel = o.priors.accel_bias_std;
  } else {
    const double turn_on = noise.accel_turn_on_bias_std > 0.0 ? noise.accel_turn_on_bias_std
                                                              : kUnstatedAccelTurnOnBiasMg * 1e-3 * kStandardGravity;
    stds.accel = std::max(turn_on, noise.accel_bias_std);
  }
  // A zero std would make the prior singular.
  stds.gyro = std::max(stds.gyro, 1e-9);
  stds.accel = std::max(stds.accel, 1e-9);
  return stds;
}

}  // namespace balins
