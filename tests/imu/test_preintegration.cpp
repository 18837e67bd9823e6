// Preintegration: accuracy on an analytic trajectory (same second-order
// kernel and bound as the mechanization, see test_mechanization.cpp), its
// agreement with the mechanization, the bias Jacobians against
// re-integration, the first-order bias correction and the re-integration rule.
#include <catch2/catch.hpp>

#include <cstdio>

#include "imu/mechanization.h"
#include "imu/preintegration.h"
#include "imu_sim.h"
#include "solver/lie.h"

using namespace balins;

namespace {

Preintegrator preintegrate(const std::vector<ImuSample>& samples, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba,
                           const PreintegrationOptions& options = {}) {
  Preintegrator pre(options, bg, ba, samples.front());
  for (std::size_t k = 1; k < samples.size(); ++k) pre.addSample(samples[k]);
  return pre;
}

struct DeltaErrors {
  double rot, vel, pos;
};

}  // namespace

TEST_CASE("preintegration reproduces the relative motion of an analytic trajectory to second order",
          "[imu][preintegration]") {
  const auto tr = test::AnalyticTrajectory::handheld();
  const double t0 = 0.3, T = 1.0;
  test::ImuSimOptions sim;
  const Eigen::Vector3d g = sim.gravity_w;
  const Eigen::Matrix3d Ri = tr.rotation(t0);
  // Truth (paper eq. (3) with the true states and a zero residual).
  const Eigen::Vector3d dp_true =
      Ri.transpose() * (tr.position(t0 + T) - tr.position(t0) - tr.velocity(t0) * T - 0.5 * g * T * T);
  const Eigen::Vector3d dv_true = Ri.transpose() * (tr.velocity(t0 + T) - tr.velocity(t0) - g * T);
  const Eigen::Quaterniond dq_true(Ri.transpose() * tr.rotation(t0 + T));
  // Bound: test_mechanization.cpp's leading-order bound (identical kernel; the
  // b_i frame is inertial for the deltas, R_i fixed), with 10 % for O(h^3).
  const test::DerivativeBounds d = test::derivativeBounds(tr, t0, t0 + T, sim);
  DeltaErrors prev{0, 0, 0};
  for (int level = 0; level < 3; ++level) {
    sim.rate = 200.0 * (1 << level);
    const test::IntegrationErrorBound bound = test::integrationErrorBound(d, T, 1.0 / sim.rate);
    const double b_rot = bound.rot, b_vel = bound.vel, b_pos = bound.pos;
    const auto data = test::simulateImu(tr, t0, t0 + T, sim);
    const Preintegrator pre = preintegrate(data.samples, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const PreintegratedImu& m = pre.result();
    REQUIRE(m.dt == Approx(T).epsilon(1e-12));
    const DeltaErrors e{so3Log(Eigen::Quaterniond(dq_true.conjugate() * m.dq)).norm(), (m.dv - dv_true).norm(),
                        (m.dp - dp_true).norm()};
    std::printf("preintegration %5.0f Hz: dphi %.3e rad (bound %.3e), dv %.3e m/s (bound %.3e), dp %.3e m (bound %.3e)\n",
                sim.rate, e.rot, b_rot, e.vel, b_vel, e.pos, b_pos);
    CHECK(e.rot <= b_rot);
    CHECK(e.vel <= b_vel);
    CHECK(e.pos <= b_pos);
    if (level > 0) {
      std::printf("  ratio at doubled rate: dphi %.3f dv %.3f dp %.3f (second order: 4)\n", prev.rot / e.rot,
                  prev.vel / e.vel, prev.pos / e.pos);
      CHECK(prev.rot / e.rot == Approx(4.0).epsilon(0.1));
      CHECK(prev.vel / e.vel == Approx(4.0).epsilon(0.1));
      CHECK(prev.pos / e.pos == Approx(4.0).epsilon(0.1));
    }
    prev = e;
  }
}

TEST_CASE("preintegration composed with a state equals the mechanization", "[imu][preintegration]") {
  // Same kernel, so without earth rotation R_i dp + p_i + v_i T + g T^2/2
  // equals the mechanized position up to rounding (~1e-12 over 200 steps).
  const auto tr = test::AnalyticTrajectory::handheld();
  test::ImuSimOptions sim;
  sim.bg0 = Eigen::Vector3d(0.003, -0.002, 0.001);
  sim.ba0 = Eigen::Vector3d(0.05, -0.03, 0.02);
  const auto data = test::simulateImu(tr, 0.0, 1.0, sim);
  NavState s0;
  s0.p_w_b = tr.position(0.0);
  s0.q_w_b = tr.quaternion(0.0);
  s0.v_w = tr.velocity(0.0);
  s0.bg = sim.bg0;
  s0.ba = sim.ba0;
  InsOptions options;
  options.gravity_w = sim.gravity_w;
  InsMechanization ins(options, s0, data.samples.front());
  for (std::size_t k = 1; k < data.samples.size(); ++k) ins.addSample(data.samples[k]);
  const PreintegratedImu m = preintegrate(data.samples, sim.bg0, sim.ba0).result();
  const Eigen::Matrix3d Ri = s0.q_w_b.toRotationMatrix();
  const double T = m.dt;
  const Eigen::Vector3d g = sim.gravity_w;
  CHECK((s0.p_w_b + s0.v_w * T + 0.5 * g * T * T + Ri * m.dp - ins.state().p_w_b).norm() < 1e-11);
  CHECK((s0.v_w + g * T + Ri * m.dv - ins.state().v_w).norm() < 1e-11);
  CHECK(so3Log(Eigen::Quaterniond((s0.q_w_b * m.dq).conjugate() * ins.state().q_w_b)).norm() < 1e-12);
}

TEST_CASE("bias Jacobians match re-integration and the first-order correction is second-order accurate",
          "[imu][preintegration]") {
  const auto tr = test::AnalyticTrajectory::handheld();
  test::ImuSimOptions sim;
  sim.bg0 = Eigen::Vector3d(0.01, -0.02, 0.005);
  sim.ba0 = Eigen::Vector3d(0.1, 0.2, -0.1);
  const auto data = test::simulateImu(tr, 0.2, 0.7, sim);
  const Eigen::Vector3d bg = sim.bg0, ba = sim.ba0;
  const PreintegratedImu m = preintegrate(data.samples, bg, ba).result();

  // Central differences of re-integrated deltas, step d: truncation ~ d^2
  // |third derivative| (~1e-6 relative for d = 1e-3 rad/s and 1e-2 m/s^2 over
  // 0.5 s). The propagated Jacobians leave out the bias derivative of the
  // 1/12 two-sample terms, which cancels between consecutive intervals up to
  // ~h^2 |omega'| / 12 ~ 1e-5 relative. Tolerance 1e-4 relative.
  const double d_g = 1e-3, d_a = 1e-2;
  Eigen::Matrix<double, 9, 6> J_num, J_an;
  J_an << m.J_p_bg, m.J_p_ba, m.J_v_bg, m.J_v_ba, m.J_phi_bg, Eigen::Matrix3d::Zero();
  for (int c = 0; c < 6; ++c) {
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    step(c) = c < 3 ? d_g : d_a;
    const PreintegratedImu plus = preintegrate(data.samples, bg + step.head<3>(), ba + step.tail<3>()).result();
    const PreintegratedImu minus = preintegrate(data.samples, bg - step.head<3>(), ba - step.tail<3>()).result();
    J_num.block<3, 1>(0, c) = (plus.dp - minus.dp) / (2 * step(c));
    J_num.block<3, 1>(3, c) = (plus.dv - minus.dv) / (2 * step(c));
    // dR(b) = dR Exp(J dphi): the rotation column is Log(dR^T dR(b)).
    J_num.block<3, 1>(6, c) = (so3Log(Eigen::Quaterniond(m.dq.conjugate() * plus.dq)) -
                               so3Log(Eigen::Quaterniond(m.dq.conjugate() * minus.dq))) / (2 * step(c));
  }
  const double rel = (J_an - J_num).norm() / J_num.norm();
  std::printf("bias Jacobians vs re-integration: relative error %.3e\n", rel);
  CHECK(rel < 1e-4);
  // A wrong sign in any 3x3 term is far outside that tolerance.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 2; ++c) {
      if (J_an.block<3, 3>(3 * r, 3 * c).norm() == 0.0) continue;
      Eigen::Matrix<double, 9, 6> wrong = J_an;
      wrong.block<3, 3>(3 * r, 3 * c) *= -1.0;
      CHECK((wrong - J_num).norm() / J_num.norm() > 1e-2);
    }

  // First-order correction: error vs re-integration is O(|db|^2), so halving
  // the bias change divides it by ~4.
  double prev_err = 0.0;
  for (int level = 0; level < 3; ++level) {
    const double s = std::pow(0.5, level);
    const Eigen::Vector3d dbg = s * Eigen::Vector3d(0.02, -0.01, 0.015), dba = s * Eigen::Vector3d(0.2, 0.1, -0.3);
    const PreintegratedImu re = preintegrate(data.samples, bg + dbg, ba + dba).result();
    const double err = (m.correctedDp(bg + dbg, ba + dba) - re.dp).norm() +
                       (m.correctedDv(bg + dbg, ba + dba) - re.dv).norm() +
                       so3Log(Eigen::Quaterniond(m.correctedDq(bg + dbg).conjugate() * re.dq)).norm();
    const double zeroth = (m.dp - re.dp).norm() + (m.dv - re.dv).norm();
    std::printf("bias correction |db| x %.2f: corrected error %.3e (uncorrected %.3e)\n", s, err, zeroth);
    CHECK(err < 0.05 * zeroth);
    if (level > 0) CHECK(prev_err / err == Approx(4.0).epsilon(0.15));
    prev_err = err;
  }
}

