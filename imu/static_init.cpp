#include "imu/static_init.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

#include "imu/gravity.h"

namespace balins {
namespace {

std::string fmt(double v, const char* f = "%.3f") {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

}  // namespace

struct StaticInitializer::WindowStats {
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mean = Eigen::Vector3d::Zero();
  double accel_perp_std = 0.0;  // largest std perpendicular to the mean specific force
};

Eigen::Quaterniond attitudeFromGravity(const Eigen::Vector3d& f) {
  const double roll = std::atan2(f.y(), f.z());
  const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  return Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

StaticInitializer::StaticInitializer(StaticInitOptions options) : options_(options), checker_(options.stream) {
  if (!(options_.window > 0.0) || !(options_.min_still_duration >= 0.0)) {
    throw std::invalid_argument("StaticInitOptions: window must be > 0 and min_still_duration >= 0");
  }
}

const StaticInitResult& StaticInitializer::result() const {
  if (status_ != StaticInitStatus::kInitialized) {
    throw std::logic_error("StaticInitializer::result() before initialization (" + message_ + ")");
  }
  return result_;
}

StaticInitStatus StaticInitializer::addSample(const ImuSample& sample) {
  if (status_ == StaticInitStatus::kInitialized) {
    checker_.check(sample);
    result_.samples_after.push_back(sample);
    return status_;
  }
  checker_.check(sample);
  if (!seen_any_) {
    first_time_ = sample.t;
    seen_any_ = true;
  }
  samples_.push_back(sample);
  if (sample.t - samples_[window_begin_].t >= options_.window - 1e-9) closeWindow();
  if (status_ != StaticInitStatus::kInitialized && sample.t - first_time_ > options_.max_wait) {
    throw ImuInitError("IMU static initialization failed after " + fmt(sample.t - first_time_, "%.1f") +
                       " s of data (max_wait " + fmt(options_.max_wait, "%.1f") + " s): " + message_);
  }
  return status_;
}

// Decides whether the window samples_[window_begin_ ..] is still (see the
// header for the tests) and advances the still-run bookkeeping.
void StaticInitializer::closeWindow() {
  const std::size_t begin = window_begin_, end = samples_.size();
  const double n = static_cast<double>(end - begin);
  WindowStats st;
  for (std::size_t k = begin; k < end; ++k) {
    st.gyro_mean += samples_[k].gyro;
    st.accel_mean += samples_[k].accel;
  }
  st.gyro_mean /= n;
  st.accel_mean /= n;
  Eigen::Matrix3d accel_cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = begin; k < end; ++k) {
    st.gyro_std += (samples_[k].gyro - st.gyro_mean).cwiseAbs2();
    const Eigen::Vector3d da = samples_[k].accel - st.accel_mean;
    accel_cov += da * da.transpose();
  }
  st.gyro_std = (st.gyro_std / std::max(n - 1.0, 1.0)).cwiseSqrt();
  accel_cov /= std::max(n - 1.0, 1.0);
  // Two unit axes perpendicular to the mean specific force (gravity).
  const Eigen::Vector3d up = st.accel_mean.normalized();
  const Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  st.accel_perp_std = std::sqrt(std::max(e1.dot(accel_cov * e1), e2.dot(accel_cov * e2)));

  const double t0 = samples_[begin].t, t1 = samples_[end - 1].t;
  const bool quiet = st.gyro_std.maxCoeff() < options_.gyro_std_max && st.accel_perp_std < options_.accel_std_max &&
                     st.gyro_mean.norm() < options_.gyro_mean_max;
  // A window without rotation tells the accelerometer's unit: |f| near 1
  // declared as m/s^2, or near g * 9.81 declared as g, is the other unit
  // (the accel std is not required small here: scaled by 9.81 by mistake,
  // the noise itself exceeds accel_std_max). Any other |f| only means "not still".
  const bool gyro_quiet = st.gyro_std.maxCoeff() < options_.gyro_std_max && st.gyro_mean.norm() < options_.gyro_mean_max;
  if (gyro_quiet) {
    const double f = st.accel_mean.norm();
    // Under the other unit the declared-SI |f| would be g / 9.80665 (data in g
    // read as m/s^2) or g * 9.80665 (m/s^2 read as g).
    const double expected_if_wrong = options_.declared_unit == AccelUnit::kMetersPerSecondSquared
                                         ? options_.gravity / kStandardGravity
                                         : options_.gravity * kStandardGravity;
    if (std::abs(f - expected_if_wrong) < 0.2 * expected_if_wrong) {
      checkAccelUnit(f, options_.declared_unit, options_.gravity, t0, t1);
    }
  }
  bool still = quiet && std::abs(st.accel_mean.norm() - options_.gravity) < options_.accel_norm_tolerance;
  if (still && !still_windows_.empty()) {
    still = (st.gyro_mean - prev_gyro_mean_).norm() < options_.gyro_mean_change_max &&
            (st.accel_mean - prev_accel_mean_).norm() < options_.accel_mean_change_max;
  }
  const auto runDuration = [&]() { return samples_[end - 1].t - samples_[still_windows_.front()].t; };

  if (still) {
    still_windows_.push_back(begin);
    prev_gyro_mean_ = st.gyro_mean;
    prev_accel_mean_ = st.accel_mean;
    window_begin_ = end;
    if (runDuration() >= options_.min_still_duration - 1e-9) {
      status_ = StaticInitStatus::kStill;
      message_ = "still for " + fmt(runDuration(), "%.2f") + " s since t = " + fmt(samples_[still_windows_.front()].t, "%.6f") +
                 " s; waiting for motion";
      if (!options_.wait_for_motion) finish(end);
    }
    return;
  }

  // A moving window.
  if (!still_windows_.empty() && samples_[begin - 1].t - samples_[still_windows_.front()].t >= options_.min_still_duration - 1e-9) {
    // Motion after a long enough still run: drop the last still window (slow
    // start onset) when the rest still covers min_still_duration.
    const std::size_t last = still_windows_.back();
    const bool drop_last = still_windows_.size() > 1 &&
                           samples_[last - 1].t - samples_[still_windows_.front()].t >= options_.min_still_duration - 1e-9;
    finish(drop_last ? last : begin);
    return;
  }
  const std::string why = !quiet ? "gyro std " + fmt(st.gyro_std.maxCoeff(), "%.4f") + " rad/s, accel std " +
                                       fmt(st.accel_perp_std, "%.3f") + " m/s^2, |mean gyro| " +
                                       fmt(st.gyro_mean.norm(), "%.4f") + " rad/s"
                                 : "|mean f| " + fmt(st.accel_mean.norm(), "%.3f") + " m/s^2 or a drifting mean";
  if (!still_windows_.empty()) {
    message_ = "still period t = " + fmt(samples_[still_windows_.front()].t, "%.6f") + " .. " + fmt(samples_[begin - 1].t, "%.6f") +
               " s (" + fmt(samples_[begin - 1].t - samples_[still_windows_.front()].t, "%.2f") + " s) is shorter than " +
               fmt(options_.min_still_duration, "%.2f") + " s; motion at t = " + fmt(t0, "%.6f") + " s (" + why +
               "); waiting for another still period";
  } else if (!saw_motion_first_ && t0 == first_time_) {
    saw_motion_first_ = true;
    message_ = "data starts in motion at t = " + fmt(t0, "%.6f") + " s (" + why + "); waiting for a still period of " +
               fmt(options_.min_still_duration, "%.2f") + " s";
  } else if (saw_motion_first_) {
    message_ = "data starts in motion (still moving at t = " + fmt(t1, "%.6f") + " s: " + why +
               "); waiting for a still period of " + fmt(options_.min_still_duration, "%.2f") + " s";
  }
  status_ = StaticInitStatus::kCollecting;
  still_windows_.clear();
  samples_.clear();
  window_begin_ = 0;
}

// Estimates from samples_[still_windows_.front() .. end_sample) and hands
// over the samples after the state's time.
void StaticInitializer::finish(std::size_t end_sample) {
  const std::size_t begin = still_windows_.front();
  const double n = static_cast<double>(end_sample - begin);
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero(), accel_mean = Eigen::Vector3d::Zero();
  for (std::size_t k = begin; k < end_sample; ++k) {
    gyro_mean += samples_[k].gyro;
    accel_mean += samples_[k].accel;
  }
  gyro_mean /= n;
  accel_mean /= n;
  Eigen::Vector3d gyro_var = Eigen::Vector3d::Zero();
  for (std::size_t k = begin; k < end_sample; ++k) gyro_var += (samples_[k].gyro - gyro_mean).cwiseAbs2();

  StaticInitResult& r = result_;
  r.still_begin = samples_[begin].t;
  r.still_end = samples_[end_sample - 1].t;
  r.mean_accel = accel_mean;
  r.gyro_std = (gyro_var / std::max(n - 1.0, 1.0)).cwiseSqrt();
  r.state = NavState();
  r.state.t = r.still_end;
  r.state.q_w_b = attitudeFromGravity(accel_mean);
  // The gyro also measures the earth rate (if modelled): remove R^T omega_ie.
  r.state.bg = gyro_mean - r.state.q_w_b.conjugate() * options_.earth_rate_w;
  if (options_.accel_bias_along_gravity) r.state.ba = (accel_mean.norm() - options_.gravity) * accel_mean.normalized();
  r.sample_at_state = samples_[end_sample - 1];
  r.samples_after.assign(samples_.begin() + static_cast<std::ptrdiff_t>(end_sample), samples_.end());
  status_ = StaticInitStatus::kInitialized;
  message_ = "initialized from the still period t = " + fmt(r.still_begin, "%.6f") + " .. " + fmt(r.still_end, "%.6f") + " s";
  samples_.clear();
  still_windows_.clear();
}

}  // namespace balins
