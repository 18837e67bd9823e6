// The BA-LINS estimator: the public C++ API of balins (paper III-IV, Figs. 1-2,
// on the INS-centric structure of FF-LINS).
//
// Pipeline (docs/design.md, "Estimator"):
//   IMU samples -> static initialization (gyro bias, roll, pitch) -> INS
//   mechanization at IMU rate -> each LiDAR frame: range / tag filters,
//   deskew to the frame end with INS poses at (point time + t_d), keyframe
//   decision on the INS prior -> non-keyframes go into the current keyframe's
//   map -> on a keyframe: the previous map is built, the new keyframe's query
//   points are associated with every map in the window, LiDAR factors
//   (plane-point BA or point-to-plane) join the preintegration factors and
//   the marginalization prior, two-step LM with outlier culling, then the
//   oldest keyframe is marginalized when the window exceeds window_size, and
//   the INS is re-propagated from the newest optimized state.
//
// Usage (no YAML, no files needed):
//   balins::EstimatorOptions options;            // FF-LINS defaults
//   options.calibration.p_b_r = ...;             // extrinsic guess
//   balins::Estimator estimator(options);
//   estimator.setRealtimeCallback([](const balins::RealtimePose& p) { ... });
//   for each IMU sample:  estimator.addImu(sample);        // SI units, IMU clock
//   for each LiDAR frame: estimator.addLidarFrame(frame);  // LiDAR clock
//   estimator.finish();                          // flushes the window's states
//
// Inputs:
//   ImuSample: t in s (IMU clock, strictly increasing, gaps <= imu_max_gap;
//     a gap up to imu_max_bridged_gap is bridged with a kImuGap event, a
//     longer one ends the window and restarts the estimator from the state
//     carried across it with its uncertainty grown, a kReinitialized event),
//     gyro in rad/s and specific force in m/s^2, in the IMU frame b (any
//     right-handed axes). Convert units before (imu/imu_input.h toSiUnits).
//   LidarFrame: timestamp = the frame's start time on the LiDAR clock, points
//     in the LiDAR frame r with per-point time offsets (s); frames in time
//     order (a duplicate, one that goes back in time or one with a
//     non-finite timestamp is dropped with a kFrameDropped event; a frame
//     after an outage longer than failure.max_lidar_gap gives kLidarGap). A
//     frame is processed once the IMU covers its end time + t_d, so frames
//     and samples may arrive in any interleaving.
// Outputs (IMU clock, world frame w: gravity-aligned z up, origin and yaw of
// the IMU at initialization):
//   - RealtimePose for every IMU sample after initialization (callback or
//     takeRealtimePoses());
//   - KeyframeEstimate when a keyframe leaves the window (marginalized, or
//     flushed by finish());
//   - CalibrationEstimate after every window solve;
//   - EstimatorEvent for initialization, dropped frames, degenerate or
//     too-weak windows, rejected solves, t_d resets, bridged IMU gaps,
//     restarts after longer IMU gaps, LiDAR outages.
// Each output goes to its callback if one is set, otherwise into a queue that
// the take*() methods empty. Callbacks run synchronously inside addImu /
// addLidarFrame / finish, on the caller's thread.
//
// Thread-safety: an Estimator is NOT thread-safe; call all methods from one
// thread (or serialize them). Different Estimator objects are independent.
// Ownership: the estimator copies every input; outputs are values.
// Errors: bad IMU data (NaN, unordered or duplicated times) throws
// ImuDataError (the estimator is then unchanged); LiDAR frames out of order are dropped (above); points
// with a non-finite
// coordinate or time offset are removed by the preprocessing and counted
// (a frame left empty is dropped with a kFrameDropped event that gives the
// counts); numerical failures are events, never exceptions, and no NaN
// reaches an output.
// Structure (internal to core/): the front end here (IMU buffer, static
// initialization, INS, deskewing, keyframe decision and maps), the back end
// in core/sliding_window.h (blocks, factors, marginalization) and
// core/window_solver.h (association and the two-step solve).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/estimator_options.h"
#include "core/estimator_types.h"
#include "imu/imu_types.h"
#include "lidar/point_types.h"

namespace balins {

class Estimator {
 public:
  // Throws std::invalid_argument for invalid options (naming the field).
  explicit Estimator(const EstimatorOptions& options = {});
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  void addImu(const ImuSample& sample);
  void addLidarFrame(const LidarFrame& frame);
  // Processes the frames that the IMU data covers and emits the states still
  // in the window as KeyframeEstimates (oldest first). The estimator can be
  // fed further afterwards (the flushed keyframes stay in the window).
  void finish();

  void setRealtimeCallback(std::function<void(const RealtimePose&)> callback);
  void setKeyframeCallback(std::function<void(const KeyframeEstimate&)> callback);
  void setCalibrationCallback(std::function<void(const CalibrationEstimate&)> callback);
  void setEventCallback(std::function<void(const EstimatorEvent&)> callback);
  // Each keyframe's timing, once its step is done. While it is set the
  // timings are not kept for keyframeTimings() (on a long run that history
  // grows with the run).
  void setKeyframeTimingCallback(std::function<void(const KeyframeTiming&)> callback);

  // Poll interface (used when the matching callback is not set).
  std::vector<RealtimePose> takeRealtimePoses();
  std::vector<KeyframeEstimate> takeKeyframes();
  std::vector<CalibrationEstimate> takeCalibrations();
  std::vector<EstimatorEvent> takeEvents();

  bool isInitialized() const;
  // The latest real-time pose; false before initialization.
  bool latestPose(RealtimePose* pose) const;
  // The first keyframe's bias prior; false before initialization.
  bool initialBiasPrior(BiasPrior* prior) const;
  // The current extrinsic and t_d estimates.
  CalibrationEstimate calibration() const;
  const EstimatorOptions& options() const;
  const EstimatorStatistics& statistics() const;
  // One entry per keyframe, in order (none while a timing callback is set).
  const std::vector<KeyframeTiming>& keyframeTimings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace balins
