// The LiDAR constraints of one window solve (paper IV.C-IV.E; FF-LINS star):
// the newest keyframe's query points are associated with every other
// keyframe map of the window, and turned into factors of the chosen model
// and formulation. Internal to core/ (not part of the public API).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/estimator_options.h"
#include "lidar/f2f_association.h"
#include "lidar/keyframe_motion.h"
#include "lidar/pose_provider.h"
#include "lidar/same_plane_association.h"
#include "solver/factor.h"
#include "solver/parameter_block.h"

namespace balins {

// One keyframe as the association sees it.
struct ConstraintKeyframe {
  int id = -1;
  const KeyframeMap* map = nullptr;  // null for the newest keyframe
  ParameterBlock* pose = nullptr;    // [p_w_b, q_w_b]
  KeyframeMotion motion;
};

// A factor and its blocks, ready for Problem::addFactor.
struct LidarConstraint {
  std::shared_ptr<const Factor> factor;
  std::vector<ParameterBlock*> blocks;
  // Index into blocks of the newest keyframe's pose; -1 when the factor does
  // not touch it (a plane landmark's point of an older keyframe).
  int newest_block = 0;
  // BaFormulation::kPlaneLandmarks: the index of its plane in
  // LidarConstraints::planes (its last block); -1 otherwise.
  int plane = -1;
};

struct LidarConstraints {
  std::vector<LidarConstraint> factors;
  // The plane landmark blocks (eliminated), to add to the problem before the
  // factors; empty for the other formulations and models.
  std::vector<std::shared_ptr<ParameterBlock>> planes;
  // Measurements: same-plane clusters for BA-LINS, associations for FF-LINS.
  int numMeasurements() const { return static_cast<int>(planes.empty() ? factors.size() : planes.size()); }
};

struct LidarConstraintStats {
  F2FStats f2f;
  SamePlaneStats same_plane;
  bool used_point_to_plane = false;  // FF-LINS model, or the BA warm-up
  int degenerate_landmarks = 0;      // clusters whose plane could not be fitted at the current states
};

// keyframes: the window, newest LAST. extrinsic: [p_b_r, q_b_r]; time_delay: t_d.
LidarConstraints buildLidarConstraints(const std::vector<ConstraintKeyframe>& keyframes,
                                       const std::vector<Eigen::Vector3d>& query_points_r, ParameterBlock* extrinsic,
                                       ParameterBlock* time_delay, const EstimatorOptions& options,
                                       LidarConstraintStats* stats);

// The plane-point BA factor's options for a formulation: options.ba with the
// second-order term on for kThicknessCurvature.
PlanePointBaOptions baFactorOptions(const EstimatorOptions& options);

// Whitened LiDAR information of the newest pose, at the current values, with
// every other block held: the sum of J^T J (plus a factor's curvature term)
// over the factors that touch it; for plane landmarks, each cluster's
// information on [newest pose, plane] with its plane eliminated (Schur
// complement), since a plane fitted to the points constrains nothing by itself.
Eigen::Matrix<double, 6, 6> newestPoseInformation(const LidarConstraints& constraints);

// What newestPoseInformation's position block would hold along a direction
// u that the scene does not constrain at all, from the noise of the fitted
// plane landmarks' normals alone: E[(n_hat^T u)^2] / sigma^2 = u^T F u with
// F = sum over the newest keyframe's points of B Cov(dtheta) B^T / sigma^2
// (B: the normal's tangent basis, Cov(dtheta): its tilt covariance from the
// cluster's points with the poses held). Zero for the other formulations.
Eigen::Matrix3d newestPositionNoiseFloor(const LidarConstraints& constraints);

// Smallest / largest eigenvalue of the position (first) and attitude (second)
// 3x3 blocks of a 6x6 information matrix; 0 for a zero block.
Eigen::Vector2d degeneracyRatios(const Eigen::Matrix<double, 6, 6>& information);

}  // namespace balins
