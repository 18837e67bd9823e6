// Online LiDAR-IMU calibration: from an extrinsic guess 3 deg and
// 5 cm off and a time delay 10 ms off, the estimates converge within 60 s
// (rotation < 0.2 deg, t_d < 1 ms of the truth) on a suite sequence.
// FF-LINS mode does; BA-LINS mode with plane landmarks does not yet (0.60
// deg, 2.4 ms; docs/measurements.md, "Online calibration"): its case is
// hidden from the default run (it costs 90 s to fail as expected) and runs
// with `test_core_calibration "[open]"`.
//
// The sequence is park_handheld_01 (AVIA + BMI088, handheld walk): the
// handheld sway rotates the sensor about all three axes, which is what makes
// the extrinsic rotation and t_d observable. (On the robot sequences the
// motion is a yaw on flat ground, the rotation about the other axes is not
// excited, and the same 60 s do not suffice.) The bounds are the accuracy
// asked of the online calibration (docs/design.md). The test also checks that the guess really
// started that far off and that t_d was estimated, and it bounds the ATE by
// 0.15 m: a sanity bound, not an accuracy claim (3x the 0.05 m measured on
// this sequence over 90 s), which only a run broken by the calibration
// (metres off) fails.
#include <cmath>

#include <catch2/catch.hpp>

#include "solver/lie.h"
#include "tests/core/dataset_run.h"

namespace balins {
namespace {

double rotationErrorDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return so3Log(Eigen::Matrix3d((a.conjugate() * b).toRotationMatrix())).norm() * 180.0 / M_PI;
}

void checkCalibrationConverges(MeasurementModel model) {
  const std::string dir =
      test::simulateSequence("park_handheld_01", 0.0, std::string(BALINS_TEST_TMP_DIR) + "/park_handheld_01");
  const dataset::Dataset ds = dataset::Dataset::open(dir);
  const dataset::DatasetTruth& truth = ds.truth();
  // The guess: 3 deg about (1, 1, 1)/sqrt(3), 5 cm along (1, -1, 1)/sqrt(3),
  // t_d 10 ms early.
  const Eigen::Quaterniond q_guess = truth.q_b_r * quatExp(Eigen::Vector3d::Ones().normalized() * 3.0 * M_PI / 180.0);
  const Eigen::Vector3d p_guess = truth.p_b_r + Eigen::Vector3d(1, -1, 1).normalized() * 0.05;
  const double td_guess = truth.time_delay - 0.010;
  const double duration = 60.0;
  const test::DatasetRun run = test::runDataset(
      ds,
      [&](EstimatorOptions& o) {
        // configs/sim_run_handheld.yaml: the BMI088 needs these stillness thresholds.
        o.initialization.accel_std_max = 0.5;
        o.initialization.gyro_std_max = 0.02;
        o.calibration.q_b_r = q_guess;
        o.calibration.p_b_r = p_guess;
        o.calibration.time_delay = td_guess;
        // The guess's uncertainty as its user would state it: 3 deg.
        o.calibration.extrinsic_prior_rotation_std_deg = 3.0;
        o.calibration.estimate_extrinsic = true;
        o.calibration.estimate_time_delay = true;
        o.model = model;
      },
      ds.imu().front().t + duration);
  REQUIRE(run.initialized);
  REQUIRE(run.calibration_history.size() > 50);
  const CalibrationEstimate& first = run.calibration_history.front();
  CHECK(rotationErrorDeg(first.q_b_r, truth.q_b_r) == Approx(3.0).margin(1e-6));
  CHECK(std::abs(first.time_delay - truth.time_delay) == Approx(0.010).margin(1e-9));
  bool td_estimated = false;
  for (const CalibrationEstimate& c : run.calibration_history) td_estimated |= c.time_delay_free;
  CHECK(td_estimated);

  const CalibrationEstimate& last = run.calibration_history.back();
  const double rot_err = rotationErrorDeg(last.q_b_r, truth.q_b_r);
  const double td_err_ms = std::abs(last.time_delay - truth.time_delay) * 1e3;
  INFO("at t = " << last.t << " s: extrinsic rotation error " << rot_err << " deg, translation error "
                 << (last.p_b_r - truth.p_b_r).norm() * 100.0 << " cm, t_d error " << td_err_ms << " ms");
  CHECK(last.t > duration - 1.0);
  CHECK(rot_err < 0.2);
  CHECK(td_err_ms < 1.0);

  const eval::EvaluationResult rt = eval::evaluateTrajectory(ds.groundTruth(), run.realtime);
  INFO("real-time ATE " << rt.ate_m.rmse << " m, ARE " << rt.are_deg.rmse << " deg");
  CHECK(test::allFinite(run.realtime));
  CHECK(rt.ate_m.rmse < 0.15);
}

TEST_CASE("online calibration converges within 60 s on park_handheld_01 (FF-LINS mode)",
          "[core][calibration][slow]") {
  checkCalibrationConverges(MeasurementModel::kFfLins);
}

TEST_CASE("online calibration converges within 60 s on park_handheld_01 (BA-LINS mode)",
          "[.][open][core][calibration][slow][!shouldfail]") {
  checkCalibrationConverges(MeasurementModel::kBaLins);
}

}  // namespace
}  // namespace balins