TEST_CASE("re-integration when the bias moves more than N sigma", "[imu][preintegration]") {
  const auto tr = test::AnalyticTrajectory::handheld();
  test::ImuSimOptions sim;
  const auto data = test::simulateImu(tr, 0.0, 0.5, sim);
  PreintegrationOptions options;
  options.noise = toSi(robotAdis16465Noise());
  options.reintegration_sigma = 6.0;
  Preintegrator pre = preintegrate(data.samples, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), options);
  const double sg = options.noise.gyro_bias_std, sa = options.noise.accel_bias_std;
  CHECK_FALSE(pre.needsReintegration(Eigen::Vector3d(5.9 * sg, 0, 0), Eigen::Vector3d(0, -5.9 * sa, 0)));
  CHECK(pre.needsReintegration(Eigen::Vector3d(0, 0, -6.1 * sg), Eigen::Vector3d::Zero()));
  CHECK(pre.needsReintegration(Eigen::Vector3d::Zero(), Eigen::Vector3d(6.1 * sa, 0, 0)));
  // Re-integration equals a fresh preintegration at the new bias.
  const Eigen::Vector3d bg(0.01, 0.0, -0.01), ba(0.1, -0.1, 0.0);
  pre.reintegrate(bg, ba);
  const PreintegratedImu fresh = preintegrate(data.samples, bg, ba, options).result();
  CHECK((pre.result().dp - fresh.dp).norm() == 0.0);
  CHECK((pre.result().covariance - fresh.covariance).norm() == 0.0);
  CHECK(pre.result().bg_lin == bg);
  CHECK_FALSE(pre.needsReintegration(bg, ba));
}

