#include "core/sliding_window.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "core/calibration_observability.h"
#include "core/calibration_random_walk.h"
#include "core/prior_factors.h"
#include "imu/gravity.h"
#include "lidar/pose_provider.h"
#include "solver/manifold.h"
#include "solver/marginalization.h"

namespace balins {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

Eigen::Isometry3d poseOf(const ParameterBlock& block) {
  return makeIsometry(Eigen::Quaterniond(poseRotation(block.values())), Eigen::Vector3d(posePosition(block.values())));
}

}  // namespace

Eigen::Isometry3d WindowKeyframe::T_w_b() const { return poseOf(*pose); }

NavState WindowKeyframe::state() const { return fromBlocks(t, pose->values(), speedbias->values()); }

SlidingWindow::SlidingWindow(const EstimatorOptions& options)
    : options_(options),
      noise_(toSi(options.imu_noise)),
      gravity_w_(gravityInWorld(options.gravity)),
      earth_rate_w_(earthRateInWorld(options.earth_rotation)),
      huber_(std::make_shared<HuberLoss>(options.optimization.huber_delta)) {
  const CalibrationOptions& c = options_.calibration;
  extrinsic_ = ParameterBlock::pose(c.p_b_r, c.q_b_r.normalized(), "extrinsic");
  time_delay_ = ParameterBlock::scalar(c.time_delay, "time_delay");
  problem_.addParameterBlock(extrinsic_);
  problem_.addParameterBlock(time_delay_);
  extrinsic_->setFixed(true);
  time_delay_->setFixed(true);
  Vector6d stds;
  stds << Eigen::Vector3d::Constant(c.extrinsic_prior_position_std),
      Eigen::Vector3d::Constant(c.extrinsic_prior_rotation_std_deg * kDegToRad);
  extrinsic_prior_id_ =
      problem_.addFactor(std::make_shared<PosePriorFactor>(c.p_b_r, c.q_b_r.normalized(), stds), {extrinsic_.get()});
}

Eigen::Isometry3d SlidingWindow::T_b_r() const { return poseOf(*extrinsic_); }

CalibrationEstimate SlidingWindow::calibration(double t) const {
  CalibrationEstimate c;
  c.t = t;
  c.p_b_r = posePosition(extrinsic_->values());
  c.q_b_r = Eigen::Quaterniond(poseRotation(extrinsic_->values())).normalized();
  c.time_delay = timeDelayValue();
  c.extrinsic_free = extrinsic_allowed_;
  c.time_delay_free = time_delay_allowed_;
  return c;
}

// ---------------------------------------------------------------- keyframes

void SlidingWindow::addKeyframe(WindowKeyframe k, const NavState& s, const std::vector<ImuSample>& imu) {
  double pose[7], speedbias[9];
  toBlocks(s, pose, speedbias);
  k.pose = std::make_shared<ParameterBlock>(pose, poseManifold(), "pose_" + std::to_string(k.id));
  k.speedbias = std::make_shared<ParameterBlock>(speedbias, euclideanManifold(9), "speedbias_" + std::to_string(k.id));
  problem_.addParameterBlock(k.pose);
  problem_.addParameterBlock(k.speedbias);
  if (keyframes_.empty()) {
    addInitialPriors(k, s);
  } else {
    addImuFactor(k, imu);
  }
  addBiasBound(k);
  keyframes_.push_back(std::move(k));
}

// The first keyframe's priors (FF-LINS static initialization).
void SlidingWindow::addInitialPriors(const WindowKeyframe& k, const NavState& s) {
  const PriorOptions& p = options_.priors;
  Vector6d pose_std;
  pose_std << Eigen::Vector3d::Constant(p.position_std), Eigen::Vector3d::Constant(p.attitude_std_deg * kDegToRad);
  problem_.addFactor(std::make_shared<PosePriorFactor>(s.p_w_b, s.q_w_b, pose_std), {k.pose.get()});
  const BiasStds bias = initialBiasStds(options_);
  Eigen::Matrix<double, 9, 1> x0, stds;
  x0 << s.v_w, s.bg, s.ba;
  stds << Eigen::Vector3d::Constant(p.velocity_std), Eigen::Vector3d::Constant(bias.gyro),
      Eigen::Vector3d::Constant(bias.accel);
  problem_.addFactor(std::make_shared<EuclideanPriorFactor>(x0, stds, 0, 9, "speedbias_prior"), {k.speedbias.get()});
}

