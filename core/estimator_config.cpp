#include "core/estimator_config.h"

#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/config/yaml_reader.h"

namespace balins {

namespace {

// One description of every key, walked by the reader and by the writer, so
// the two cannot disagree: one function per YAML section.
template <class Visitor>
void visitImuSection(EstimatorOptions& o, Visitor& v) {
  v.imuPreset(o.imu_noise);
  v.real("arw_deg_sqrt_h", o.imu_noise.arw_deg_sqrt_h);
  v.real("vrw_m_s_sqrt_h", o.imu_noise.vrw_m_s_sqrt_h);
  v.real("gyro_bias_std_deg_h", o.imu_noise.gyro_bias_std_deg_h);
  v.real("accel_bias_std_mgal", o.imu_noise.accel_bias_std_mgal);
  v.real("correlation_time_h", o.imu_noise.correlation_time_h);
  v.real("gyro_turn_on_bias_deg_h", o.imu_noise.gyro_turn_on_bias_deg_h);
  v.real("accel_turn_on_bias_mg", o.imu_noise.accel_turn_on_bias_mg);
  v.real("gravity", o.gravity.magnitude);
  v.real("max_gap", o.imu_max_gap);
  v.real("max_bridged_gap", o.imu_max_bridged_gap);
  v.real("buffer_duration", o.imu_buffer_duration);
  v.real("reintegration_sigma", o.reintegration_sigma);
}

template <class Visitor>
void visitInitializationSection(EstimatorOptions& o, Visitor& v) {
  StaticInitOptions& s = o.initialization;
  v.real("window", s.window);
  v.real("min_still_duration", s.min_still_duration);
  v.real("gyro_std_max", s.gyro_std_max);
  v.real("accel_std_max", s.accel_std_max);
  v.real("gyro_mean_max", s.gyro_mean_max);
  v.real("accel_norm_tolerance", s.accel_norm_tolerance);
  v.real("gyro_mean_change_max", s.gyro_mean_change_max);
  v.real("accel_mean_change_max", s.accel_mean_change_max);
  v.boolean("accel_bias_along_gravity", s.accel_bias_along_gravity);
  v.boolean("wait_for_motion", s.wait_for_motion);
  v.realOrInfinity("max_wait", s.max_wait);  // 0 in YAML: wait forever
}

template <class Visitor>
void visitLidarSection(EstimatorOptions& o, Visitor& v) {
  v.real("min_range", o.preprocess.min_range);
  v.real("max_range", o.preprocess.max_range);
  v.boolean("livox_tag_filter", o.preprocess.livox_tag_filter);
  v.integer("scan_lines", o.preprocess.scan_lines);
  v.integer("point_filter_num", o.preprocess.point_filter_num);
  v.real("map_voxel_size", o.map.voxel_size);
  v.integer("query_point_filter_num", o.query.point_filter_num);
  v.real("query_voxel_size", o.query.voxel_size);
  v.real("deskew_pose_step", o.deskew_pose_step);
}

template <class Visitor>
void visitKeyframeSection(EstimatorOptions& o, Visitor& v) {
  v.real("max_interval", o.keyframe.max_interval);
  v.real("max_translation", o.keyframe.max_translation);
  v.real("max_rotation_deg", o.keyframe.max_rotation_deg);
}

template <class Visitor>
void visitAssociationSection(EstimatorOptions& o, Visitor& v) {
  v.integer("num_neighbors", o.association.num_neighbors);
  v.real("max_neighbor_distance", o.association.max_neighbor_distance);
  v.real("max_neighbor_plane_distance", o.association.max_neighbor_plane_distance);
  v.real("max_point_distance", o.association.max_point_distance);
  v.real("max_distance_over_sqrt_range", o.association.max_distance_over_sqrt_range);
}

template <class Visitor>
void visitMeasurementSection(EstimatorOptions& o, Visitor& v) {
  v.enumeration("covariance", o.same_plane.covariance,
                {{"adaptive", CovarianceMode::kAdaptive}, {"fixed", CovarianceMode::kFixed}});
  v.real("sigma_eps", o.same_plane.sigma_eps);
  v.real("min_sigma_eps", o.same_plane.min_sigma_eps);
  v.enumeration("point_selection", o.same_plane.selection,
                {{"nearest", SamePlaneSelection::kNearest},
                 {"second", SamePlaneSelection::kSecond},
                 {"middle", SamePlaneSelection::kMiddle},
                 {"furthest", SamePlaneSelection::kFurthest}});
  v.enumeration("jacobian", o.ba.jacobian,
                {{"paper", BaJacobian::kPaper}, {"with_plane_terms", BaJacobian::kWithPlaneTerms}});
  v.enumeration("formulation", o.formulation,
                {{"thickness", BaFormulation::kThickness},
                 {"thickness_curvature", BaFormulation::kThicknessCurvature},
                 {"plane_landmarks", BaFormulation::kPlaneLandmarks}});
  v.enumeration("plane_fit", o.ba.fit,
                {{"algebraic", PlaneFitMethod::kAlgebraic},
                 {"total_least_squares", PlaneFitMethod::kTotalLeastSquares}});
  v.real("outlier_sigmas", o.same_plane.outlier_sigmas);
  v.integer("min_points", o.same_plane.min_points);
  v.real("point_to_plane_sigma", o.point_to_plane_sigma);
  v.boolean("ba_point_to_plane_warmup", o.ba_point_to_plane_warmup);
}

template <class Visitor>
void visitOptimizationSection(EstimatorOptions& o, Visitor& v) {
  OptimizationOptions& p = o.optimization;
  v.integer("first_iterations", p.first_iterations);
  v.integer("second_iterations", p.second_iterations);
  v.boolean("cull_outliers", p.cull_outliers);
  v.real("outlier_chi2", p.outlier_chi2);
  v.real("huber_delta", p.huber_delta);
  v.integer("num_threads", p.num_threads);
  v.real("min_cost_change", p.min_cost_change);
  v.real("initial_lambda", p.initial_lambda);
  v.real("exact_robust_curvature_below", p.exact_robust_curvature_below);
  v.boolean("first_estimate_jacobians", p.first_estimate_jacobians);
  v.boolean("subtract_remeasured_planes", p.subtract_remeasured_planes);
}

template <class Visitor>
void visitCalibrationSection(EstimatorOptions& o, Visitor& v) {
  CalibrationOptions& c = o.calibration;
  v.transform("extrinsic", c.p_b_r, c.q_b_r);
  v.real("time_delay", c.time_delay);
  v.boolean("estimate_extrinsic", c.estimate_extrinsic);
  v.boolean("estimate_time_delay", c.estimate_time_delay);
  v.boolean("hold_until_window_full", c.hold_until_window_full);
  v.boolean("marginalize_waiting", c.marginalize_waiting);
  v.real("td_min_speed", c.td_min_speed);
  v.real("td_reset_threshold", c.td_reset_threshold);
  v.real("extrinsic_prior_position_std", c.extrinsic_prior_position_std);
  v.real("extrinsic_prior_rotation_std_deg", c.extrinsic_prior_rotation_std_deg);
  v.real("min_information_ratio", c.min_information_ratio);
  v.real("correction_chi2", c.correction_chi2);
  v.real("time_delay_guess_std", c.time_delay_guess_std);
  v.real("extrinsic_random_walk_position", c.extrinsic_random_walk_position);
  v.real("extrinsic_random_walk_rotation_deg", c.extrinsic_random_walk_rotation_deg);
  v.real("time_delay_random_walk", c.time_delay_random_walk);
}

template <class Visitor>
void visitPriorsSection(EstimatorOptions& o, Visitor& v) {
  PriorOptions& p = o.priors;
  v.real("position_std", p.position_std);
  v.real("attitude_std_deg", p.attitude_std_deg);
  v.real("velocity_std", p.velocity_std);
  v.real("gyro_bias_std", p.gyro_bias_std);
  v.real("accel_bias_std", p.accel_bias_std);
  v.real("gyro_bias_bound_deg_h", p.gyro_bias_bound_deg_h);
  v.real("accel_bias_bound_mgal", p.accel_bias_bound_mgal);
}

template <class Visitor>
void visitFailureSection(EstimatorOptions& o, Visitor& v) {
  FailureOptions& f = o.failure;
  v.integer("min_lidar_constraints", f.min_lidar_constraints);
  v.real("degeneracy_eigen_ratio", f.degeneracy_eigen_ratio);
  v.boolean("project_degenerate_directions", f.project_degenerate_directions);
  v.real("max_position_correction", f.max_position_correction);
  v.real("max_rotation_correction_deg", f.max_rotation_correction_deg);
  v.real("max_speed", f.max_speed);
  v.real("max_frame_wait", f.max_frame_wait);
  v.real("max_lidar_gap", f.max_lidar_gap);
}

template <class Visitor>
void visitOptions(EstimatorOptions& o, Visitor& v) {
  v.enumeration("model", o.model, {{"ba_lins", MeasurementModel::kBaLins}, {"ff_lins", MeasurementModel::kFfLins}});
  v.integer("window_size", o.window_size);
  v.section("imu", [&] { visitImuSection(o, v); });
  v.section("initialization", [&] { visitInitializationSection(o, v); });
  v.section("lidar", [&] { visitLidarSection(o, v); });
  v.section("keyframe", [&] { visitKeyframeSection(o, v); });
  v.section("association", [&] { visitAssociationSection(o, v); });
  v.section("measurement", [&] { visitMeasurementSection(o, v); });
  v.section("optimization", [&] { visitOptimizationSection(o, v); });
  v.section("calibration", [&] { visitCalibrationSection(o, v); });
  v.section("priors", [&] { visitPriorsSection(o, v); });
  v.section("failure", [&] { visitFailureSection(o, v); });
}

class Reader {
 public:
  explicit Reader(config::YamlMap root) : map_(std::move(root)) {}

