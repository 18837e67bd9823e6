#include "imu/imu_input.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imu/gravity.h"

namespace balins {
namespace {

// Times are printed with microsecond precision (IMU clocks are ns-resolved,
// but a microsecond identifies a sample at any IMU rate below 1 MHz).
std::string fmt(double value, const char* format = "%.6f") {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, value);
  return buf;
}

bool finite(const ImuSample& s) { return std::isfinite(s.t) && s.gyro.allFinite() && s.accel.allFinite(); }

}  // namespace

std::string accelUnitName(AccelUnit unit) {
  return unit == AccelUnit::kStandardGravity ? "g" : "m/s^2";
}

AccelUnit parseAccelUnit(const std::string& name) {
  if (name == "m/s^2" || name == "mps2") return AccelUnit::kMetersPerSecondSquared;
  if (name == "g") return AccelUnit::kStandardGravity;
  throw std::invalid_argument("unknown acceleration unit '" + name + "' (expected 'm/s^2' or 'g')");
}

ImuSample toSiUnits(const ImuSample& raw, AccelUnit unit) {
  ImuSample s = raw;
  if (unit == AccelUnit::kStandardGravity) s.accel *= kStandardGravity;
  return s;
}

std::string unitConversionNote(AccelUnit unit) {
  if (unit == AccelUnit::kStandardGravity) return "IMU acceleration read in g, scaled by " + fmt(kStandardGravity, "%.5f");
  return "IMU acceleration read in m/s^2, not scaled";
}

void checkAccelUnit(double mean_norm_si, AccelUnit declared, double gravity, double t_begin, double t_end,
                    double tolerance) {
  if (std::abs(mean_norm_si - gravity) <= tolerance * gravity) return;
  // Undo the declared scaling to see what the raw numbers were.
  const double raw = declared == AccelUnit::kStandardGravity ? mean_norm_si / kStandardGravity : mean_norm_si;
  std::string looks;
  if (std::abs(raw - 1.0) <= tolerance) {
    looks = "looks like data in g";
  } else if (std::abs(raw - gravity) <= tolerance * gravity) {
    looks = "looks like data in m/s^2";
  } else {
    looks = "looks like neither g nor m/s^2 (expected about " + fmt(gravity, "%.3f") + " m/s^2 at rest)";
  }
  throw ImuDataError("IMU acceleration unit: declared " + accelUnitName(declared) + ", but the mean |f| while still (t = " +
                     fmt(t_begin) + " .. " + fmt(t_end) + " s) is " + fmt(raw, "%.4f") + " " +
                     accelUnitName(declared) + ", which " + looks);
}

void ImuStreamChecker::check(const ImuSample& s) {
  if (!finite(s)) {
    throw ImuDataError("IMU sample at t = " + fmt(s.t) + " s has a non-finite value (gyro " + fmt(s.gyro.x(), "%g") +
                       " " + fmt(s.gyro.y(), "%g") + " " + fmt(s.gyro.z(), "%g") + ", accel " + fmt(s.accel.x(), "%g") +
                       " " + fmt(s.accel.y(), "%g") + " " + fmt(s.accel.z(), "%g") + ")");
  }
  if (has_last_) {
    if (s.t == last_.t) {
      throw ImuDataError("IMU sample duplicated: t = " + fmt(s.t) + " s appears twice");
    }
    if (s.t < last_.t) {
      throw ImuDataError("IMU samples out of order: t = " + fmt(s.t) + " s after t = " + fmt(last_.t) + " s");
    }
    if (s.t - last_.t > options_.max_gap) {
      throw ImuDataError("IMU gap of " + fmt(s.t - last_.t, "%.6f") + " s between t = " + fmt(last_.t) + " s and t = " +
                         fmt(s.t) + " s (max_gap " + fmt(options_.max_gap, "%g") + " s); not interpolated across it");
    }
  }
  last_ = s;
  has_last_ = true;
}

ImuSample interpolateSample(const ImuSample& a, const ImuSample& b, double t) {
  ImuSample s;
  s.t = t;
  const double span = b.t - a.t;
  const double alpha = span > 0.0 ? (t - a.t) / span : 0.0;
  s.gyro = (1.0 - alpha) * a.gyro + alpha * b.gyro;
  s.accel = (1.0 - alpha) * a.accel + alpha * b.accel;
  if (alpha > 0.0) {  // the part of a bridged step up to t is bridged too
    s.bridged_gyro_std = b.bridged_gyro_std;
    s.bridged_accel_std = b.bridged_accel_std;
  }
  return s;
}

void ImuBuffer::push(const ImuSample& sample) {
  checker_.check(sample);
  samples_.push_back(sample);
}

double ImuBuffer::frontTime() const {
  if (samples_.empty()) throw ImuDataError("IMU buffer is empty");
  return samples_.front().t;
}

double ImuBuffer::backTime() const {
  if (samples_.empty()) throw ImuDataError("IMU buffer is empty");
  return samples_.back().t;
}

std::vector<ImuSample> ImuBuffer::between(double t0, double t1) const {
  if (samples_.empty() || !(t1 >= t0) || t0 < samples_.front().t || t1 > samples_.back().t) {
    throw ImuDataError("IMU data do not cover [" + fmt(t0) + ", " + fmt(t1) + "] s (buffer holds " +
                       (samples_.empty() ? std::string("nothing") : fmt(samples_.front().t) + " .. " + fmt(samples_.back().t) + " s") + ")");
  }
  const auto by_time = [](const ImuSample& s, double t) { return s.t < t; };
  // First sample with time >= t0.
  auto it = std::lower_bound(samples_.begin(), samples_.end(), t0, by_time);
  std::vector<ImuSample> out;
  if (it->t == t0) {
    out.push_back(*it);
    ++it;
  } else {
    out.push_back(interpolateSample(*(it - 1), *it, t0));
  }
  for (; it != samples_.end() && it->t < t1; ++it) out.push_back(*it);
  if (t1 > out.back().t) {
    if (it != samples_.end() && it->t == t1) {
      out.push_back(*it);
    } else {
      out.push_back(interpolateSample(*(it - 1), *it, t1));
    }
  }
  return out;
}

void ImuBuffer::dropBefore(double t) {
  while (samples_.size() >= 2 && samples_[1].t <= t) samples_.pop_front();
}

}  // namespace balins