TEST_CASE("preintegration rejects bad samples with the offending times", "[imu][preintegration][bad_input]") {
  ImuSample a;
  a.t = 10.0;
  a.accel = Eigen::Vector3d(0, 0, 9.8);
  Preintegrator pre(PreintegrationOptions{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), a);
  ImuSample b = a;
  b.t = 10.2;  // gap 0.2 s > max_gap 0.05 s
  CHECK_THROWS_WITH(pre.addSample(b), Catch::Contains("gap") && Catch::Contains("10.000000") &&
                                          Catch::Contains("10.200000"));
  b.t = 9.99;
  CHECK_THROWS_WITH(pre.addSample(b), Catch::Contains("out of order"));
  CHECK(pre.samples().size() == 1);  // nothing was integrated
}

TEST_CASE("preintegration: a bridged step adds (s dt)^2 to its angle and velocity increments' variances",
          "[imu][preintegration]") {
  // One 0.3 s step without rotation: dphi and dv take the increments' noise
  // through identity blocks (Jr(0) = I, R = I), so the covariance grows by
  // exactly the bridged terms (dv: and the angle term through [dvel]x), and
  // the mean is unchanged.
  PreintegrationOptions o;
  o.stream.max_gap = 0.5;
  ImuSample a, b;
  b.t = 0.3;
  a.accel = b.accel = Eigen::Vector3d(0.5, 0.0, 9.8);
  const Preintegrator plain = preintegrate({a, b}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), o);
  b.bridged_gyro_std = 0.015625f;  // rad/s (2^-6 and 0.375: exact in float)
  b.bridged_accel_std = 0.375f;    // m/s^2
  const Preintegrator bridged = preintegrate({a, b}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), o);
  using Idx = PreintegrationIndex;
  const Matrix15d d = bridged.result().covariance - plain.result().covariance;
  const double angle = 0.015625 * 0.3, vel = 0.375 * 0.3;
  CHECK((d.block<3, 3>(Idx::kPhi, Idx::kPhi) - angle * angle * Eigen::Matrix3d::Identity()).norm() < 1e-15);
  // dv also takes the angle noise through -1/2 [dvel]x (the header's Gv_theta).
  const Eigen::Matrix3d Gv_theta = -0.5 * skew(a.accel * 0.3);
  const Eigen::Matrix3d expected_vv = vel * vel * Eigen::Matrix3d::Identity() + angle * angle * Gv_theta * Gv_theta.transpose();
  CHECK((d.block<3, 3>(Idx::kV, Idx::kV) - expected_vv).norm() < 1e-12);
  CHECK((bridged.result().dv - plain.result().dv).norm() == 0.0);
  // The part of a bridged step up to an interpolated time is bridged too.
  CHECK(interpolateSample(a, b, 0.1).bridged_accel_std == 0.375f);
  CHECK(interpolateSample(b, a, 0.3).bridged_accel_std == 0.0);
}