// The preintegration from the newest keyframe to k, at the newest keyframe's biases.
void SlidingWindow::addImuFactor(WindowKeyframe& k, const std::vector<ImuSample>& imu) {
  if (imu.empty()) throw std::logic_error("SlidingWindow: no IMU samples between two keyframes");
  const WindowKeyframe& prev = keyframes_.back();
  const NavState ps = prev.state();
  PreintegrationOptions po;
  po.noise = noise_;
  po.reintegration_sigma = options_.reintegration_sigma;
  po.stream.max_gap = options_.imu_max_gap;
  k.preintegration = std::make_unique<Preintegrator>(po, ps.bg, ps.ba, imu.front());
  for (std::size_t i = 1; i < imu.size(); ++i) k.preintegration->addSample(imu[i]);
  k.imu_factor = std::make_shared<ImuPreintegrationFactor>(k.preintegration->result(), gravity_w_, earth_rate_w_);
  k.imu_factor_id =
      problem_.addFactor(k.imu_factor, {prev.pose.get(), prev.speedbias.get(), k.pose.get(), k.speedbias.get()});
}

// Soft bounds on the newest keyframe's biases (FF-LINS): moved to each new keyframe.
void SlidingWindow::addBiasBound(const WindowKeyframe& k) {
  if (has_bias_bound_ && problem_.hasFactor(bias_bound_id_)) problem_.removeFactor(bias_bound_id_);
  Eigen::Matrix<double, 6, 1> stds;
  stds << Eigen::Vector3d::Constant(options_.priors.gyro_bias_bound_deg_h * kDegToRad / 3600.0),
      Eigen::Vector3d::Constant(options_.priors.accel_bias_bound_mgal * 1e-5);
  bias_bound_id_ = problem_.addFactor(
      std::make_shared<EuclideanPriorFactor>(Eigen::VectorXd::Zero(6), stds, 3, 9, "bias_bound"), {k.speedbias.get()});
  has_bias_bound_ = true;
}

void SlidingWindow::reintegrateIfNeeded() {
  // FF-LINS re-integrates only before the window is full (afterwards the
  // marginalization prior holds linearizations that must not move).
  if (isOverfull()) return;
  for (std::size_t i = 1; i < keyframes_.size(); ++i) {
    WindowKeyframe& k = keyframes_[i];
    if (!k.preintegration) continue;
    const double* sb = keyframes_[i - 1].speedbias->values();
    const Eigen::Vector3d bg(sb[3], sb[4], sb[5]), ba(sb[6], sb[7], sb[8]);
    if (k.preintegration->needsReintegration(bg, ba)) {
      k.preintegration->reintegrate(bg, ba);
      k.imu_factor->setMeasurement(k.preintegration->result());
    }
  }
}

// ---------------------------------------------------------------- LiDAR factors

void SlidingWindow::setLidarFactors(LidarConstraints constraints) {
  clearLidarFactors();
  planes_ = std::move(constraints.planes);
  for (const auto& plane : planes_) problem_.addParameterBlock(plane);
  for (LidarConstraint& c : constraints.factors) {
    lidar_factor_refs_.push_back({c.plane, c.plane >= 0 && c.newest_block >= 0});
    lidar_factor_ids_.push_back(problem_.addFactor(std::move(c.factor), std::move(c.blocks), huber_));
  }
}

void SlidingWindow::clearLidarFactors() {
  std::vector<FactorId> present;
  for (FactorId id : lidar_factor_ids_) {
    if (problem_.hasFactor(id)) present.push_back(id);
  }
  if (!present.empty()) problem_.removeFactors(present);
  for (const auto& plane : planes_) {
    if (problem_.hasParameterBlock(plane.get())) problem_.removeParameterBlock(plane.get());
  }
  planes_.clear();
  lidar_factor_ids_.clear();
  lidar_factor_refs_.clear();
}