  void section(const std::string& key, const std::function<void()>& body) {
    if (!map_.has(key)) return;
    config::YamlMap outer = map_;
    map_ = outer.getMap(key);
    body();
    map_ = outer;
  }
  void real(const std::string& key, double& value) { value = map_.getDouble(key, value); }
  void integer(const std::string& key, int& value) { value = map_.getInt(key, value); }
  // YAML has no portable infinity that the strict reader accepts: 0 stands for it.
  void realOrInfinity(const std::string& key, double& value) {
    if (!map_.has(key)) return;
    const double v = map_.getDouble(key);
    if (v < 0.0) map_.fail(key, "must be >= 0 (0: no limit)");
    value = v == 0.0 ? std::numeric_limits<double>::infinity() : v;
  }
  void boolean(const std::string& key, bool& value) { value = map_.getBool(key, value); }
  template <class E>
  void enumeration(const std::string& key, E& value, const std::vector<std::pair<const char*, E>>& names) {
    if (!map_.has(key)) return;
    const std::string s = map_.getString(key);
    std::string known;
    for (const auto& n : names) {
      if (s == n.first) {
        value = n.second;
        return;
      }
      known += (known.empty() ? "" : ", ") + std::string(n.first);
    }
    map_.fail(key, "unknown value '" + s + "' (expected one of: " + known + ")");
  }
  void transform(const std::string& key, Eigen::Vector3d& p, Eigen::Quaterniond& q) {
    if (!map_.has(key)) return;
    const config::YamlMap m = map_.getMap(key);
    p = m.getVector3("p", p);
    if (m.hasRotation()) q = m.readRotation();
  }
  void imuPreset(ImuNoiseDatasheet& noise) {
    if (!map_.has("preset")) return;
    const std::string name = map_.getString("preset");
    try {
      noise = imuNoisePreset(name);
    } catch (const std::invalid_argument& e) {
      map_.fail("preset", e.what());
    }
  }
  const config::YamlMap& map() const { return map_; }

