#include "core/estimator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/output_channel.h"
#include "core/sliding_window.h"
#include "core/stage_timer.h"
#include "core/window_solver.h"
#include "imu/gravity.h"
#include "imu/imu_input.h"
#include "imu/mechanization.h"
#include "imu/static_init.h"
#include "lidar/deskew.h"
#include "lidar/keyframe_map.h"
#include "lidar/keyframe_motion.h"
#include "lidar/keyframe_selector.h"
#include "lidar/preprocess.h"

namespace balins {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

// lidar/ sees the INS through this adapter (lidar never includes imu/).
class InsPoseProvider final : public PoseProvider {
 public:
  explicit InsPoseProvider(const InsMechanization& ins) : ins_(ins) {}
  bool poseAt(double t, Eigen::Isometry3d* T_w_b) const override { return ins_.poseAt(t, T_w_b); }

 private:
  const InsMechanization& ins_;
};

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << v;
  return os.str();
}

const EstimatorOptions& validated(const EstimatorOptions& options) {
  validate(options);
  return options;
}

// The IMU stream as the buffer, the INS and the preintegration accept it:
// steps up to imu_max_bridged_gap (the estimator decides about longer
// steps than imu_max_gap before a sample goes in).
EstimatorOptions acceptingBridgedGaps(const EstimatorOptions& o) {
  EstimatorOptions b = o;
  b.imu_max_gap = o.imu_max_bridged_gap;
  return b;
}

// Largest per-axis std of the gyro and accelerometer over the samples of the
// last `span` seconds: how far the rates stray from a line over that time.
void rateSpread(const std::deque<ImuSample>& samples, double span, float* gyro_std, float* accel_std) {
  Eigen::Vector3d g_sum = Eigen::Vector3d::Zero(), g_sq = g_sum, a_sum = g_sum, a_sq = g_sum;
  int n = 0;
  for (auto it = samples.rbegin(); it != samples.rend() && it->t >= samples.back().t - span; ++it, ++n) {
    g_sum += it->gyro;
    g_sq += it->gyro.cwiseAbs2();
    a_sum += it->accel;
    a_sq += it->accel.cwiseAbs2();
  }
  *gyro_std = *accel_std = 0.0f;
  if (n < 2) return;
  const auto stdOf = [n](const Eigen::Vector3d& sum, const Eigen::Vector3d& sq) {
    return static_cast<float>(std::sqrt(std::max(0.0, ((sq - sum.cwiseAbs2() / n) / (n - 1)).maxCoeff())));
  };
  *gyro_std = stdOf(g_sum, g_sq);
  *accel_std = stdOf(a_sum, a_sq);
}

// The 1-sigma uncertainty of a state carried across an IMU gap of T seconds
// on the line between the two samples around it. The true rates stray from
// that line by about the spread s_w, s_f of the last second's rates (the
// bridging's model, ImuSample::bridged_*_std), taken as one error held over
// the whole gap, and by the sensor's white noise N_w, N_a:
//   attitude  s_w T                              (+) N_w sqrt(T)
//   velocity  s_f T + g s_w T^2 / 2              (+) N_a sqrt(T)
//   position  s_f T^2 / 2 + g s_w T^3 / 6        (+) N_a sqrt(T^3 / 3)
// (a tilt error turns gravity into acceleration; (+): in quadrature), each
// added in quadrature to the configured first-keyframe prior, which stands
// for the state's uncertainty before the gap (the window's own marginal
// covariance is not formed).
struct GapGrowth {
  double position = 0.0;  // m
  double velocity = 0.0;  // m/s
  double attitude = 0.0;  // rad
};

GapGrowth gapGrowth(const EstimatorOptions& o, double T, double s_w, double s_f) {
  const ImuNoise n = toSi(o.imu_noise);
  const double g = gravityMagnitude(o.gravity);
  const auto rss = [](double a, double b, double c) { return std::sqrt(a * a + b * b + c * c); };
  GapGrowth d;
  d.attitude = rss(o.priors.attitude_std_deg * kDegToRad, s_w * T, n.gyro_noise_density * std::sqrt(T));
  d.velocity = rss(o.priors.velocity_std, s_f * T + g * s_w * T * T / 2.0, n.accel_noise_density * std::sqrt(T));
  d.position = rss(o.priors.position_std, s_f * T * T / 2.0 + g * s_w * T * T * T / 6.0,
                   n.accel_noise_density * std::sqrt(T * T * T / 3.0));
  return d;
}

