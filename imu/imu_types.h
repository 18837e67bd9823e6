// IMU sample as every module sees it after the input boundary: SI units,
// the IMU body frame b (any right-handed axes), the dataset's clock.
#pragma once

#include <Eigen/Core>

namespace balins {

struct ImuSample {
  double t = 0.0;                                // s, IMU clock
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // angular rate of b w.r.t. inertial space, rad/s, in b
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // specific force, m/s^2, in b
  // Non-zero when the step from the previous sample bridges missing samples
  // (core's imu_max_bridged_gap): the std (rad/s, m/s^2) by which the true
  // rates may stray from the line between the two samples. Integrators
  // use the line; the preintegration adds the increments' error, fully
  // correlated over the step: variance (std dt)^2. float: a std needs no
  // more, and the pair keeps the sample at 64 bytes (data sets hold millions).
  float bridged_gyro_std = 0.0f;
  float bridged_accel_std = 0.0f;
};

}  // namespace balins
