// Sensor faults in the middle of a run (docs/design.md, "Estimator",
// faults): an IMU gap, a LiDAR outage, empty / duplicated / backwards
// frames, a burst of garbage points. Each run must complete, report the
// fault as an event, write no NaN, and stay within an error bound derived
// from IMU-only dead reckoning across the fault:
//
//   e(t) <= e_base + dv0 tau + 1/2 (g dtheta0 + da) tau^2
//
// over [t0, t0 + tau + 2 s] (t0 the fault start; 2 s for the window to
// settle; later the short sequence's own end-of-motion errors, chaotic to
// small changes, would dominate), with
// e_base: the fault-free run's largest position error over the motion: the
// level its windows reach on this scene's degenerate stretches (the
// campus walls leave the position eigenvalue ratio near 1e-5), which a
// fault that weakens the LiDAR constraints for a while may reach anywhere;
// dv0, dtheta0: that run's velocity and attitude errors at the fault start
// (against the simulator's truth; the full attitude error, of which only
// roll and pitch tilt gravity, so the bound is loose there); tau: the fault's
// duration plus 0.6 s, the keyframe interval (0.475 s) and one frame (0.1 s)
// until the next window solve brings the LiDAR back in; da: the
// unmodelled acceleration over tau, 3 sigma of the accelerometer bias prior
// for a LiDAR fault, and for an IMU gap the true specific force's deviation
// from the line across the gap, at most 2 a_max (the simulator's motion
// limits). Position errors are unaligned: both world frames are defined at
// the initial still pose.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "core/estimator.h"
#include "imu/gravity.h"
#include "imu/mechanization.h"
#include "solver/lie.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/dataset_feed.h"
#include "tools/sim/sim_config.h"
#include "tools/sim/simulation.h"

