// Static initialization from a still period (paper III, FF-LINS defaults):
// gyroscope bias = mean gyro, roll and pitch from the mean specific force,
// yaw zero, velocity zero, position zero; and (balins) the accelerometer
// bias along gravity, |mean f| - g along mean f: of the accelerometer bias
// only that component shows while still (the horizontal ones are
// indistinguishable from tilt and start at 0). It also absorbs an error of
// the configured g, which is what the estimator's gravity model then needs.
//
// Stillness is decided per window of `window` seconds (FF-LINS: 1 s):
//  - every gyro axis std < gyro_std_max (0.01 rad/s) and the accel std
//    perpendicular to the mean specific force < accel_std_max (0.1 m/s^2;
//    FF-LINS uses accel x, y, which assumes a level z axis: balins takes the
//    two axes perpendicular to gravity, so any IMU axes work);
//  - |mean gyro| < gyro_mean_max (a constant turn without vibration looks
//    still by variance alone, and its rate would become the "bias": the
//    baseline's failure on vibration-free simulated data);
//  - ||mean f| - g| < accel_norm_tolerance (no sustained acceleration);
//  - consecutive still windows agree: |mean gyro change| < gyro_mean_change_max
//    and |mean f change| < accel_mean_change_max (a slow start drifts).
// Before the first norm test, |mean f| of a quiet window is checked against
// the declared unit (checkAccelUnit): data in g declared as m/s^2 (or the
// reverse) is an error that says which unit the data looks like.
//
// Initialization completes (wait_for_motion, FF-LINS) at the first moving
// window after at least min_still_duration of consecutive still windows; the
// last still window is then excluded from the estimate when the rest of the
// run still covers min_still_duration (the onset of a slow start contaminates
// it). Without
// wait_for_motion it completes as soon as min_still_duration is still.
// A still run that ends before min_still_duration is reported in status()
// and the initializer waits for another; after max_wait seconds without
// success it throws ImuInitError saying what it saw (started in motion,
// still period too short, ...).
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imu/imu_input.h"
#include "imu/imu_types.h"
#include "imu/nav_state.h"

namespace balins {

class ImuInitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StaticInitOptions {
  double window = 1.0;                  // s, stillness is decided per window
  double min_still_duration = 1.0;      // s of consecutive still windows needed
  double gyro_std_max = 0.01;           // rad/s, per gyro axis
  double accel_std_max = 0.1;           // m/s^2, per axis perpendicular to the mean specific force
  double gyro_mean_max = 0.035;         // rad/s (2 deg/s = FF-LINS's gyro bias bound)
  double accel_norm_tolerance = 0.3;    // m/s^2, allowed ||mean f| - g|
  double gyro_mean_change_max = 0.002;  // rad/s between consecutive still windows
  double accel_mean_change_max = 0.05;  // m/s^2 between consecutive still windows
  bool accel_bias_along_gravity = true; // estimate the bias component along gravity (else ba = 0, FF-LINS)
  bool wait_for_motion = true;          // complete at the first moving window (FF-LINS)
  double max_wait = std::numeric_limits<double>::infinity();  // s of data before ImuInitError
  double gravity = 9.80665;             // m/s^2 (see gravityMagnitude())
  AccelUnit declared_unit = AccelUnit::kMetersPerSecondSquared;  // for the unit check's message
  Eigen::Vector3d earth_rate_w = Eigen::Vector3d::Zero();       // if non-zero, R^T omega_ie is removed from the bias
  ImuStreamOptions stream;              // gap / order checks
};

struct StaticInitResult {
  NavState state;                    // at t = still_end: p = 0, v = 0, yaw 0, bg, ba along gravity
  ImuSample sample_at_state;         // the sample at state.t (to start InsMechanization)
  std::vector<ImuSample> samples_after;  // the samples after state.t already received
  double still_begin = 0.0;          // s, the still period used for the estimate
  double still_end = 0.0;
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();  // m/s^2, in b
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();    // rad/s, per axis over the period
};

enum class StaticInitStatus {
  kCollecting,     // not enough data yet / no still run yet
  kStill,          // a long enough still run; waiting for motion
  kInitialized,    // result() is available
};

class StaticInitializer {
 public:
  explicit StaticInitializer(StaticInitOptions options = {});

  // Feeds one SI sample. Throws ImuDataError (bad sample, wrong unit) or
  // ImuInitError (max_wait exceeded). Returns the status after this sample.
  StaticInitStatus addSample(const ImuSample& sample);

  StaticInitStatus status() const { return status_; }
  // Human-readable state: "collecting", "still for 2.0 s since t=...",
  // "still period t=[..] 0.6 s shorter than 1.0 s; waiting", "data starts in motion ...".
  const std::string& message() const { return message_; }
  // Throws std::logic_error unless status() == kInitialized.
  const StaticInitResult& result() const;

 private:
  struct WindowStats;
  void closeWindow();
  void finish(std::size_t end_sample);

  StaticInitOptions options_;
  ImuStreamChecker checker_;
  std::vector<ImuSample> samples_;       // since the start of the current still run (or the current window)
  std::size_t window_begin_ = 0;         // index into samples_ of the open window
  std::vector<std::size_t> still_windows_;  // start indices of the still windows of the current run
  Eigen::Vector3d prev_gyro_mean_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_accel_mean_ = Eigen::Vector3d::Zero();
  double first_time_ = 0.0;
  bool seen_any_ = false;
  bool saw_motion_first_ = false;
  StaticInitStatus status_ = StaticInitStatus::kCollecting;
  std::string message_ = "collecting";
  StaticInitResult result_;
};

// Roll and pitch (yaw zero) of R_w_b from a specific force measured at rest,
// f_b = R_w_b^T (0, 0, g): R_w_b = Ry(pitch) Rx(roll) with
// roll = atan2(f_y, f_z), pitch = atan2(-f_x, sqrt(f_y^2 + f_z^2)).
Eigen::Quaterniond attitudeFromGravity(const Eigen::Vector3d& f_b);

}  // namespace balins