int SlidingWindow::cullLidarFactors(double chi2) {
  const std::size_t before = lidar_factor_ids_.size();
  std::vector<FactorId> keep, drop;
  std::vector<LidarFactorRef> keep_refs;
  std::vector<int> points(planes_.size(), 0);
  std::vector<bool> has_newest(planes_.size(), false);
  for (std::size_t i = 0; i < lidar_factor_ids_.size(); ++i) {
    double r2 = std::numeric_limits<double>::infinity();
    try {
      r2 = problem_.squaredResidualNorm(lidar_factor_ids_[i]);
    } catch (const std::runtime_error&) {
    }
    if (r2 > chi2) {
      drop.push_back(lidar_factor_ids_[i]);
      continue;
    }
    keep.push_back(lidar_factor_ids_[i]);
    keep_refs.push_back(lidar_factor_refs_[i]);
    const LidarFactorRef& ref = lidar_factor_refs_[i];
    if (ref.plane < 0) continue;
    ++points[ref.plane];
    has_newest[ref.plane] = has_newest[ref.plane] || ref.newest;
  }
  if (!drop.empty()) problem_.removeFactors(drop);
  lidar_factor_ids_ = std::move(keep);
  lidar_factor_refs_ = std::move(keep_refs);
  std::vector<bool> remove(planes_.size(), false);
  for (std::size_t p = 0; p < planes_.size(); ++p) {
    remove[p] = !has_newest[p] || points[p] < options_.same_plane.min_points;
  }
  removePlanes(remove);
  return static_cast<int>(before - lidar_factor_ids_.size());
}

// Removes the flagged planes with their factors from the problem and from
// the bookkeeping (the others keep their order and are renumbered).
void SlidingWindow::removePlanes(const std::vector<bool>& remove) {
  if (std::find(remove.begin(), remove.end(), true) == remove.end()) return;
  std::vector<int> new_index(planes_.size(), -1);
  std::vector<std::shared_ptr<ParameterBlock>> kept_planes;
  for (std::size_t p = 0; p < planes_.size(); ++p) {
    if (remove[p]) {
      if (problem_.hasParameterBlock(planes_[p].get())) problem_.removeParameterBlock(planes_[p].get());
    } else {
      new_index[p] = static_cast<int>(kept_planes.size());
      kept_planes.push_back(planes_[p]);
    }
  }
  std::vector<FactorId> ids;
  std::vector<LidarFactorRef> refs;
  for (std::size_t i = 0; i < lidar_factor_ids_.size(); ++i) {
    LidarFactorRef ref = lidar_factor_refs_[i];
    if (ref.plane >= 0 && remove[ref.plane]) continue;  // removed with its plane
    if (ref.plane >= 0) ref.plane = new_index[ref.plane];
    ids.push_back(lidar_factor_ids_[i]);
    refs.push_back(ref);
  }
  planes_ = std::move(kept_planes);
  lidar_factor_ids_ = std::move(ids);
  lidar_factor_refs_ = std::move(refs);
}

// A block that waits (window not full, no LiDAR, t_d below td_min_speed)
// is fixed, or with marginalize_waiting a variable held by
// holdUnobservedCalibration(), so that the marginalization keeps its
// correlation with the states.
void SlidingWindow::updateCalibrationGating() {
  const CalibrationOptions& c = options_.calibration;
  const bool allowed = !c.hold_until_window_full || isOverfull();
  const bool have_lidar = !lidar_factor_ids_.empty();
  extrinsic_allowed_ = c.estimate_extrinsic && allowed && have_lidar;
  const double speed = Eigen::Map<const Eigen::Vector3d>(newest().speedbias->values()).norm();
  time_delay_allowed_ = c.estimate_time_delay && allowed && have_lidar && speed >= c.td_min_speed;
  extrinsic_->setFixed(!(c.marginalize_waiting ? c.estimate_extrinsic : extrinsic_allowed_));
  time_delay_->setFixed(!(c.marginalize_waiting ? c.estimate_time_delay : time_delay_allowed_));
}