 private:
  config::YamlMap map_;
};

class Writer {
 public:
  void section(const std::string& key, const std::function<void()>& body) {
    out_ << key << ":\n";
    indent_ = "  ";
    body();
    indent_.clear();
  }
  void real(const std::string& key, double value) {
    out_ << indent_ << key << ": ";
    out_ << std::setprecision(17) << value << "\n";
  }
  void realOrInfinity(const std::string& key, double value) { real(key, std::isinf(value) ? 0.0 : value); }
  void integer(const std::string& key, int value) { out_ << indent_ << key << ": " << value << "\n"; }
  void boolean(const std::string& key, bool value) {
    out_ << indent_ << key << ": " << (value ? "true" : "false") << "\n";
  }
  template <class E>
  void enumeration(const std::string& key, E value, const std::vector<std::pair<const char*, E>>& names) {
    for (const auto& n : names) {
      if (n.second == value) out_ << indent_ << key << ": " << n.first << "\n";
    }
  }
  void transform(const std::string& key, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    out_ << std::setprecision(17) << indent_ << key << ": {p: [" << p.x() << ", " << p.y() << ", " << p.z()
         << "], q_wxyz: [" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << "]}\n";
  }
  void imuPreset(const ImuNoiseDatasheet&) {}  // the numbers are written instead
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
  std::string indent_;
};

EstimatorOptions readFrom(const config::YamlDocument& doc, const EstimatorOptions& base) {
  EstimatorOptions o = base;
  Reader reader(doc.root());
  visitOptions(o, reader);
  // A `sensors:` section is a sensor setup (core/config/sensor_setup.h),
  // read and checked by its own reader.
  doc.requireAllConsumedExcept("sensors");
  try {
    validate(o);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(doc.sourceName() + ": " + e.what());
  }
  return o;
}

}  // namespace

EstimatorOptions loadEstimatorConfig(const std::string& path, const EstimatorOptions& base) {
  return readFrom(config::YamlDocument::loadFile(path), base);
}

EstimatorOptions parseEstimatorConfig(const std::string& text, const std::string& source_name,
                                      const EstimatorOptions& base) {
  return readFrom(config::YamlDocument::parse(text, source_name), base);
}

std::string estimatorConfigToYaml(const EstimatorOptions& options) {
  EstimatorOptions copy = options;
  Writer writer;
  visitOptions(copy, writer);
  return "# balins estimator options (every key; see core/estimator_config.h)\n" + writer.str();
}

}  // namespace balins
