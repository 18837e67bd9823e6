#include "imu/preintegration.h"

#include <stdexcept>

#include "imu/imu_increments.h"
#include "solver/lie.h"

namespace balins {

using imu_internal::coningSculling;
using imu_internal::Increment;
using imu_internal::trapezoidIncrement;
using Idx = PreintegrationIndex;

Eigen::Vector3d PreintegratedImu::correctedDp(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
  return dp + J_p_bg * (bg - bg_lin) + J_p_ba * (ba - ba_lin);
}

Eigen::Vector3d PreintegratedImu::correctedDv(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
  return dv + J_v_bg * (bg - bg_lin) + J_v_ba * (ba - ba_lin);
}

Eigen::Quaterniond PreintegratedImu::correctedDq(const Eigen::Vector3d& bg) const {
  return (dq * quatExp(J_phi_bg * (bg - bg_lin))).normalized();
}

Preintegrator::Preintegrator(const PreintegrationOptions& options, const Eigen::Vector3d& bg_lin,
                             const Eigen::Vector3d& ba_lin, const ImuSample& first)
    : options_(options), checker_(options.stream) {
  if (!(options.noise.correlation_time > 0.0)) {
    throw std::invalid_argument("PreintegrationOptions: noise.correlation_time must be > 0");
  }
  checker_.check(first);
  samples_.push_back(first);
  reintegrate(bg_lin, ba_lin);
}

void Preintegrator::reintegrate(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  result_ = PreintegratedImu();
  result_.t_i = result_.t_j = samples_.front().t;
  result_.bg_lin = bg;
  result_.ba_lin = ba;
  bias_jacobian_.setZero();
  bias_jacobian_.block<3, 3>(Idx::kBg, 0).setIdentity();
  bias_jacobian_.block<3, 3>(Idx::kBa, 3).setIdentity();
  moment_P1_.setZero();
  moment_P2_.setZero();
  has_prev_ = false;
  for (std::size_t k = 1; k < samples_.size(); ++k) integrateStep(samples_[k - 1], samples_[k]);
}

void Preintegrator::addSample(const ImuSample& sample) {
  checker_.check(sample);
  samples_.push_back(sample);
  integrateStep(samples_[samples_.size() - 2], sample);
}

bool Preintegrator::needsReintegration(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
  const double n = options_.reintegration_sigma;
  return (bg - result_.bg_lin).cwiseAbs().maxCoeff() > n * options_.noise.gyro_bias_std ||
         (ba - result_.ba_lin).cwiseAbs().maxCoeff() > n * options_.noise.accel_bias_std;
}

// One interval: error-state propagation (see the header for F and the noise),
// then the nominal update with the shared kernel (imu_increments.h).
void Preintegrator::integrateStep(const ImuSample& a, const ImuSample& b) {
  PreintegratedImu& m = result_;
  Increment prev;
  prev.dtheta = prev_dtheta_;
  prev.dvel = prev_dvel_;
  const Increment inc = trapezoidIncrement(a, b, m.bg_lin, m.ba_lin);
  const auto c = coningSculling(inc, has_prev_ ? &prev : nullptr);
  const double dt = inc.dt;
  const Eigen::Matrix3d R = m.dq.toRotationMatrix();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();

  // d u / d bg and d u / d ba of u ~= dvel + 1/2 dtheta x dvel.
  const Eigen::Matrix3d B_g = 0.5 * dt * skew(inc.dvel);
  const Eigen::Matrix3d B_a = -dt * (I + 0.5 * skew(inc.dtheta));
  const Eigen::Matrix3d R_u = -R * skew(c.u);

  Matrix15d F = Matrix15d::Identity();
  F.block<3, 3>(Idx::kP, Idx::kV) = dt * I;
  F.block<3, 3>(Idx::kP, Idx::kPhi) = 0.5 * dt * R_u;
  F.block<3, 3>(Idx::kP, Idx::kBg) = 0.5 * dt * R * B_g;
  F.block<3, 3>(Idx::kP, Idx::kBa) = 0.5 * dt * R * B_a;
  F.block<3, 3>(Idx::kV, Idx::kPhi) = R_u;
  F.block<3, 3>(Idx::kV, Idx::kBg) = R * B_g;
  F.block<3, 3>(Idx::kV, Idx::kBa) = R * B_a;
  F.block<3, 3>(Idx::kPhi, Idx::kPhi) = quatExp(c.phi).toRotationMatrix().transpose();
  const Eigen::Matrix3d Jr = rightJacobian(c.phi);
  F.block<3, 3>(Idx::kPhi, Idx::kBg) = -dt * Jr;

  // Bias Jacobians: bias constant over the interval (random walk in the residual).
  bias_jacobian_ = F * bias_jacobian_;

  // Covariance: Gauss-Markov biases, db' = (1 - dt/tau) db + w.
  const ImuNoise& n = options_.noise;
  const double decay = 1.0 - dt / n.correlation_time;
  Matrix15d Fc = F;
  Fc.block<3, 3>(Idx::kBg, Idx::kBg) = decay * I;
  Fc.block<3, 3>(Idx::kBa, Idx::kBa) = decay * I;
  // Noise inputs [n_theta, n_vel, w_g, w_a] (the first two enter like -dt dbg, -dt dba).
  Eigen::Matrix<double, 15, 12> G = Eigen::Matrix<double, 15, 12>::Zero();
  const Eigen::Matrix3d Gv_theta = -0.5 * R * skew(inc.dvel);
  const Eigen::Matrix3d Gv_vel = R * (I + 0.5 * skew(inc.dtheta));
  G.block<3, 3>(Idx::kP, 0) = 0.5 * dt * Gv_theta;
  G.block<3, 3>(Idx::kP, 3) = 0.5 * dt * Gv_vel;
  G.block<3, 3>(Idx::kV, 0) = Gv_theta;
  G.block<3, 3>(Idx::kV, 3) = Gv_vel;
  G.block<3, 3>(Idx::kPhi, 0) = Jr;
  G.block<3, 3>(Idx::kBg, 6) = I;
  G.block<3, 3>(Idx::kBa, 9) = I;
  // A bridged step (missing samples) adds the error of the line between a
  // and b, fully correlated over the step (ImuSample::bridged_*_std).
  const double bridged_angle = b.bridged_gyro_std * dt, bridged_vel = b.bridged_accel_std * dt;
  Eigen::Matrix<double, 12, 1> q;
  q << Eigen::Vector3d::Constant(n.gyro_noise_density * n.gyro_noise_density * dt + bridged_angle * bridged_angle),
      Eigen::Vector3d::Constant(n.accel_noise_density * n.accel_noise_density * dt + bridged_vel * bridged_vel),
      Eigen::Vector3d::Constant(2.0 * n.gyro_bias_std * n.gyro_bias_std / n.correlation_time * dt),
      Eigen::Vector3d::Constant(2.0 * n.accel_bias_std * n.accel_bias_std / n.correlation_time * dt);
  m.covariance = Fc * m.covariance * Fc.transpose() + G * q.asDiagonal() * G.transpose();
  m.covariance = 0.5 * (m.covariance + m.covariance.transpose());

  // Nominal update; moments for the earth-rotation terms at the interval midpoint.
  const Eigen::Vector3d dv_step = R * c.u;
  const double u_mid = a.t - m.t_i + 0.5 * dt;
  moment_P1_ += u_mid * dv_step;
  moment_P2_ += u_mid * u_mid * dv_step;
  m.dp += m.dv * dt + 0.5 * dt * dv_step;
  m.dv += dv_step;
  m.dq = (m.dq * quatExp(c.phi)).normalized();
  m.t_j = b.t;
  m.dt = m.t_j - m.t_i;
  m.moment_M = m.dt * moment_P1_ - moment_P2_;

  m.J_p_bg = bias_jacobian_.block<3, 3>(Idx::kP, 0);
  m.J_p_ba = bias_jacobian_.block<3, 3>(Idx::kP, 3);
  m.J_v_bg = bias_jacobian_.block<3, 3>(Idx::kV, 0);
  m.J_v_ba = bias_jacobian_.block<3, 3>(Idx::kV, 3);
  m.J_phi_bg = bias_jacobian_.block<3, 3>(Idx::kPhi, 0);

  prev_dtheta_ = inc.dtheta;
  prev_dvel_ = inc.dvel;
  has_prev_ = true;
}

}  // namespace balins