namespace balins {
namespace {

constexpr double kFaultStart = 7.0;      // s, 4 s into the motion
constexpr double kSolveLatency = 0.6;    // s, keyframe interval + one frame
constexpr double kDuration = 14.0;       // s: 3 s still, 10 s moving, 1 s still
constexpr double kMotionStart = 3.0, kMotionEnd = 13.0;

const std::string& sequenceDir() {
  static const std::string dir = [] {
    // One folder per process: ctest runs each test case as its own process,
    // in parallel, and they would otherwise write the same files at once.
    const std::string d = std::string(BALINS_TEST_TMP_DIR) + "/faults_quick_campus_" + std::to_string(::getpid());
    sim::SimConfig c = sim::loadSimConfig(std::string(BALINS_SOURCE_DIR) + "/configs/sim/quick_campus.yaml");
    c.duration = kDuration;
    sim::simulate(c, 1, d);
    return d;
  }();
  return dir;
}

const dataset::Dataset& sequence() {
  static const dataset::Dataset ds = dataset::Dataset::open(sequenceDir());
  return ds;
}

// The input as fed: IMU samples, and frames in feeding order.
struct Feed {
  std::vector<ImuSample> imu;
  std::vector<LidarFrame> frames;
};

Feed intactFeed() {
  static const Feed feed = [] {
    Feed f;
    f.imu = sequence().imu();
    for (std::size_t i = 0; i < sequence().frameCount(); ++i) f.frames.push_back(sequence().readFrame(i));
    return f;
  }();
  return feed;
}

struct Run {
  std::vector<RealtimePose> realtime;
  std::vector<KeyframeEstimate> keyframes;
  std::vector<EstimatorEvent> events;
  EstimatorOptions options;
};

EstimatorOptions sequenceOptions() {
  EstimatorOptions o;
  dataset::applySensors(sequence().sensors(), &o);
  return o;
}

// As dataset::feedDataset: before each frame the IMU samples up to its end.
Run run(const Feed& feed) {
  Run r;
  r.options = sequenceOptions();
  Estimator e(r.options);
  e.setRealtimeCallback([&](const RealtimePose& p) { r.realtime.push_back(p); });
  e.setKeyframeCallback([&](const KeyframeEstimate& k) { r.keyframes.push_back(k); });
  e.setEventCallback([&](const EstimatorEvent& ev) { r.events.push_back(ev); });
  std::size_t next = 0;
  for (const LidarFrame& f : feed.frames) {
    double t_end = f.timestamp;
    for (const LidarPoint& p : f.points) {
      if (std::isfinite(p.time_offset)) t_end = std::max(t_end, f.timestamp + p.time_offset);
    }
    while (next < feed.imu.size() && feed.imu[next].t <= t_end) e.addImu(feed.imu[next++]);
    e.addLidarFrame(f);
  }
  while (next < feed.imu.size()) e.addImu(feed.imu[next++]);
  e.finish();
  return r;
}

const Run& baseline() {
  static const Run r = run(intactFeed());
  return r;
}

// Ground truth at an IMU sample time (same clock and samples as the run).
const eval::StampedPose& truthAt(double t) {
  const eval::Trajectory& gt = sequence().groundTruth();
  auto it = std::lower_bound(gt.begin(), gt.end(), t - 1e-9, [](const eval::StampedPose& p, double tt) { return p.t < tt; });
  REQUIRE(it != gt.end());
  REQUIRE(std::abs(it->t - t) < 1e-9);
  return *it;
}

Eigen::Vector3d truthVelocityAt(double t) {
  const eval::Trajectory& gt = sequence().groundTruth();
  const auto it = std::lower_bound(gt.begin(), gt.end(), t - 1e-9, [](const eval::StampedPose& p, double tt) { return p.t < tt; });
  REQUIRE(it != gt.begin());
  REQUIRE(it + 1 != gt.end());
  return ((it + 1)->p_w_b - (it - 1)->p_w_b) / ((it + 1)->t - (it - 1)->t);
}

constexpr double kSettle = 2.0;  // s after the LiDAR is back (header)

double maxPositionError(const Run& r, double t0, double t1) {
  double e = 0.0;
  for (const RealtimePose& p : r.realtime) {
    if (p.t >= t0 && p.t <= t1) e = std::max(e, (p.p_w_b - truthAt(p.t).p_w_b).norm());
  }
  return e;
}

struct Bound {
  double t1 = 0.0;     // end of the checked span (s)
  double value = 0.0;  // m
};

// The dead-reckoning bound of the header, from the fault-free run.
Bound errorBound(double fault_duration, double da) {
  const Run& base = baseline();
  const auto at = std::lower_bound(base.realtime.begin(), base.realtime.end(), kFaultStart,
                                   [](const RealtimePose& p, double t) { return p.t < t; });
  REQUIRE(at != base.realtime.end());
  const double dv0 = (at->v_w - truthVelocityAt(at->t)).norm();
  const double dtheta0 = so3Log(truthAt(at->t).q_w_b.conjugate() * at->q_w_b).norm();
  const double tau = fault_duration + kSolveLatency;
  const double g = base.options.gravity.magnitude;
  WARN("bound terms: dv0 " << dv0 << " m/s, dtheta0 " << dtheta0 << " rad, tau " << tau << " s, da " << da
                            << " m/s^2");
  const double t1 = kFaultStart + tau + kSettle;
  return {t1, maxPositionError(base, kMotionStart, kMotionEnd) + dv0 * tau + 0.5 * (g * dtheta0 + da) * tau * tau};
}

double accelBiasPriorStd() { return initialBiasStds(sequenceOptions()).accel; }

int countEvents(const Run& r, EventKind kind) {
  return static_cast<int>(std::count_if(r.events.begin(), r.events.end(), [&](const EstimatorEvent& e) { return e.kind == kind; }));
}

void checkNoNaN(const Run& r) {
  for (const RealtimePose& p : r.realtime) {
    REQUIRE(std::isfinite(p.t));
    REQUIRE(p.p_w_b.allFinite());
    REQUIRE(p.q_w_b.coeffs().allFinite());
    REQUIRE(p.v_w.allFinite());
  }
  for (const KeyframeEstimate& k : r.keyframes) {
    REQUIRE((std::isfinite(k.t) && k.p_w_b.allFinite() && k.q_w_b.coeffs().allFinite() && k.ba.allFinite()));
  }
  for (const EstimatorEvent& e : r.events) REQUIRE(std::isfinite(e.t));
}

// The run went on to the end of the data, and its error stayed in the bound.
void checkRecovered(const Run& r, const Bound& bound) {
  checkNoNaN(r);
  REQUIRE(!r.realtime.empty());
  CHECK(r.realtime.back().t > kDuration - 0.5);
  CHECK(r.keyframes.size() + 2 >= baseline().keyframes.size() / 2);
  const double e = maxPositionError(r, kFaultStart, bound.t1);
  const double e_base = maxPositionError(baseline(), kMotionStart, kMotionEnd);
  CHECK(e <= bound.value);
  WARN("largest position error in [" << kFaultStart << ", " << bound.t1 << "] s: " << e << " m; bound "
                                     << bound.value << " m; fault-free, over the motion " << e_base << " m");
}

template <class Keep>
std::vector<LidarFrame> framesWhere(const std::vector<LidarFrame>& frames, Keep keep) {
  std::vector<LidarFrame> out;
  std::copy_if(frames.begin(), frames.end(), std::back_inserter(out), keep);
  return out;
}

}  // namespace

TEST_CASE("fault: an IMU gap of 0.3 s in motion is bridged, reported, and the run stays in its bound",
          "[core][faults][slow]") {
  Feed feed = intactFeed();
  constexpr double kGap = 0.3;
  feed.imu.erase(std::remove_if(feed.imu.begin(), feed.imu.end(),
                                [](const ImuSample& s) { return s.t > kFaultStart && s.t < kFaultStart + kGap; }),
                 feed.imu.end());
  const Run r = run(feed);
  CHECK(countEvents(r, EventKind::kImuGap) == 1);
  const sim::SimConfig c = sim::loadSimConfig(std::string(BALINS_SOURCE_DIR) + "/configs/sim/quick_campus.yaml");
  const double a_max = std::hypot(c.motion.max_accel, c.motion.max_lateral_accel);
  checkRecovered(r, errorBound(kGap, 2.0 * a_max));
  CHECK(countEvents(r, EventKind::kSolveRejected) == 0);
}

// The error of carrying the true state at the last sample before a gap to
// the first sample after it on the line between the two (what the
// estimator does across a gap it cannot bridge), with the fault-free run's
// biases at that time: the drift of the line model over the gap itself.
struct LineDrift {
  double position = 0.0;  // m
  double velocity = 0.0;  // m/s
  double attitude = 0.0;  // rad
};

LineDrift lineDriftAcross(const ImuSample& before, const ImuSample& after) {
  const Run& base = baseline();
  auto k = std::lower_bound(base.keyframes.begin(), base.keyframes.end(), before.t,
                            [](const KeyframeEstimate& e, double t) { return e.t < t; });
  REQUIRE(k != base.keyframes.begin());
  --k;
  NavState truth0;
  truth0.t = before.t;
  truth0.p_w_b = truthAt(before.t).p_w_b;
  truth0.q_w_b = truthAt(before.t).q_w_b;
  truth0.v_w = truthVelocityAt(before.t);
  truth0.bg = k->bg;
  truth0.ba = k->ba;
  InsOptions io;
  io.gravity_w = gravityInWorld(base.options.gravity);
  io.stream.max_gap = after.t - before.t;
  InsMechanization ins(io, truth0, before);
  ins.addSample(after);
  const NavState& s = ins.state();
  return {(s.p_w_b - truthAt(after.t).p_w_b).norm(), (s.v_w - truthVelocityAt(after.t)).norm(),
          so3Log(truthAt(after.t).q_w_b.conjugate() * s.q_w_b).norm()};
}

// The path length of the truth over [t0, t1] (m).
double distanceTravelled(double t0, double t1) {
  double d = 0.0;
  const eval::Trajectory& gt = sequence().groundTruth();
  for (std::size_t i = 1; i < gt.size(); ++i) {
    if (gt[i - 1].t >= t0 && gt[i].t <= t1) d += (gt[i].p_w_b - gt[i - 1].p_w_b).norm();
  }
  return d;
}

TEST_CASE("fault: an IMU gap of 2 s in motion ends the window, the estimator restarts and stays in its bound",
          "[core][faults][slow]") {
  // Bound (unaligned position error over [t0, t0 + T + latency + settle]):
  // at the gap's end the carried state is off by the line model's drift over
  // the gap (LineDrift, from the truth) plus the fault-free run's errors at
  // t0 carried over T (dv0 T + 1/2 g dtheta0 T^2 in position, dtheta0 in
  // attitude). The new window has no map of the old one, so that position
  // error stays; its velocity error dv (drift + dv0 + g dtheta0 T) runs on
  // until the first solve of the new window (kSolveLatency); its attitude
  // error turns the path travelled after the gap, at most dtheta d. Plus
  // e_base, the fault-free run's largest error over the motion (header).
  Feed feed = intactFeed();
  constexpr double kGap = 2.0;
  const auto in_gap = [](const ImuSample& s) { return s.t > kFaultStart && s.t < kFaultStart + kGap; };
  feed.imu.erase(std::remove_if(feed.imu.begin(), feed.imu.end(), in_gap), feed.imu.end());
  const auto after = std::find_if(feed.imu.begin(), feed.imu.end(), [](const ImuSample& s) { return s.t > kFaultStart; });
  REQUIRE(after != feed.imu.begin());
  REQUIRE(after != feed.imu.end());
  const Run r = run(feed);
  CHECK(countEvents(r, EventKind::kReinitialized) == 1);
  CHECK(countEvents(r, EventKind::kImuGap) == 0);
  checkNoNaN(r);

  const double T = after->t - (after - 1)->t;
  const LineDrift drift = lineDriftAcross(*(after - 1), *after);
  const Run& base = baseline();
  const auto at = std::lower_bound(base.realtime.begin(), base.realtime.end(), (after - 1)->t,
                                   [](const RealtimePose& p, double t) { return p.t < t; });
  REQUIRE(at != base.realtime.end());
  const double g = base.options.gravity.magnitude;
  const double dv0 = (at->v_w - truthVelocityAt(at->t)).norm();
  const double dtheta0 = so3Log(truthAt(at->t).q_w_b.conjugate() * at->q_w_b).norm();
  const double e_gap = drift.position + dv0 * T + 0.5 * g * dtheta0 * T * T;
  const double dv = drift.velocity + dv0 + g * dtheta0 * T;
  const double dtheta = drift.attitude + dtheta0;
  const double t1 = after->t + kSolveLatency + kSettle;
  const double e_base = maxPositionError(base, kMotionStart, kMotionEnd);
  const double bound = e_base + e_gap + dv * kSolveLatency + dtheta * distanceTravelled(after->t, t1);
  WARN("line drift over the gap: " << drift.position << " m, " << drift.velocity << " m/s, " << drift.attitude
                                   << " rad; dv0 " << dv0 << " m/s, dtheta0 " << dtheta0 << " rad");
  REQUIRE(!r.realtime.empty());
  CHECK(r.realtime.back().t > kDuration - 0.5);
  const double e = maxPositionError(r, kFaultStart, t1);
  CHECK(e <= bound);
  WARN("largest position error in [" << kFaultStart << ", " << t1 << "] s: " << e << " m; bound " << bound
                                     << " m; fault-free, over the motion " << e_base << " m");
}

TEST_CASE("fault: a 3 s LiDAR outage runs on the IMU, is reported, and the LiDAR takes over again",
          "[core][faults][slow]") {
  Feed feed = intactFeed();
  constexpr double kOutage = 3.0;
  feed.frames = framesWhere(feed.frames, [](const LidarFrame& f) {
    return f.timestamp < kFaultStart || f.timestamp >= kFaultStart + kOutage;
  });
  const Run r = run(feed);
  CHECK(countEvents(r, EventKind::kLidarGap) == 1);
  checkRecovered(r, errorBound(kOutage, 3.0 * accelBiasPriorStd()));
}

TEST_CASE("fault: empty, duplicated and backwards frames are dropped with events", "[core][faults][slow]") {
  Feed feed = intactFeed();
  std::vector<LidarFrame> frames;
  int emptied = 0;
  for (const LidarFrame& f : feed.frames) {
    if (f.timestamp >= kFaultStart && f.timestamp < kFaultStart + 1.0) {
      frames.push_back(f);
      if (++emptied % 2 == 0) {
        frames.back().points.clear();  // empty
      } else {
        frames.push_back(f);  // duplicate
        frames.push_back(f);
        frames.back().timestamp -= 0.05;  // backwards
      }
    } else {
      frames.push_back(f);
    }
  }
  feed.frames = frames;
  const Run r = run(feed);
  const int drops_base = countEvents(baseline(), EventKind::kFrameDropped);
  // 10 frames in the second: 5 emptied, 5 duplicated and 5 sent back in time.
  CHECK(countEvents(r, EventKind::kFrameDropped) == drops_base + 15);
  checkRecovered(r, errorBound(1.0, 3.0 * accelBiasPriorStd()));
}

TEST_CASE("fault: a second of garbage points (NaN, far outliers, all at one spot) is filtered or dropped",
          "[core][faults][slow]") {
  Feed feed = intactFeed();
  int k = 0;
  for (LidarFrame& f : feed.frames) {
    if (f.timestamp < kFaultStart || f.timestamp >= kFaultStart + 1.0) continue;
    const LidarPoint spot = f.points.front();
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      LidarPoint& p = f.points[i];
      switch ((i + k) % 3) {
        case 0: p.p.x() = std::nan(""); break;
        case 1: p.p *= 1e4; break;           // far beyond the 250 m range filter
        default: p = spot; p.time_offset = f.points[i].time_offset; break;
      }
    }
    if (k == 1) for (LidarPoint& p : f.points) p.p.y() = std::nan("");    // a frame of NaN only
    if (k == 2) for (LidarPoint& p : f.points) { const double t = p.time_offset; p = spot; p.time_offset = t; }
    ++k;
  }
  const Run r = run(feed);
  checkNoNaN(r);
  // Ten frames of garbage: NaN and far points are filtered, and what is left,
  // every point at one spot (or none: the NaN-only frame), is dropped.
  CHECK(countEvents(r, EventKind::kFrameDropped) == countEvents(baseline(), EventKind::kFrameDropped) + 10);
  checkRecovered(r, errorBound(1.0, 3.0 * accelBiasPriorStd()));
}

