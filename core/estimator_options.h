// Options of the BA-LINS estimator (core/estimator.h): plain structs with
// documented defaults, usable without YAML. Defaults are FF-LINS's published
// values (docs/design.md, "FF-LINS defaults") unless a field says otherwise; units
// are SI (m, s, rad) except where the field name says deg.
//
// core/estimator_config.h reads and writes the same fields as YAML.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/gravity.h"
#include "imu/imu_noise.h"
#include "imu/static_init.h"
#include "lidar/f2f_association.h"
#include "lidar/keyframe_map.h"
#include "lidar/keyframe_selector.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/preprocess.h"
#include "lidar/same_plane_association.h"

namespace balins {

// The LiDAR measurement model (paper Table IV / VI).
enum class MeasurementModel {
  kBaLins,  // plane-point BA (paper IV.D, eqs. 8-14): one factor per same-plane point set
  kFfLins,  // point-to-plane (FF-LINS): one factor per F2F association
};
const char* toString(MeasurementModel model);
MeasurementModel parseMeasurementModel(const std::string& name);  // "ba_lins" | "ff_lins"

// How BA-LINS turns a same-plane measurement into residuals
// (docs/design.md, "The plane-point BA formulations").
enum class BaFormulation {
  // The paper's residual, the plane thickness Gamma / sigma_Gamma (eqs.
  // 9-10), one per cluster, Gauss-Newton (J^T J, eqs. 11-13).
  kThickness,
  // The same residual with its second-order curvature r d2r (projected
  // onto the PSD cone) added to the solver's H: the cost's true Hessian.
  // Needs the total-least-squares fit.
  kThicknessCurvature,
  // One residual per point, eps_i / sigma_eps, with the cluster's plane as
  // a 3-dof landmark eliminated by the Schur complement: the
  // maximum-likelihood cost of Gaussian point noise (N Gamma / sigma^2).
  kPlaneLandmarks,
};
const char* toString(BaFormulation formulation);

// LiDAR-IMU extrinsic T_b_r and time delay t_d (t_imu = t_lidar + t_d).
struct CalibrationOptions {
  Eigen::Vector3d p_b_r = Eigen::Vector3d::Zero();            // m, initial guess: LiDAR origin in b
  Eigen::Quaterniond q_b_r = Eigen::Quaterniond::Identity();  // initial guess R_b_r
  double time_delay = 0.0;                                    // s, initial guess of t_d
  bool estimate_extrinsic = true;   // online extrinsic estimation (FF-LINS: on)
  bool estimate_time_delay = true;  // online t_d estimation (FF-LINS: on)
  // Gating rules of FF-LINS: both held constant until the window is full;
  // t_d held while the newest keyframe is slower than td_min_speed (the
  // delay is unobservable at low speed); t_d reset to 0 when |t_d| exceeds
  // td_reset_threshold.
  bool hold_until_window_full = true;
  double td_min_speed = 1.0;         // m/s
  // A block that waits on those rules is a constant of the solve and of the
  // marginalization (false), or a variable that the solve holds and the
  // marginalization keeps, with its correlation to the states (true:
  // FF-LINS's marginalization, which linearizes every factor in the
  // calibration). As a constant, the kept states take up a wrong guess (a
  // t_d 5 ms off moves every kept pose by 5 ms of motion) and the prior
  // holds them there once the block is released: BA-LINS's t_d then
  // converges slowly. Measured (docs/measurements.md, "Online
  // calibration"): true halves the ATE of square_handheld_01 and makes
  // campus_handheld_imu_01 diverge in its degenerate stretch, so false.
  bool marginalize_waiting = false;
  double td_reset_threshold = 0.2;   // s
  double extrinsic_prior_position_std = 0.1;  // m, prior about the initial guess (FF-LINS)
  double extrinsic_prior_rotation_std_deg = 1.0;  // deg (FF-LINS)
  // Observability gating (core/calibration_observability.h): in each solve,
  // a direction of the free calibration (extrinsic, t_d) is estimated only
  // where the window's LiDAR and IMU factors constrain it at least
  // min_information_ratio times better than the guess is known (the
  // extrinsic prior's stds and time_delay_guess_std), or at least as well
  // as the guess while the step they ask along it is significant (its
  // chi-square >= correction_chi2: the guess is wrong there by more than
  // the data's noise); the others are held at their current value for the
  // solve. min_information_ratio 0: no test (FF-LINS).
  // Why that strict: an extrinsic pitch or roll error tilts the LiDAR
  // odometry against gravity (on 200 m, 0.06 deg is 0.2 m of vertical
  // drift), and a ground robot's data determine them only through its
  // accelerations; moved on noise they cost accuracy that a correct guess
  // had (docs/measurements.md, "Online calibration").
  double min_information_ratio = 100.0;  // 100: to a tenth of the guess's std
  double correction_chi2 = 9.0;          // 3 sigma
  // s: how well the t_d guess is known. Only the gating uses it: t_d has no
  // prior (as in FF-LINS).
  double time_delay_guess_std = 0.01;
  // Random walk of the calibration in the marginalization prior
  // (core/calibration_random_walk.h): the prior forgets calibration evidence
  // at these rates, so that an estimate locked in by early, poorly excited
  // windows could still move. 0 (the default, as FF-LINS): a walk lets a
  // weakly observable direction wander on noise (docs/measurements.md,
  // "Online calibration").
  double extrinsic_random_walk_position = 0.0;      // m / sqrt(s)
  double extrinsic_random_walk_rotation_deg = 0.0;  // deg / sqrt(s)
  double time_delay_random_walk = 0.0;              // s / sqrt(s)
};

// Priors of the first keyframe (FF-LINS static initialization) and the soft
// bounds on the newest keyframe's biases.
struct PriorOptions {
  double position_std = 0.1;      // m
  double attitude_std_deg = 0.1;  // deg (roll, pitch and yaw)
  double velocity_std = 0.1;      // m/s
  // The first keyframe's bias priors, about the static initialization's
  // estimate (initialBiasStds() resolves the defaults):
  //  - gyro: the still period measures the gyro bias, so the prior is that
  //    estimate's uncertainty; <= 0: the in-run bias std of imu_noise;
  //  - accelerometer: only the component along gravity shows while still,
  //    the others start at 0, so the prior must allow where a bias starts:
  //    <= 0: the datasheet's turn-on figure of imu_noise (at least the
  //    in-run std), or kUnstatedAccelTurnOnBiasMg when it states none. The
  //    in-run std (FF-LINS's choice) would put a typical turn-on bias tens
  //    of sigmas away, where only strong LiDAR information can move it.
  double gyro_bias_std = 0.0;     // rad/s
  double accel_bias_std = 0.0;    // m/s^2
  // Soft bounds: a zero-mean prior of this std on the newest biases (FF-LINS:
  // 7200 deg/h and 20000 mGal), so that a bias can never run away.
  double gyro_bias_bound_deg_h = 7200.0;
  double accel_bias_bound_mgal = 20000.0;
};

// Two-step optimization of the window (FF-LINS): first_iterations LM
// iterations, removal of every LiDAR residual whose whitened |r|^2 exceeds
// outlier_chi2 (chi-square 1 dof, 95 %), then second_iterations more.
struct OptimizationOptions {
  int first_iterations = 5;
  int second_iterations = 10;
  bool cull_outliers = true;
  double outlier_chi2 = 3.841;
  double huber_delta = 1.0;     // Huber threshold on the whitened LiDAR residual
  // Each LM step stops once a trial step changes the cost by less than
  // this (cost units: 1/2 chi^2 of the whitened residuals), i.e. once the
  // estimate moves by less than about sqrt(2 x 0.01) = 0.14 of its
  // standard deviation per iteration: well below its uncertainty (relative
  // 1e-6 as well, Ceres's default, for large costs). Under Huber's
  // first-order weights the steps shrink only geometrically (about 0.4x
  // per iteration on BA-LINS windows, whose whitened residuals reach the
  // loss's outer zone), so 1e-3 took another three iterations for moves of
  // a few hundredths of a std. The iteration counts above are caps; a step
  // that reaches them has not converged.
  double min_cost_change = 0.01;
  // LM's first damping factor (SolverOptions::initial_lambda). A window
  // starts from the last solution and the INS prediction of the newest
  // keyframe, where Gauss-Newton steps are good from the first iteration
  // (gain ratio near 1). Ceres's 1e-4 there damps the weakly observed
  // directions (velocity, biases, calibration) for several iterations, as
  // lambda H_ii of the strongly observed coordinates they couple to dwarfs
  // their curvature, and lambda falls only 3x per step; LM raises it again
  // on a step that fails.
  double initial_lambda = 1e-7;
  // Curvature of residuals in the robust loss's outer zone: the exact
  // Triggs correction from the iteration whose step lowered the cost by
  // less than this fraction (solver/levenberg_marquardt.h
  // exact_robust_curvature_below); 0: the first-order weight throughout.
  double exact_robust_curvature_below = 0.0;
  int num_threads = 1;          // threads of the window solve (Hessian assembly, F2F association); 1: none started
  // Marginalization prior with first-estimate Jacobians (basalt) instead of
  // FF-LINS's fixed-J prior without them.
  bool first_estimate_jacobians = false;
  // Plane landmarks marginalized with the oldest keyframe enter the prior
  // whole (false), or with only what its points add (true; core/
  // sliding_window.cpp marginalizeOldest). Whole counts twice the
  // information of the kept keyframes' points that the next solves measure
  // again; subtracting it drops also what they will not measure again (a
  // plane that leaves the view). Measured: true helps the handheld
  // sequences and the calibration's convergence, costs the robot sequences
  // more (docs/measurements.md, "Online calibration").
  bool subtract_remeasured_planes = false;
};

// Failure detection: detected, reported, and the estimator keeps going.
struct FailureOptions {
  // A window whose new LiDAR constraints number fewer than this is solved
  // on the IMU and priors only (its LiDAR factors are dropped).
  int min_lidar_constraints = 10;
  // Degeneracy of the newest pose: eigenvalues of the 6x6 LiDAR information
  // of the newest pose (whitened J^T J). Degenerate when the smallest
  // eigenvalue of the position (or attitude) 3x3 block is below this ratio
  // of its largest (a corridor constrains no motion along its axis).
  double degeneracy_eigen_ratio = 1e-3;
  // The LiDAR factors' information along a degenerate position direction
  // (eigenvalue below degeneracy_eigen_ratio of the strongest) is removed
  // (core/degeneracy_projection.h), so that the IMU alone carries it.
  // Measured (docs/measurements.md, "Degenerate scenes"): it keeps the
  // corridor sequence from running away (BA-LINS 248 m -> 62 m ATE) but
  // costs BA-LINS on the other sequences, whose degenerate windows have a
  // weak direction that the data do constrain, so false: only reported.
  bool project_degenerate_directions = false;
  // A solve is rejected (states restored to the INS prior) when the newest
  // pose moved more than this from the INS prediction, or any value is
  // non-finite, or the newest speed exceeds max_speed.
  double max_position_correction = 5.0;  // m
  double max_rotation_correction_deg = 30.0;
  double max_speed = 100.0;              // m/s
  // Frames waiting for IMU data: a frame older than this behind the newest
  // IMU sample that still cannot be processed is dropped (and reported).
  double max_frame_wait = 2.0;           // s
  // A LiDAR frame more than this after the previous one ends an outage
  // (event lidar_gap): the INS alone carried the state across it.
  double max_lidar_gap = 1.0;            // s
};

struct EstimatorOptions {
  // ---- IMU
  ImuNoiseDatasheet imu_noise;         // datasheet units (imu/imu_noise.h); default: Robot ADIS16465
  GravityOptions gravity;              // default 9.80665 m/s^2
  EarthRotationOptions earth_rotation; // default off (FF-LINS)
  // FF-LINS stillness detection (gravity is taken from `gravity`). A still
  // IMU reads its turn-on biases: the tests |mean gyro| < gyro_mean_max and
  // ||mean f| - g| < accel_norm_tolerance allow 3 turn-on sigmas of
  // imu_noise beyond these values (a BMI088's 1 deg/s zero-rate offset
  // would otherwise fail 2 deg/s in one part of twenty).
  StaticInitOptions initialization;
  double imu_max_gap = 0.05;           // s, a larger gap between IMU samples is bridged or an error
  // s, a gap between imu_max_gap and this is bridged (event imu_gap): the
  // INS and the preintegration integrate across it, with the covariance of
  // the missing rates added (ImuSample::bridged_*_std); a longer gap ends
  // the window and restarts from the state carried across it, its priors
  // grown for the gap (event reinitialized). 0.5 s: a driver that drops samples for a moment, not a
  // sensor that stopped; a dropped 0.5 s at 1 m/s^2 of unknown acceleration
  // is 12 cm, which the LiDAR factors still pull back.
  double imu_max_bridged_gap = 0.5;
  double imu_buffer_duration = 5.0;    // s of IMU history kept for deskewing and re-propagation
  double reintegration_sigma = 6.0;    // preintegration re-integrated when a bias moved more (bias stds)
  // ---- LiDAR front end
  PreprocessOptions preprocess;        // range 1..250 m
  // s, deskewing interpolates the INS poses on a grid of this step instead of
  // one INS query per point time (lidar/deskew.h: error |d omega/dt| h^2 / 8,
  // 1.3e-6 rad at 1 ms and 10 rad/s^2); 0: exact query per point.
  double deskew_pose_step = 0.001;
  KeyframeOptions keyframe;            // 0.475 s, 0.4 m, 10 deg
  KeyframeMapOptions map;              // 0.5 m voxels
  QueryPointOptions query;             // every 10th point, 0.5 m voxels
  F2FAssociationOptions association;   // 5 neighbours, plane checks
  SamePlaneOptions same_plane;         // nearest, adaptive covariance (paper)
  // Plane-point BA factor: paper's Jacobian (eqs. 11-13) with the
  // total-least-squares plane fit, for which that Jacobian is the exact
  // gradient (envelope theorem, docs/design.md). With FF-LINS's algebraic
  // fit the paper's Jacobian is inexact (docs/measurements.md, "Plane fit of
  // the thickness residual"); plane_fit: algebraic + jacobian:
  // with_plane_terms is Table VI's "with the tiny terms" variant.
  PlanePointBaOptions ba;              // its second_order_curvature is set by `formulation`, never directly
  BaFormulation formulation = BaFormulation::kPlaneLandmarks;
  // ---- measurement model and back end
  MeasurementModel model = MeasurementModel::kBaLins;
  double point_to_plane_sigma = 0.1;   // m, FF-LINS point-to-plane whitening
  // A plane-point BA measurement needs same_plane.min_points keyframes; while
  // the window has fewer, BA-LINS uses point-to-plane factors (true) or the
  // IMU alone (false).
  bool ba_point_to_plane_warmup = true;
  int window_size = 10;                // keyframes kept after marginalization
  OptimizationOptions optimization;
  CalibrationOptions calibration;
  PriorOptions priors;
  FailureOptions failure;
};

// Throws std::invalid_argument naming the field when an option is out of range.
void validate(const EstimatorOptions& options);

// A MEMS-class accelerometer turn-on bias (1 sigma), for an IMU whose
// datasheet figure is not given: tactical-grade parts state 1-5 mg,
// consumer MEMS parts 20-60 mg.
constexpr double kUnstatedAccelTurnOnBiasMg = 10.0;

// The initial bias prior stds (rad/s, m/s^2) that PriorOptions resolves to.
struct BiasStds {
  double gyro = 0.0;
  double accel = 0.0;
};
BiasStds initialBiasStds(const EstimatorOptions& options);

}  // namespace balins
