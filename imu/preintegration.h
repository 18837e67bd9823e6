// IMU preintegration between two keyframes i and j (paper eq. (3), [41]).
//
// Quantities, in the body frame b_i at t_i, bias held at the linearization
// values (bg_lin, ba_lin):
//   dR = prod Exp(phi_k)                      (gyro only; phi_k with coning)
//   dv = sum dR_k u_k                         (u_k: velocity increment with rotation + sculling)
//   dp = sum (dv_k dt_k + 1/2 dR_k u_k dt_k)
// The same discrete kernel as the mechanization (imu_increments.h), so the
// two agree to rounding when the world is identity/zero-gravity.
//
// Error state (FF-LINS order) x = [dp, dv, dphi, dbg, dba] with
//   dp_true = dp + d(dp), dv_true = dv + d(dv), dR_true = dR Exp(dphi).
// Per step, with B_g = 1/2 dt [dv_k]x and B_a = -dt (I + 1/2 [dtheta_k]x)
// (the derivatives of u_k = dv_k + 1/2 dtheta_k x dv_k; the 1/12 coning and
// sculling terms are left out of the linearization: their bias derivatives
// cancel to O(|d omega/dt| dt^2) between consecutive intervals):
//   d(dp)' = d(dp) + dt d(dv) + 1/2 dt (-dR [u]x dphi + dR B_g dbg + dR B_a dba)
//   d(dv)' = d(dv)            + (-dR [u]x dphi + dR B_g dbg + dR B_a dba)
//   dphi'  = Exp(phi_k)^T dphi - Jr(phi_k) dt dbg
//   dbg'   = (1 - dt/tau) dbg,  dba' = (1 - dt/tau) dba          (covariance only)
// Noise per step: angle increment var sigma_g^2 dt, velocity increment var
// sigma_a^2 dt (entering like dbg dt / dba dt; a step across missing samples
// adds (s_g dt)^2 and (s_a dt)^2, ImuSample::bridged_*_std), bias driving var
// 2 sigma_b^2 dt / tau (Gauss-Markov in the covariance). The bias Jacobians
// d(dp, dv, dphi)/d(bg, ba) are propagated with the same F but with the bias
// held constant (the residual models the bias as a random walk).
//
// First-order bias correction (bg = bg_lin + dbg, ba = ba_lin + dba):
//   dp(b) = dp + J_p_bg dbg + J_p_ba dba,  dv(b) similarly,
//   dR(b) = dR Exp(J_phi_bg dbg).
// needsReintegration() says when the estimate has moved more than
// reintegration_sigma bias stds (any axis) from the linearization bias; then
// reintegrate() recomputes everything from the stored samples.
//
// Earth rotation (optional, used by the factor): the residual needs the two
// moments P1 = int_0^T u dR f du = T dv - dp and M = int_0^T (T - u) u dR f du
// (see preintegration_factor.h); M is accumulated here at the linearization bias.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/imu_input.h"
#include "imu/imu_noise.h"
#include "imu/imu_types.h"

namespace balins {

using Matrix15d = Eigen::Matrix<double, 15, 15>;

struct PreintegrationOptions {
  ImuNoise noise = toSi(ImuNoiseDatasheet{});  // SI noise (default: the Robot/ADIS16465 preset)
  double reintegration_sigma = 6.0;            // re-integrate when the bias moves more than this many stds
  ImuStreamOptions stream;                     // gap / order checks on the samples
};

// Index of each error-state block in the 15-vector / 15x15 covariance.
struct PreintegrationIndex {
  static constexpr int kP = 0, kV = 3, kPhi = 6, kBg = 9, kBa = 12;
};

// The measurement: plain data, copyable into a factor.
struct PreintegratedImu {
  double t_i = 0.0, t_j = 0.0;  // s
  double dt = 0.0;              // t_j - t_i
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Vector3d dv = Eigen::Vector3d::Zero();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  Matrix15d covariance = Matrix15d::Zero();  // of [dp, dv, dphi, dbg, dba] (error state above)
  Eigen::Matrix3d J_p_bg = Eigen::Matrix3d::Zero(), J_p_ba = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_v_bg = Eigen::Matrix3d::Zero(), J_v_ba = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_phi_bg = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bg_lin = Eigen::Vector3d::Zero(), ba_lin = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_M = Eigen::Vector3d::Zero();  // int (T - u) u dR f du, at the linearization bias

  // First-order bias-corrected deltas.
  Eigen::Vector3d correctedDp(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const;
  Eigen::Vector3d correctedDv(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const;
  Eigen::Quaterniond correctedDq(const Eigen::Vector3d& bg) const;
};

class Preintegrator {
 public:
  // Starts at first.t with the bias linearization point (bg, ba).
  Preintegrator(const PreintegrationOptions& options, const Eigen::Vector3d& bg_lin, const Eigen::Vector3d& ba_lin,
                const ImuSample& first);

  // Integrates from the last sample to `sample`. Throws ImuDataError
  // (NaN, duplicate, unordered, gap > stream.max_gap); then unchanged.
  void addSample(const ImuSample& sample);

  const PreintegratedImu& result() const { return result_; }
  const std::vector<ImuSample>& samples() const { return samples_; }
  const PreintegrationOptions& options() const { return options_; }

  // |bg - bg_lin| > reintegration_sigma * gyro_bias_std or the same for ba, on any axis.
  bool needsReintegration(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const;
  // Recomputes from the stored samples with the new linearization bias.
  void reintegrate(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba);

 private:
  void integrateStep(const ImuSample& a, const ImuSample& b);

  PreintegrationOptions options_;
  ImuStreamChecker checker_;
  std::vector<ImuSample> samples_;
  PreintegratedImu result_;
  Eigen::Vector3d prev_dtheta_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_dvel_ = Eigen::Vector3d::Zero();
  bool has_prev_ = false;
  Eigen::Vector3d moment_P1_ = Eigen::Vector3d::Zero();  // int u dR f du   (u = time since t_i)
  Eigen::Vector3d moment_P2_ = Eigen::Vector3d::Zero();  // int u^2 dR f du
  Eigen::Matrix<double, 15, 6> bias_jacobian_;            // d(error state)/d(bg, ba) at t_i
};

}  // namespace balins