StaticInitOptions initOptions(const EstimatorOptions& o) {
  StaticInitOptions s = o.initialization;
  const ImuNoise noise = toSi(o.imu_noise);
  s.gyro_mean_max += 3.0 * noise.gyro_turn_on_bias_std;
  s.accel_norm_tolerance += 3.0 * noise.accel_turn_on_bias_std;
  s.gravity = gravityMagnitude(o.gravity);
  s.earth_rate_w = earthRateInWorld(o.earth_rotation);
  s.stream.max_gap = o.imu_max_gap;
  return s;
}

// The largest side of the box around a frame's points (m).
double extent(const LidarFrame& f) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const LidarPoint& p : f.points) {
    lo = lo.cwiseMin(p.p);
    hi = hi.cwiseMax(p.p);
  }
  return (hi - lo).maxCoeff();
}

// The latest time a frame's points cover (its timestamp is the start).
double frameEnd(const LidarFrame& f) {
  double t_end = f.timestamp;
  for (const LidarPoint& p : f.points) t_end = std::max(t_end, f.timestamp + p.time_offset);
  return t_end;
}

}  // namespace

// The front end: IMU buffer, static initialization, INS, the frames waiting
// for IMU data, preprocessing and deskewing, the keyframe decision and the
// keyframe maps. The back end is the sliding window and its solver.
struct Estimator::Impl {
  explicit Impl(const EstimatorOptions& o)
      : options(validated(o)),
        imu_buffer(ImuStreamOptions{o.imu_max_bridged_gap}),
        initializer(initOptions(o)),
        window(acceptingBridgedGaps(o)),
        solver(o) {}

  // ---- configuration and state
  EstimatorOptions options;
  ImuBuffer imu_buffer;
  StaticInitializer initializer;
  std::string last_init_message;
  bool initialized = false;
  double init_time = 0.0;
  BiasPrior bias_prior;
  std::unique_ptr<InsMechanization> ins;
  std::deque<LidarFrame> pending_frames;
  double last_frame_timestamp = -std::numeric_limits<double>::infinity();
  bool has_frame = false;
  SlidingWindow window;
  WindowSolver solver;
  int next_keyframe_id = 0;
  int last_emitted_keyframe = -1;

  // ---- outputs
  OutputChannel<RealtimePose> realtime;
  OutputChannel<KeyframeEstimate> keyframes;
  OutputChannel<CalibrationEstimate> calibrations;
  OutputChannel<EstimatorEvent> events;
  RealtimePose latest_pose;
  bool has_latest_pose = false;
  EstimatorStatistics stats;
  std::vector<KeyframeTiming> timings;
  std::function<void(const KeyframeTiming&)> timing_callback;

  // ---------------------------------------------------------------- outputs
  void emit(EventKind kind, double t, const std::string& message) { events.emit(EstimatorEvent{kind, t, message}); }

  void emitRealtime() {
    const NavState& s = ins->state();
    if (!s.p_w_b.allFinite() || !s.q_w_b.coeffs().allFinite() || !s.v_w.allFinite()) return;  // never NaN out
    RealtimePose p{s.t, s.p_w_b, s.q_w_b.normalized(), s.v_w};
    latest_pose = p;
    has_latest_pose = true;
    realtime.emit(p);
  }

  // Each keyframe once (finish() may flush keyframes that stay in the window).
  void emitKeyframe(const KeyframeEstimate& e) {
    if (e.id <= last_emitted_keyframe) return;
    last_emitted_keyframe = e.id;
    if (!e.p_w_b.allFinite() || !e.q_w_b.coeffs().allFinite()) return;
    keyframes.emit(e);
  }

  double td() const { return window.timeDelayValue(); }