// ---------------------------------------------------------------- observability

namespace {

// A non-fixed calibration block, its guess's tangent stds, and whether the
// gating lets this solve estimate it.
struct GatedBlock {
  ParameterBlock* block;
  std::vector<double> stds;
  bool allowed;
};

int stackedSize(const std::vector<GatedBlock>& gated, bool allowed_only) {
  int n = 0;
  for (const GatedBlock& g : gated) {
    if (g.allowed || !allowed_only) n += static_cast<int>(g.stds.size());
  }
  return n;
}

// Rows over the stacked tangent of all gated blocks, in guess sigmas: every
// direction of the waiting blocks, and allowed_rows (over the stacked
// tangent of the allowed blocks) in the allowed blocks' columns.
Eigen::MatrixXd heldRows(const std::vector<GatedBlock>& gated, const Eigen::MatrixXd& allowed_rows) {
  const int waiting = stackedSize(gated, false) - stackedSize(gated, true);
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(waiting + allowed_rows.rows(), stackedSize(gated, false));
  int row = 0, column = 0, allowed_column = 0;
  for (const GatedBlock& g : gated) {
    const int n = static_cast<int>(g.stds.size());
    if (g.allowed) {
      rows.block(waiting, column, allowed_rows.rows(), n) = allowed_rows.middleCols(allowed_column, n);
      allowed_column += n;
    } else {
      for (int k = 0; k < n; ++k) rows(row++, column + k) = 1.0 / g.stds[static_cast<std::size_t>(k)];
    }
    column += n;
  }
  return rows;
}

// r = (rows (x [-] x_now)) / 1e-4: held to 1e-4 guess sigmas (10 um,
// 1e-4 deg, 1 us at the defaults), far below anything the solve could move
// them by.
std::shared_ptr<MarginalizationPrior> holdFactor(const std::vector<GatedBlock>& gated, const Eigen::MatrixXd& rows) {
  constexpr double kHoldWeight = 1e4;
  std::vector<const ParameterBlock*> blocks;
  std::vector<double> x_now;
  for (const GatedBlock& g : gated) {
    blocks.push_back(g.block);
    x_now.insert(x_now.end(), g.block->values(), g.block->values() + g.block->ambientSize());
  }
  return std::make_shared<MarginalizationPrior>(
      blocks, Eigen::Map<const Eigen::VectorXd>(x_now.data(), static_cast<Eigen::Index>(x_now.size())),
      Eigen::MatrixXd(kHoldWeight * rows), Eigen::VectorXd::Zero(rows.rows()), 0.0);
}

}  // namespace

// A block that waits is held in every direction; an allowed one along the
// directions the window's data do not observe. The evidence for the allowed
// blocks has the waiting ones optimized out with the states, so a direction
// that trades off against a t_d still to be estimated is held too.
int SlidingWindow::holdUnobservedCalibration() {
  releaseCalibrationHold();
  const CalibrationOptions& c = options_.calibration;
  std::vector<GatedBlock> gated;
  if (!extrinsic_->isFixed()) {
    std::vector<double> stds(3, c.extrinsic_prior_position_std);
    stds.insert(stds.end(), 3, c.extrinsic_prior_rotation_std_deg * kDegToRad);
    gated.push_back({extrinsic_.get(), stds, extrinsic_allowed_});
  }
  if (!time_delay_->isFixed()) gated.push_back({time_delay_.get(), {c.time_delay_guess_std}, time_delay_allowed_});
  std::vector<const ParameterBlock*> targets;
  std::vector<double> target_stds;
  for (const GatedBlock& g : gated) {
    if (!g.allowed) continue;
    targets.push_back(g.block);
    target_stds.insert(target_stds.end(), g.stds.begin(), g.stds.end());
  }
  const Eigen::MatrixXd rows = heldRows(
      gated, unobservedRows(targets, Eigen::Map<const Eigen::VectorXd>(target_stds.data(),
                                                                        static_cast<Eigen::Index>(target_stds.size()))));
  if (rows.rows() == 0) return 0;
  std::vector<ParameterBlock*> blocks;
  for (const GatedBlock& g : gated) blocks.push_back(g.block);
  calibration_hold_id_ = problem_.addFactor(holdFactor(gated, rows), blocks);
  has_calibration_hold_ = true;
  return static_cast<int>(rows.rows());
}

