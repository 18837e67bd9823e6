// The sliding window of the back end: the keyframes' state blocks, the
// calibration blocks, the least-squares problem over them and its
// bookkeeping (priors, preintegration factors, the LiDAR factors of the
// current solve), marginalization of the oldest keyframe with its
// first-estimate-Jacobian policy, and the calibration gating rules.
//
// The window does not associate or solve (core/window_solver.h does) and
// knows nothing about IMU buffers, INS or deskewing (core/estimator.cpp).
// Internal to core/ (not part of the public API).
//
// Problem layout (the solver's state order is the insertion order):
//   extrinsic [p_b_r, q_b_r], time delay t_d, then per keyframe pose
//   [p_w_b, q_w_b] and speed-bias [v_w, bg, ba].
// Factors: the extrinsic prior about its guess; the first keyframe's pose
// and speed-bias priors (replaced by the marginalization prior once it is
// marginalized); one preintegration factor per consecutive pair; the soft
// bias bound on the newest keyframe; the LiDAR factors of the current solve;
// the marginalization prior.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/estimator_options.h"
#include "core/estimator_types.h"
#include "core/lidar_constraints.h"
#include "imu/imu_noise.h"
#include "imu/imu_types.h"
#include "imu/nav_state.h"
#include "imu/preintegration.h"
#include "imu/preintegration_factor.h"
#include "lidar/keyframe_map.h"
#include "lidar/keyframe_motion.h"
#include "solver/loss.h"
#include "solver/marginalization.h"
#include "solver/parameter_block.h"
#include "solver/problem.h"

namespace balins {

struct WindowKeyframe {
  int id = 0;
  double t = 0.0;  // s, IMU clock (LiDAR frame end + t_d_ref)
  std::shared_ptr<ParameterBlock> pose;       // [p_w_b, q_w_b]
  std::shared_ptr<ParameterBlock> speedbias;  // [v_w, bg, ba]
  KeyframeMotion motion;                      // frozen for the t_d model (lidar/keyframe_motion.h)
  std::unique_ptr<KeyframeMap> map;           // built once the next keyframe arrives
  std::vector<Eigen::Vector3d> query_points;  // in its LiDAR frame
  // Preintegration from the previous keyframe to this one (null for the oldest).
  std::unique_ptr<Preintegrator> preintegration;
  std::shared_ptr<ImuPreintegrationFactor> imu_factor;
  FactorId imu_factor_id = 0;

  Eigen::Isometry3d T_w_b() const;
  NavState state() const;
};

// The values of every block of the window, to undo a rejected solve.
struct WindowSnapshot {
  std::vector<std::vector<double>> values;
};

class SlidingWindow {
 public:
  explicit SlidingWindow(const EstimatorOptions& options);

  // Adds a keyframe at `state` (its t is keyframe.t) after the newest one:
  // its blocks, then the initial pose and speed-bias priors (first keyframe)
  // or the preintegration factor from the newest keyframe over `imu` (the
  // samples covering [newest.t, keyframe.t]); the soft bias bound moves to
  // it. keyframe.pose / speedbias are created here.
  void addKeyframe(WindowKeyframe keyframe, const NavState& state, const std::vector<ImuSample>& imu);

  bool empty() const { return keyframes_.empty(); }
  int size() const { return static_cast<int>(keyframes_.size()); }
  // More keyframes than window_size: the oldest is to be marginalized.
  bool isOverfull() const { return size() > options_.window_size; }
  const std::deque<WindowKeyframe>& keyframes() const { return keyframes_; }
  WindowKeyframe& newest() { return keyframes_.back(); }
  const WindowKeyframe& newest() const { return keyframes_.back(); }

  Problem& problem() { return problem_; }
  ParameterBlock* extrinsic() { return extrinsic_.get(); }
  ParameterBlock* timeDelay() { return time_delay_.get(); }
  Eigen::Isometry3d T_b_r() const;
  double timeDelayValue() const { return time_delay_->values()[0]; }
  void resetTimeDelay() { time_delay_->values()[0] = 0.0; }
  CalibrationEstimate calibration(double t) const;