  // ---------------------------------------------------------------- IMU
  void addImu(const ImuSample& raw) {
    const auto start = StageClock::now();
    if (isBeyondBridging(raw)) {
      restartAcrossGap(raw);
    } else {
      const ImuSample sample = acrossGap(raw);
      imu_buffer.push(sample);  // throws ImuDataError on NaN / order
      ++stats.imu_samples;
      if (!initialized) {
        addInitializationSample(sample);
      } else {
        ins->addSample(sample);
        emitRealtime();
      }
    }
    processPendingFrames();
    trimImuBuffer();
    stats.time_total += secondsSince(start);
  }

  std::string gapText(const ImuSample& sample) const {
    const double last = imu_buffer.backTime();
    return "no IMU sample for " + fmt(sample.t - last) + " s after t=" + fmt(last, 6) + " s";
  }

  // A step longer than imu_max_gap and up to imu_max_bridged_gap: reported;
  // after the initialization bridged, the sample carrying the spread of the
  // last second's rates as the std of the missing ones; before it the still
  // detection starts again (a still period must have no hole).
  ImuSample acrossGap(const ImuSample& sample) {
    ImuSample s = sample;
    if (imu_buffer.empty() || !std::isfinite(sample.t)) return s;
    const double gap = sample.t - imu_buffer.backTime();
    if (!(gap > options.imu_max_gap)) return s;
    const std::string what = gapText(sample);
    if (!initialized) {
      restartInitialization(sample, what);
      return s;
    }
    rateSpread(imu_buffer.samples(), 1.0, &s.bridged_gyro_std, &s.bridged_accel_std);
    emit(EventKind::kImuGap, sample.t, what + ": bridged, the missing rates taken as the line between the samples"
         " with std " + fmt(s.bridged_gyro_std, 4) + " rad/s, " + fmt(s.bridged_accel_std, 3) + " m/s^2");
    return s;
  }

  void restartInitialization(const ImuSample& sample, const std::string& what) {
    initializer = StaticInitializer(initOptions(options));
    emit(EventKind::kImuGap, sample.t, what + ": the static initialization starts again");
  }

  // A finite step longer than imu_max_bridged_gap: too long for the line
  // between the samples to stand for the motion inside a window.
  bool isBeyondBridging(const ImuSample& sample) const {
    return !imu_buffer.empty() && std::isfinite(sample.t) &&
           sample.t - imu_buffer.backTime() > options.imu_max_bridged_gap;
  }

  // The window ends (its keyframes are emitted) and the estimator starts
  // again at the sample after the gap: from the last state carried across
  // the gap on the line between the samples, with the first-keyframe
  // priors grown for the gap (gapGrowth). The biases and the calibration
  // estimates carry over as the new start values, with their configured
  // priors. The LiDAR frames inside the gap find no IMU data and are dropped.
  // Before the initialization the still detection starts again instead.
  void restartAcrossGap(const ImuSample& sample) {
    ImuBuffer fresh(ImuStreamOptions{options.imu_max_bridged_gap});
    fresh.push(sample);  // throws ImuDataError on NaN before anything changes
    const std::string what = gapText(sample);
    const double gap = sample.t - imu_buffer.backTime();
    ++stats.imu_samples;
    if (!initialized) {
      imu_buffer = std::move(fresh);
      restartInitialization(sample, what);
      addInitializationSample(sample);
      return;
    }
    float s_w = 0.0f, s_f = 0.0f;
    rateSpread(imu_buffer.samples(), 1.0, &s_w, &s_f);
    const GapGrowth grown = gapGrowth(options, gap, s_w, s_f);
    const NavState carried = carriedAcross(sample, gap);
    const int ended = endWindow();
    imu_buffer = std::move(fresh);
    window = SlidingWindow(restartOptions(grown));
    ins = std::make_unique<InsMechanization>(insOptions(), carried, sample);
    emit(EventKind::kReinitialized, sample.t,
         what + " (beyond imu.max_bridged_gap " + fmt(options.imu_max_bridged_gap) + " s): the window of " +
             std::to_string(ended) + " keyframes ended; restarted from the last state carried across the gap, " +
             "priors grown to " + fmt(grown.position) + " m, " + fmt(grown.velocity) + " m/s, " +
             fmt(grown.attitude / kDegToRad, 2) + " deg (rates' spread " + fmt(s_w, 4) + " rad/s, " + fmt(s_f, 3) +
             " m/s^2)");
    emitRealtime();
  }

