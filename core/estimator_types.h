// Outputs of the estimator (core/estimator.h). Frames and units as in
// docs/design.md: w is gravity-aligned (z up), its origin and yaw are
// those of the IMU at the end of the still period; b is the IMU body; r the
// LiDAR. Times are IMU-clock seconds.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "solver/levenberg_marquardt.h"

namespace balins {

// The causal pose at IMU rate: the INS mechanization from the newest
// optimized keyframe state (what a robot controller would use).
struct RealtimePose {
  double t = 0.0;                                            // s, IMU clock
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();           // m
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();             // m/s
};

// A keyframe state as it leaves the sliding window (marginalized, or
// flushed by finish()): the best fixed-lag estimate.
struct KeyframeEstimate {
  int id = 0;                                                // keyframe counter (0 = first)
  double t = 0.0;                                            // s, IMU clock (LiDAR frame end + t_d_ref)
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();              // rad/s
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();              // m/s^2
};

// The extrinsic and t_d after a window solve.
struct CalibrationEstimate {
  double t = 0.0;                                            // s, time of the newest keyframe
  Eigen::Vector3d p_b_r = Eigen::Vector3d::Zero();           // m
  Eigen::Quaterniond q_b_r = Eigen::Quaterniond::Identity();
  double time_delay = 0.0;                                   // s, t_imu = t_lidar + t_d
  bool extrinsic_free = false;  // estimated in this solve (else held)
  bool time_delay_free = false;
};

// The first keyframe's bias prior: its mean is the static initialization's
// estimate (gyro bias, accelerometer bias along gravity), its std per axis
// the resolved PriorOptions (estimator_options.h initialBiasStds).
struct BiasPrior {
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();  // rad/s
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();  // m/s^2
  double gyro_std = 0.0;                         // rad/s
  double accel_std = 0.0;                        // m/s^2
};

// Something the user should know about; never silent.
enum class EventKind {
  kInitialized,        // static initialization finished
  kInitWaiting,        // initialization could not finish yet (message says why)
  kFrameDropped,       // LiDAR frame not used (before initialization, no IMU, empty after filtering)
  kFewConstraints,     // too few LiDAR constraints: the window was solved on IMU and priors
  kDegenerate,         // LiDAR constraints degenerate along some direction (corridor)
  kSolveRejected,      // diverging / failed solve: states restored to the INS prior
  kTimeDelayReset,     // |t_d| beyond the reset threshold: t_d set to 0
  kImuGap,             // IMU samples missing for longer than imu_max_gap: bridged (or initialization restarted)
  kLidarGap,           // no LiDAR frame for longer than failure.max_lidar_gap: the INS alone carried the state
  kReinitialized,      // IMU samples missing for longer than imu_max_bridged_gap: the window ended, the estimator
                       // restarted from the last state carried across the gap with its uncertainty grown
};
const char* toString(EventKind kind);

struct EstimatorEvent {
  EventKind kind = EventKind::kInitialized;
  double t = 0.0;  // s, IMU clock (or LiDAR clock for a dropped frame)
  std::string message;
};

// Wall-clock time of each stage for one keyframe (s).
struct KeyframeTiming {
  int keyframe = 0;
  double t = 0.0;
  double map_update = 0.0;      // building the previous keyframe's map, query points
  double association = 0.0;     // F2F + same-plane association, factor construction
  double first_solve = 0.0;
  double outlier_culling = 0.0;
  double second_solve = 0.0;
  double marginalization = 0.0;
  double total = 0.0;           // the whole keyframe step (also frame preprocessing)
  int first_iterations = 0;
  int second_iterations = 0;
  // How each LM step ended (kNotRun: no solve, or the step was skipped);
  // a window converged when its last step ended on a tolerance.
  TerminationReason first_termination = TerminationReason::kNotRun;
  TerminationReason second_termination = TerminationReason::kNotRun;
  int held_calibration_directions = 0;  // of the free extrinsic and t_d, held as unobserved in this solve (0..7)
  int lidar_factors = 0;        // after culling
  int culled_factors = 0;
};

// Running totals (s) over all frames.
struct EstimatorStatistics {
  int imu_samples = 0;
  int frames_received = 0;
  int frames_processed = 0;
  int frames_dropped = 0;
  int keyframes = 0;
  int solved_windows = 0;               // window solves (every keyframe after the first)
  int converged_windows = 0;            // ... whose last LM step ended on a tolerance, before its iteration cap
  int first_step_converged_windows = 0; // ... whose first step did (before the outlier culling)
  int degenerate_windows = 0;
  int few_constraint_windows = 0;
  int rejected_solves = 0;
  int time_delay_resets = 0;
  double time_preprocess = 0.0;   // range filter + deskew of every frame
  double time_map_insert = 0.0;   // non-keyframe insertion into the keyframe map
  double time_keyframe = 0.0;     // sum of KeyframeTiming::total
  double time_state_estimation = 0.0;  // association + solves + culling + marginalization
  double time_total = 0.0;        // everything spent inside addImu / addLidarFrame / finish
};

}  // namespace balins