TEST_CASE("fault: the library keeps throwing on unordered and NaN IMU samples", "[core][faults][slow]") {
  Feed feed = intactFeed();
  Feed nan = feed;
  nan.imu[nan.imu.size() / 2].gyro.x() = std::nan("");
  CHECK_THROWS_AS(run(nan), ImuDataError);
  Feed unordered = feed;
  std::swap(unordered.imu[unordered.imu.size() / 2], unordered.imu[unordered.imu.size() / 2 + 1]);
  CHECK_THROWS_AS(run(unordered), ImuDataError);
}

TEST_CASE("fault: a NaN sample after a gap beyond bridging throws and leaves the estimator as it was",
          "[core][faults]") {
  EstimatorOptions o;
  Estimator e(o);
  ImuSample s;
  s.accel = Eigen::Vector3d(0.0, 0.0, o.gravity.magnitude);
  for (int k = 0; k < 10; ++k, s.t += 0.005) e.addImu(s);
  ImuSample bad = s;
  bad.t += 1.0;
  bad.gyro.x() = std::nan("");
  CHECK_THROWS_AS(e.addImu(bad), ImuDataError);
  e.addImu(s);  // one period after the last good sample: no gap, if nothing changed
  for (const EstimatorEvent& ev : e.takeEvents()) {
    CHECK(ev.kind != EventKind::kImuGap);
    CHECK(ev.kind != EventKind::kReinitialized);
  }
  CHECK(e.statistics().imu_samples == 11);
}

}  // namespace balins