// Rows (guess sigmas, over the targets' stacked tangent) of the directions
// the window's own LiDAR and preintegration factors do not observe; none
// when the test is off, nothing is targeted or no LiDAR factor exists.
Eigen::MatrixXd SlidingWindow::unobservedRows(const std::vector<const ParameterBlock*>& targets,
                                              const Eigen::VectorXd& stds) const {
  const CalibrationOptions& c = options_.calibration;
  if (targets.empty() || lidar_factor_ids_.empty() || !(c.min_information_ratio > 0.0)) {
    return Eigen::MatrixXd(0, stds.size());
  }
  std::vector<FactorId> measurements = lidar_factor_ids_;
  for (const WindowKeyframe& k : keyframes_) {
    if (k.imu_factor) measurements.push_back(k.imu_factor_id);
  }
  CalibrationEvidence evidence;
  if (!calibrationEvidence(problem_, measurements, targets, &evidence)) return Eigen::MatrixXd(0, stds.size());
  return heldDirectionRows(evidence, stds, {c.min_information_ratio, c.correction_chi2});
}

void SlidingWindow::releaseCalibrationHold() {
  if (has_calibration_hold_ && problem_.hasFactor(calibration_hold_id_)) problem_.removeFactor(calibration_hold_id_);
  has_calibration_hold_ = false;
}

// ---------------------------------------------------------------- snapshots

WindowSnapshot SlidingWindow::snapshot() const {
  WindowSnapshot s;
  for (const WindowKeyframe& k : keyframes_) {
    s.values.emplace_back(k.pose->values(), k.pose->values() + 7);
    s.values.emplace_back(k.speedbias->values(), k.speedbias->values() + 9);
  }
  s.values.emplace_back(extrinsic_->values(), extrinsic_->values() + 7);
  s.values.emplace_back(time_delay_->values(), time_delay_->values() + 1);
  return s;
}

void SlidingWindow::restore(const WindowSnapshot& s) {
  if (s.values.size() != 2 * keyframes_.size() + 2) {
    throw std::logic_error("SlidingWindow::restore: the snapshot was taken of another window");
  }
  std::size_t i = 0;
  for (WindowKeyframe& k : keyframes_) {
    k.pose->setValues(s.values[i++].data());
    k.speedbias->setValues(s.values[i++].data());
  }
  extrinsic_->setValues(s.values[i++].data());
  time_delay_->setValues(s.values[i++].data());
}

bool SlidingWindow::isFinite() const {
  for (const WindowKeyframe& k : keyframes_) {
    if (!k.pose->vector().allFinite() || !k.speedbias->vector().allFinite()) return false;
  }
  return extrinsic_->vector().allFinite() && time_delay_->vector().allFinite();
}

// ---------------------------------------------------------------- marginalization

// The calibration walks between the marginalized keyframe and the next
// one (CalibrationOptions::*_random_walk, core/calibration_random_walk.h).
void SlidingWindow::applyCalibrationRandomWalk(const MarginalizationResult& r, double dt) {
  const CalibrationOptions& c = options_.calibration;
  const double qp = c.extrinsic_random_walk_position * c.extrinsic_random_walk_position * dt;
  const double qr = std::pow(c.extrinsic_random_walk_rotation_deg * kDegToRad, 2) * dt;
  const double qt = c.time_delay_random_walk * c.time_delay_random_walk * dt;
  if (!(dt > 0.0) || (qp <= 0.0 && qr <= 0.0 && qt <= 0.0)) return;
  std::vector<Eigen::VectorXd> q;
  bool any = false;
  for (ParameterBlock* b : r.kept_blocks) {
    if (b == extrinsic_.get() && (qp > 0.0 || qr > 0.0)) {
      Eigen::VectorXd v(6);
      v << Eigen::Vector3d::Constant(qp), Eigen::Vector3d::Constant(qr);
      q.push_back(v);
      any = true;
    } else if (b == time_delay_.get() && qt > 0.0) {
      q.push_back(Eigen::VectorXd::Constant(1, qt));
      any = true;
    } else {
      q.push_back(Eigen::VectorXd());
    }
  }
  if (!any) return;
  std::shared_ptr<MarginalizationPrior> walked = addCalibrationRandomWalk(*r.prior, r.kept_blocks, q);
  problem_.removeFactor(r.prior_id);
  problem_.addFactor(std::move(walked), r.kept_blocks);
}