  // The INS state at `sample` (gap seconds after the last one), integrated
  // on the line between the two samples.
  NavState carriedAcross(const ImuSample& sample, double gap) const {
    InsOptions io = insOptions();
    io.stream.max_gap = gap;
    InsMechanization bridge(io, ins->state(), imu_buffer.samples().back());
    bridge.addSample(sample);
    return bridge.state();
  }

  // Emits the window's keyframes (as finish() does); returns how many it held.
  int endWindow() {
    for (const WindowKeyframe& k : window.keyframes()) {
      const NavState s = k.state();
      emitKeyframe(KeyframeEstimate{k.id, s.t, s.p_w_b, s.q_w_b.normalized(), s.v_w, s.bg, s.ba});
    }
    return window.size();
  }

  // The options of a window that starts after a gap: the calibration
  // estimates as the guesses, the first-keyframe priors grown.
  EstimatorOptions restartOptions(const GapGrowth& grown) const {
    EstimatorOptions o = acceptingBridgedGaps(options);
    const CalibrationEstimate c = window.calibration(0.0);
    o.calibration.p_b_r = c.p_b_r;
    o.calibration.q_b_r = c.q_b_r;
    o.calibration.time_delay = c.time_delay;
    o.priors.position_std = grown.position;
    o.priors.velocity_std = grown.velocity;
    o.priors.attitude_std_deg = grown.attitude / kDegToRad;
    return o;
  }

  InsOptions insOptions() const {
    InsOptions io;
    io.gravity_w = gravityInWorld(options.gravity);
    io.earth_rate_w = earthRateInWorld(options.earth_rotation);
    io.stream.max_gap = options.imu_max_bridged_gap;
    io.buffer_duration = options.imu_buffer_duration;
    return io;
  }

  void addInitializationSample(const ImuSample& sample) {
    StaticInitStatus status = StaticInitStatus::kCollecting;
    try {
      status = initializer.addSample(sample);
    } catch (const ImuInitError& e) {
      // Cannot finish within max_wait: report and start looking again.
      emit(EventKind::kInitWaiting, sample.t, std::string("initialization failed: ") + e.what());
      initializer = StaticInitializer(initOptions(options));
    }
    if (status == StaticInitStatus::kInitialized) {
      startIns(initializer.result());
    } else if (initializer.message() != last_init_message) {
      last_init_message = initializer.message();
      emit(EventKind::kInitWaiting, sample.t, last_init_message);
    }
  }

  void startIns(const StaticInitResult& r) {
    ins = std::make_unique<InsMechanization>(insOptions(), r.state, r.sample_at_state);
    initialized = true;
    init_time = r.state.t;
    const BiasStds stds = initialBiasStds(options);
    bias_prior = BiasPrior{r.state.bg, r.state.ba, stds.gyro, stds.accel};
    emit(EventKind::kInitialized, r.state.t,
         "static initialization from the still period t=[" + fmt(r.still_begin) + ", " + fmt(r.still_end) +
             "] s: gyro bias " + fmt(r.state.bg.norm() / kDegToRad * 3600.0, 1) + " deg/h, accelerometer bias " +
             "along gravity " + fmt(r.state.ba.norm() / (1e-3 * kStandardGravity), 2) + " mg; bias priors " +
             fmt(stds.gyro / kDegToRad * 3600.0, 1) + " deg/h, " + fmt(stds.accel / (1e-3 * kStandardGravity), 2) +
             " mg (1 sigma)");
    emitRealtime();
    for (const ImuSample& s : r.samples_after) {
      ins->addSample(s);
      emitRealtime();
    }
  }

  void trimImuBuffer() {
    if (imu_buffer.empty()) return;
    double keep = imu_buffer.backTime() - options.imu_buffer_duration;
    if (!window.empty()) keep = std::min(keep, window.newest().t - 0.01);
    if (!pending_frames.empty()) keep = std::min(keep, pending_frames.front().timestamp + td() - 0.01);
    if (keep > imu_buffer.frontTime()) imu_buffer.dropBefore(keep);
  }