  // ---- the LiDAR factors of the current solve (and their plane landmarks)
  // Replaces them (robust loss: Huber on the whitened residual).
  void setLidarFactors(LidarConstraints constraints);
  void clearLidarFactors();
  int numLidarFactors() const { return static_cast<int>(lidar_factor_ids_.size()); }
  int numPlaneLandmarks() const { return static_cast<int>(planes_.size()); }
  // Removes every LiDAR factor whose whitened |r|^2 exceeds chi2 (or that
  // cannot be evaluated), and every plane landmark left without its newest
  // keyframe's point or with fewer than same_plane.min_points points (with
  // its factors: the paper's rule for a same-plane measurement). Returns how
  // many factors went.
  int cullLidarFactors(double chi2);

  // Calibration gating (CalibrationOptions): the extrinsic and t_d are
  // estimated in a solve only when estimated at all, the window is full
  // (hold_until_window_full) and LiDAR factors exist; t_d also needs the
  // newest speed >= td_min_speed. A block that waits is fixed, or with
  // marginalize_waiting a variable held by holdUnobservedCalibration().
  void updateCalibrationGating();

  // Holds, for one solve, every direction of a calibration block that waits
  // (updateCalibrationGating()), and the directions of the allowed ones that
  // the window's data do not observe better than the guess is known
  // (CalibrationOptions::min_information_ratio,
  // core/calibration_observability.h): a linear prior of negligible std
  // about the current value along them. Returns how many are held (0 when
  // both are fixed, or all are allowed and observed or the test is off).
  int holdUnobservedCalibration();
  // Removes that hold (before marginalization: it is no evidence).
  void releaseCalibrationHold();

  // Re-integrates the preintegrations whose bias linearization moved by more
  // than reintegration_sigma bias stds, while the window is not yet full.
  void reintegrateIfNeeded();

  WindowSnapshot snapshot() const;
  void restore(const WindowSnapshot& snapshot);
  bool isFinite() const;

  // Marginalizes the oldest keyframe into the prior (with the calibration
  // random walk) and removes it; returns its final state. The kept blocks
  // carry their linearization points only with first-estimate Jacobians.
  KeyframeEstimate marginalizeOldest();

 private:
  void addInitialPriors(const WindowKeyframe& k, const NavState& s);
  void addBiasBound(const WindowKeyframe& k);
  void addImuFactor(WindowKeyframe& k, const std::vector<ImuSample>& imu);
  void applyCalibrationRandomWalk(const MarginalizationResult& r, double dt);

  EstimatorOptions options_;
  ImuNoise noise_;
  Eigen::Vector3d gravity_w_, earth_rate_w_;
  std::deque<WindowKeyframe> keyframes_;
  Problem problem_;
  std::shared_ptr<ParameterBlock> extrinsic_, time_delay_;
  std::shared_ptr<const LossFunction> huber_;
  // The LiDAR factors in insertion order; for plane-landmark factors the
  // index of their plane in planes_ and whether they are the newest point.
  struct LidarFactorRef {
    int plane = -1;
    bool newest = false;
  };
  std::vector<FactorId> lidar_factor_ids_;
  std::vector<LidarFactorRef> lidar_factor_refs_;
  std::vector<std::shared_ptr<ParameterBlock>> planes_;
  void removePlanes(const std::vector<bool>& remove);
  Eigen::MatrixXd unobservedRows(const std::vector<const ParameterBlock*>& targets, const Eigen::VectorXd& stds) const;
  FactorId bias_bound_id_ = 0;
  bool has_bias_bound_ = false;
  FactorId extrinsic_prior_id_ = 0;
  FactorId calibration_hold_id_ = 0;
  bool has_calibration_hold_ = false;
  bool extrinsic_allowed_ = false;   // updateCalibrationGating()
  bool time_delay_allowed_ = false;
};

}  // namespace balins
