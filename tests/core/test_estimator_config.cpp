// YAML options of the estimator: every mistake is an error naming the key;
// the resolved config written by a run reads back to the same options.
#include <catch2/catch.hpp>

#include "core/config/yaml_reader.h"
#include "core/estimator_config.h"
#include "imu/gravity.h"

namespace balins {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseEstimatorConfig(yaml, "test.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("estimator config: unknown keys, wrong types and bare quaternions name the key", "[core][config]") {
  using Catch::Matchers::Contains;
  CHECK_THAT(errorOf("optimization:\n  first_iteratons: 5\n"), Contains("first_iteratons"));
  CHECK_THAT(errorOf("windw_size: 10\n"), Contains("windw_size"));
  CHECK_THAT(errorOf("window_size: ten\n"), Contains("window_size"));
  CHECK_THAT(errorOf("optimization:\n  first_iterations: 2.5\n"), Contains("optimization.first_iterations"));
  CHECK_THAT(errorOf("calibration:\n  extrinsic: {p: [0, 0, 0], q: [1, 0, 0, 0]}\n"), Contains("calibration.extrinsic"));
  CHECK_THAT(errorOf("calibration:\n  extrinsic: [1, 0, 0, 0]\n"), Contains("calibration.extrinsic"));
  CHECK_THAT(errorOf("model: ba-lins\n"), Contains("model"));
  CHECK_THAT(errorOf("measurement:\n  point_selection: closest\n"), Contains("measurement.point_selection"));
  CHECK_THAT(errorOf("imu:\n  preset: nonexistent\n"), Contains("imu.preset"));
  // Out-of-range values are reported with the option's name.
  CHECK_THAT(errorOf("window_size: 1\n"), Contains("window_size"));
  CHECK_THAT(errorOf("optimization:\n  outlier_chi2: -1\n"), Contains("outlier_chi2"));
  CHECK_THROWS_AS(loadEstimatorConfig("/nonexistent/balins.yaml"), config::ConfigError);
}

TEST_CASE("estimator config: keys set the options, absent keys keep the base", "[core][config]") {
  EstimatorOptions base;
  base.window_size = 7;
  const EstimatorOptions o = parseEstimatorConfig(
      "model: ff_lins\n"
      "imu: {preset: r3live}\n"
      "measurement: {covariance: fixed, sigma_eps: 0.05, point_selection: furthest, jacobian: with_plane_terms}\n"
      "calibration:\n  extrinsic: {p: [0.1, 0.2, 0.3], q_wxyz: [0, 1, 0, 0]}\n  time_delay: 0.01\n",
      "test.yaml", base);
  CHECK(o.model == MeasurementModel::kFfLins);
  CHECK(o.window_size == 7);
  CHECK(o.imu_noise.arw_deg_sqrt_h == 0.5);  // the R3LIVE row of docs/design.md "Reference values"
  CHECK(o.imu_noise.vrw_m_s_sqrt_h == 1.0);
  CHECK(o.same_plane.covariance == CovarianceMode::kFixed);
  CHECK(o.same_plane.sigma_eps == 0.05);
  CHECK(o.same_plane.selection == SamePlaneSelection::kFurthest);
  CHECK(o.ba.jacobian == BaJacobian::kWithPlaneTerms);
  CHECK(o.calibration.p_b_r.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  // q_wxyz [0, 1, 0, 0]: 180 deg about x, written with named order.
  CHECK(std::abs(o.calibration.q_b_r.x()) == Approx(1.0));
  CHECK(o.calibration.time_delay == 0.01);
}

TEST_CASE("estimator config: the resolved YAML reads back to the same options", "[core][config]") {
  EstimatorOptions o;
  o.model = MeasurementModel::kFfLins;
  o.same_plane.selection = SamePlaneSelection::kMiddle;
  // Exactly representable (180 deg about x), so the text round trip is exact;
  // a general rotation is renormalized by the reader (checked with isApprox).
  o.calibration.q_b_r = Eigen::Quaterniond(0, 1, 0, 0);
  o.calibration.p_b_r = Eigen::Vector3d(0.1, -0.2, 0.3);
  o.optimization.outlier_chi2 = 6.635;
  o.initialization.max_wait = 30.0;
  const std::string yaml = estimatorConfigToYaml(o);
  const EstimatorOptions back = parseEstimatorConfig(yaml, "resolved.yaml");
  CHECK(estimatorConfigToYaml(back) == yaml);
  CHECK(back.calibration.q_b_r.isApprox(o.calibration.q_b_r, 1e-15));
  CHECK(back.model == o.model);
  CHECK(back.same_plane.selection == o.same_plane.selection);
  CHECK(back.optimization.outlier_chi2 == o.optimization.outlier_chi2);
  EstimatorOptions r = o;
  r.calibration.q_b_r = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  CHECK(parseEstimatorConfig(estimatorConfigToYaml(r), "r.yaml").calibration.q_b_r.isApprox(r.calibration.q_b_r, 1e-15));
  // The default max_wait is infinite and must survive the round trip too.
  const EstimatorOptions d = parseEstimatorConfig(estimatorConfigToYaml(EstimatorOptions{}), "defaults.yaml");
  CHECK(std::isinf(d.initialization.max_wait));
}

}  // namespace balins

namespace balins {

// The first keyframe's bias priors: their keys read and write, a negative
// std is an error naming the key, and the defaults resolve to the figures
// the options' comments promise (estimator_options.h, PriorOptions).
TEST_CASE("estimator config: the bias priors are read, written back and range-checked", "[core][config]") {
  using Catch::Matchers::Contains;
  const EstimatorOptions o = parseEstimatorConfig("priors: {gyro_bias_std: 0.001, accel_bias_std: 0.05}\n", "test.yaml");
  CHECK(o.priors.gyro_bias_std == 0.001);
  CHECK(o.priors.accel_bias_std == 0.05);
  const EstimatorOptions back = parseEstimatorConfig(estimatorConfigToYaml(o), "resolved.yaml");
  CHECK(back.priors.gyro_bias_std == 0.001);
  CHECK(back.priors.accel_bias_std == 0.05);
  CHECK_THAT(errorOf("priors: {accel_bias_std: -0.01}\n"), Contains("priors.accel_bias_std"));
  CHECK_THAT(errorOf("priors: {gyro_bias_std: -1}\n"), Contains("priors.gyro_bias_std"));
  CHECK_THAT(errorOf("priors: {accel_bias_stdev: 0.05}\n"), Contains("accel_bias_stdev"));

  // Given values are used as they are.
  CHECK(initialBiasStds(o).gyro == 0.001);
  CHECK(initialBiasStds(o).accel == 0.05);
  // Defaults: gyro at the in-run std; accelerometer at the turn-on figure
  // (1.4 mg here), the in-run std (50 mGal = 0.5 mg) being smaller.
  EstimatorOptions d;
  d.imu_noise.gyro_bias_std_deg_h = 36.0;
  d.imu_noise.accel_bias_std_mgal = 50.0;
  d.imu_noise.accel_turn_on_bias_mg = 1.4;
  CHECK(initialBiasStds(d).gyro == Approx(36.0 * M_PI / 180.0 / 3600.0).epsilon(1e-12));
  CHECK(initialBiasStds(d).accel == Approx(1.4e-3 * kStandardGravity).epsilon(1e-12));
  // An in-run std above the turn-on figure wins; an unstated turn-on bias
  // falls back to kUnstatedAccelTurnOnBiasMg.
  d.imu_noise.accel_bias_std_mgal = 2500.0;
  CHECK(initialBiasStds(d).accel == Approx(2500.0e-5).epsilon(1e-12));
  d.imu_noise.accel_bias_std_mgal = 50.0;
  d.imu_noise.accel_turn_on_bias_mg = 0.0;
  CHECK(initialBiasStds(d).accel == Approx(kUnstatedAccelTurnOnBiasMg * 1e-3 * kStandardGravity).epsilon(1e-12));
}

}  // namespace balins