  // Gyro (minus bias) at t, interpolated in the IMU buffer.
  Eigen::Vector3d angularRateAt(double t, const Eigen::Vector3d& bg) const {
    const auto& s = imu_buffer.samples();
    auto it = std::lower_bound(s.begin(), s.end(), t, [](const ImuSample& a, double tt) { return a.t < tt; });
    if (it == s.end()) return s.back().gyro - bg;
    if (it == s.begin()) return it->gyro - bg;
    return interpolateSample(*(it - 1), *it, t).gyro - bg;
  }

  // ---------------------------------------------------------------- LiDAR frames
  void addLidarFrame(const LidarFrame& frame) {
    const auto start = StageClock::now();
    ++stats.frames_received;
    if (!std::isfinite(frame.timestamp)) {
      ++stats.frames_dropped;
      emit(EventKind::kFrameDropped, has_frame ? last_frame_timestamp : 0.0,
           "LiDAR frame " + std::to_string(stats.frames_received - 1) + " (0-based) dropped: non-finite timestamp");
    } else if (has_frame && frame.timestamp <= last_frame_timestamp) {
      dropFrame(frame.timestamp, std::string(frame.timestamp == last_frame_timestamp ? "a duplicate" : "it goes back") +
                                     " of the previous frame at t=" + fmt(last_frame_timestamp, 6) + " s");
    } else {
      acceptFrame(frame);
    }
    stats.time_total += secondsSince(start);
  }

  void acceptFrame(const LidarFrame& frame) {
    if (has_frame && frame.timestamp - last_frame_timestamp > options.failure.max_lidar_gap) {
      emit(EventKind::kLidarGap, frame.timestamp,
           "no LiDAR frame for " + fmt(frame.timestamp - last_frame_timestamp) + " s after t=" +
               fmt(last_frame_timestamp, 6) + " s: the INS alone carried the state");
    }
    has_frame = true;
    last_frame_timestamp = frame.timestamp;
    if (frame.points.empty()) {
      dropFrame(frame.timestamp, "empty frame");
    } else {
      pending_frames.push_back(frame);
      processPendingFrames();
    }
  }

  void dropFrame(double t, const std::string& why) {
    ++stats.frames_dropped;
    emit(EventKind::kFrameDropped, t, "LiDAR frame at t=" + fmt(t, 6) + " s dropped: " + why);
  }

  // Processes the waiting frames in order as far as the IMU data covers them.
  void processPendingFrames() {
    while (!pending_frames.empty() && !imu_buffer.empty()) {
      const LidarFrame& f = pending_frames.front();
      const double t_end = frameEnd(f);
      const double t_end_imu = t_end + td();
      std::string drop;
      if (!initialized) {
        // Keep frames that may still follow the (past) end of the still period.
        if (t_end_imu >= imu_buffer.backTime() - options.imu_buffer_duration + 1.0) return;
        drop = "before initialization";
      } else if (f.timestamp + td() < std::max(init_time, ins->firstTime())) {
        drop = f.timestamp + td() < init_time ? "before the end of the still period" : "older than the IMU buffer";
      } else if (ins->lastTime() < t_end_imu) {
        if (imu_buffer.backTime() - t_end_imu <= options.failure.max_frame_wait) return;  // wait for IMU data
        drop = "no IMU data for its end time";
      }
      if (!drop.empty()) {
        dropFrame(f.timestamp, drop);
        pending_frames.pop_front();
        continue;
      }
      LidarFrame frame = std::move(pending_frames.front());
      pending_frames.pop_front();
      processFrame(frame, t_end);
    }
  }