KeyframeEstimate SlidingWindow::marginalizeOldest() {
  WindowKeyframe& oldest = keyframes_.front();
  // The plane landmarks that see the oldest keyframe go with it (a kept
  // plane would stay in the prior while the window re-associates every
  // keyframe anew). The next solves measure the same planes again through
  // the kept keyframes' points, so with subtract_remeasured_planes only
  // what the oldest keyframe's points add enters the prior: the
  // information of the planes' other points is subtracted (FF-LINS's star
  // of point-to-plane factors has the same property: a factor between the
  // oldest and the newest keyframe is never made again). A thickness
  // factor's cluster cannot be split, and goes into the prior whole.
  std::vector<ParameterBlock*> drop{oldest.pose.get(), oldest.speedbias.get()};
  std::vector<bool> marginalized_planes(planes_.size(), false);
  for (std::size_t i = 0; i < lidar_factor_ids_.size(); ++i) {
    const int p = lidar_factor_refs_[i].plane;
    if (p < 0 || marginalized_planes[p] || !problem_.hasFactor(lidar_factor_ids_[i])) continue;
    if (problem_.factor(lidar_factor_ids_[i]).blocks[0] != oldest.pose.get()) continue;
    marginalized_planes[p] = true;
    drop.push_back(planes_[p].get());
  }
  MarginalizationOptions mo;
  if (options_.optimization.subtract_remeasured_planes) {
    for (std::size_t i = 0; i < lidar_factor_ids_.size(); ++i) {
      const int p = lidar_factor_refs_[i].plane;
      if (p < 0 || !marginalized_planes[p] || !problem_.hasFactor(lidar_factor_ids_[i])) continue;
      if (problem_.factor(lidar_factor_ids_[i]).blocks[0] != oldest.pose.get()) mo.remeasured.push_back(lidar_factor_ids_[i]);
    }
  }
  const MarginalizationResult r = marginalize(problem_, drop, mo);
  removePlanes(marginalized_planes);
  if (r.prior) applyCalibrationRandomWalk(r, keyframes_[1].t - oldest.t);
  if (options_.optimization.first_estimate_jacobians) {
    // basalt: every block the prior touches is differentiated at its first
    // estimate from now on, so the prior and the new factors agree on the
    // null space. A block keeps the point it already has.
    for (ParameterBlock* b : r.kept_blocks) {
      if (!b->hasLinearizationPoint()) b->setLinearizationPoint();
    }
  }
  const NavState s = oldest.state();
  const KeyframeEstimate estimate{oldest.id, s.t, s.p_w_b, s.q_w_b.normalized(), s.v_w, s.bg, s.ba};
  keyframes_.pop_front();
  keyframes_.front().preintegration.reset();
  keyframes_.front().imu_factor.reset();
  std::vector<FactorId> still;
  std::vector<LidarFactorRef> still_refs;
  for (std::size_t i = 0; i < lidar_factor_ids_.size(); ++i) {
    if (!problem_.hasFactor(lidar_factor_ids_[i])) continue;
    still.push_back(lidar_factor_ids_[i]);
    still_refs.push_back(lidar_factor_refs_[i]);
  }
  lidar_factor_ids_ = std::move(still);
  lidar_factor_refs_ = std::move(still_refs);
  return estimate;
}

}  // namespace balins