  void processFrame(const LidarFrame& raw, double t_end) {
    const auto start = StageClock::now();
    PreprocessStats pstats;
    const LidarFrame filtered = preprocessFrame(raw, options.preprocess, &pstats);
    if (filtered.points.empty()) {
      dropFrame(raw.timestamp, "no point left after filtering (" + pstats.summary() + ")");
      return;
    }
    if (extent(filtered) < options.map.voxel_size) {
      // A faulty sensor's burst: every point at one spot is no geometry, and
      // it would be taken for a plane's neighbours.
      dropFrame(raw.timestamp, "its " + std::to_string(filtered.points.size()) + " points lie within " +
                                   fmt(extent(filtered)) + " m of each other");
      return;
    }
    const Eigen::Isometry3d Tbr = window.T_b_r();
    const double t_d = td();
    InsPoseProvider provider(*ins);
    LidarFrame deskewed;
    try {
      deskewed = deskewFrame(filtered, t_end, provider, Tbr, t_d, nullptr, options.deskew_pose_step);
    } catch (const std::out_of_range& e) {
      dropFrame(raw.timestamp, std::string("deskewing failed: ") + e.what());
      return;
    }
    ++stats.frames_processed;
    const double t_imu = t_end + t_d;
    Eigen::Isometry3d T_w_b_now;
    ins->poseAt(t_imu, &T_w_b_now);
    stats.time_preprocess += secondsSince(start);

    if (!window.empty()) {
      WindowKeyframe& last = window.newest();
      if (keyframeDecision(last.t, last.T_w_b(), t_imu, T_w_b_now, options.keyframe) == KeyframeReason::kNone) {
        double seconds = 0.0;
        timed(&seconds, [&] { addToKeyframeMap(last, deskewed, T_w_b_now, Tbr, t_d); });
        stats.time_map_insert += seconds;
        return;
      }
    }
    createKeyframe(deskewed, t_imu, start);
  }

  // A non-keyframe goes into the newest keyframe's map with INS poses (the INS
  // was re-propagated from that keyframe's optimized state). The keyframe
  // block is exact at t_d_ref; with the current t_d its LiDAR frame was taken
  // dt later (lidar/keyframe_motion.h), so the frame is placed relative to
  // that moved pose.
  static void addToKeyframeMap(WindowKeyframe& last, const LidarFrame& deskewed, const Eigen::Isometry3d& T_w_b_now,
                               const Eigen::Isometry3d& Tbr, double t_d) {
    const Eigen::Isometry3d T_w_rk = delayPose(last.T_w_b(), last.motion, t_d) * Tbr;
    last.map->addFrame(deskewed, T_w_rk.inverse() * (T_w_b_now * Tbr));
  }

  // ---------------------------------------------------------------- keyframes
  // The new keyframe's front-end part: its INS state, frozen motion, map and
  // query points; the previous keyframe's map is built now (it is complete).
  WindowKeyframe makeKeyframe(const LidarFrame& deskewed, const NavState& s, KeyframeTiming* timing) {
    WindowKeyframe k;
    k.id = next_keyframe_id++;
    k.t = s.t;
    k.motion.v_w = s.v_w;
    k.motion.omega_b = angularRateAt(s.t, s.bg);
    k.motion.t_d_ref = td();
    timing->keyframe = k.id;
    timing->t = s.t;
    timed(&timing->map_update, [&] {
      k.map = std::make_unique<KeyframeMap>(options.map);
      k.map->addFrame(deskewed, Eigen::Isometry3d::Identity());
      k.query_points = selectQueryPoints(deskewed, options.query);
      if (!window.empty()) window.newest().map->build();
    });
    return k;
  }

  void createKeyframe(const LidarFrame& deskewed, double t_imu, StageClock::time_point start) {
    KeyframeTiming timing;
    NavState s;
    ins->stateAt(t_imu, &s);
    s.t = t_imu;
    WindowKeyframe k = makeKeyframe(deskewed, s, &timing);
    const std::vector<ImuSample> imu =
        window.empty() ? std::vector<ImuSample>() : imu_buffer.between(window.newest().t, t_imu);
    window.addKeyframe(std::move(k), s, imu);
    ++stats.keyframes;

    if (window.size() >= 2) record(solver.solve(window), &timing);
    if (window.isOverfull()) {
      emitKeyframe(timed(&timing.marginalization, [&] { return window.marginalizeOldest(); }));
    }
    repropagateIns();
    emitCalibration();
    timing.total = secondsSince(start);
    stats.time_keyframe += timing.total;
    stats.time_state_estimation += timing.association + timing.first_solve + timing.outlier_culling +
                                   timing.second_solve + timing.marginalization;
    if (timing_callback) {
      timing_callback(timing);
    } else {
      timings.push_back(timing);
    }
  }

  // The solve's figures into the keyframe's timing; its events out.
  void record(const WindowSolveOutcome& o, KeyframeTiming* timing) {
    timing->association = o.association;
    timing->first_solve = o.first_solve;
    timing->outlier_culling = o.outlier_culling;
    timing->second_solve = o.second_solve;
    timing->first_iterations = o.first_iterations;
    timing->second_iterations = o.second_iterations;
    timing->first_termination = o.first_termination;
    timing->second_termination = o.second_termination;
    ++stats.solved_windows;
    const TerminationReason last =
        o.second_termination != TerminationReason::kNotRun ? o.second_termination : o.first_termination;
    if (!o.rejected && isConverged(last)) ++stats.converged_windows;
    if (isConverged(o.first_termination)) ++stats.first_step_converged_windows;
    timing->lidar_factors = o.lidar_factors;
    timing->held_calibration_directions = o.held_calibration_directions;
    timing->culled_factors = o.culled_factors;
    for (const EstimatorEvent& e : o.events) {
      switch (e.kind) {
        case EventKind::kFewConstraints: ++stats.few_constraint_windows; break;
        case EventKind::kDegenerate: ++stats.degenerate_windows; break;
        case EventKind::kSolveRejected: ++stats.rejected_solves; break;
        case EventKind::kTimeDelayReset: ++stats.time_delay_resets; break;
        default: break;
      }
      events.emit(e);
    }
  }

  // The INS continues from the newest optimized state.
  void repropagateIns() {
    const WindowKeyframe& newest = window.newest();
    try {
      ins->resetState(newest.state());
    } catch (const std::out_of_range& e) {
      emit(EventKind::kSolveRejected, newest.t, std::string("INS re-propagation impossible: ") + e.what());
    }
  }

  void emitCalibration() { calibrations.emit(window.calibration(window.newest().t)); }

  void finish() {
    const auto start = StageClock::now();
    processPendingFrames();
    endWindow();
    stats.time_total += secondsSince(start);
  }
};

Estimator::Estimator(const EstimatorOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Estimator::~Estimator() = default;

void Estimator::addImu(const ImuSample& sample) { impl_->addImu(sample); }
void Estimator::addLidarFrame(const LidarFrame& frame) { impl_->addLidarFrame(frame); }
void Estimator::finish() { impl_->finish(); }

void Estimator::setRealtimeCallback(std::function<void(const RealtimePose&)> callback) {
  impl_->realtime.setCallback(std::move(callback));
}
void Estimator::setKeyframeCallback(std::function<void(const KeyframeEstimate&)> callback) {
  impl_->keyframes.setCallback(std::move(callback));
}
void Estimator::setCalibrationCallback(std::function<void(const CalibrationEstimate&)> callback) {
  impl_->calibrations.setCallback(std::move(callback));
}
void Estimator::setEventCallback(std::function<void(const EstimatorEvent&)> callback) {
  impl_->events.setCallback(std::move(callback));
}
void Estimator::setKeyframeTimingCallback(std::function<void(const KeyframeTiming&)> callback) {
  impl_->timing_callback = std::move(callback);
}

std::vector<RealtimePose> Estimator::takeRealtimePoses() { return impl_->realtime.take(); }
std::vector<KeyframeEstimate> Estimator::takeKeyframes() { return impl_->keyframes.take(); }
std::vector<CalibrationEstimate> Estimator::takeCalibrations() { return impl_->calibrations.take(); }
std::vector<EstimatorEvent> Estimator::takeEvents() { return impl_->events.take(); }

bool Estimator::isInitialized() const { return impl_->initialized; }
bool Estimator::latestPose(RealtimePose* pose) const {
  if (!impl_->has_latest_pose) return false;
  *pose = impl_->latest_pose;
  return true;
}
bool Estimator::initialBiasPrior(BiasPrior* prior) const {
  if (!impl_->initialized) return false;
  *prior = impl_->bias_prior;
  return true;
}
CalibrationEstimate Estimator::calibration() const {
  return impl_->window.calibration(impl_->window.empty() ? 0.0 : impl_->window.newest().t);
}
const EstimatorOptions& Estimator::options() const { return impl_->options; }
const EstimatorStatistics& Estimator::statistics() const { return impl_->stats; }
const std::vector<KeyframeTiming>& Estimator::keyframeTimings() const { return impl_->timings; }

}  // namespace balins
