// Which directions of the LiDAR-IMU calibration (extrinsic and t_d) a
// window's data observe.
//
// Why: the calibration is not observable in every direction from every
// motion. On planar robot motion (rotation about the vertical only) the
// lever arm along the rotation axis is not observable at all; at constant
// velocity a time delay t_d moves every LiDAR pose by v t_d along the track,
// as a lever arm along the direction of travel does, so the two trade off
// until the speed or the heading changes; while driving straight the lever
// arm is not observable in any direction. Early windows often see only
// that. An estimator that frees those directions moves them on noise,
// model errors and linearization errors, and the marginalization prior then
// keeps the wrong value as if it were evidence: the estimate walks away
// from a correct start. Here a direction is estimated in a window only when
// the window's data constrain it better than the uncertainty of the guess
// does; the others are held at their current value for that solve.
//
// The information is the Gauss-Newton Hessian of the window's own
// measurements (its LiDAR and preintegration factors), with every other
// block marginalized out (Schur complement, pseudo-inverse), so a direction
// that trades off against the states, or one calibration parameter against
// another, counts for what it adds beyond them. The priors stay out: the
// first keyframe's pose prior and the marginalization prior fix the
// trajectory's unobservable position and yaw (the gauge), and a lever arm
// along the rotation axis moves the LiDAR poses exactly as a shift of the
// whole trajectory does; with the priors in, the gauge's information (which
// the marginalization prior also inflates over time, being linearized at
// changing states) would pass for evidence about it. The information is
// expressed in units of the guess's uncertainty (its stds set the scale
// between metres, radians and seconds): eigenvalue 1 = as informative as
// the guess.
// Internal to core/.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "solver/problem.h"

namespace balins {

// What the window's measurements say about the calibration: their
// information about it and the Gauss-Newton step they ask of it, both with
// every other block optimized out (Schur complement):
//   information * step = rhs.
struct CalibrationEvidence {
  Eigen::MatrixXd information;
  Eigen::VectorXd rhs;
};

// The evidence about `targets` (their tangents stacked in that order) from
// the factors `measurements` of `problem`, the other non-fixed blocks they
// touch marginalized, at the current values. Every target must be a
// non-fixed block touched by them. Returns false (evidence untouched) if a
// factor cannot be evaluated or a target is missing.
bool calibrationEvidence(const Problem& problem, const std::vector<FactorId>& measurements,
                         const std::vector<const ParameterBlock*>& targets, CalibrationEvidence* evidence);

// When a direction counts as observed, in units of the guess's
// uncertainty (eigenvalues of S I S, S = diag(stds)):
//  - its information ratio is at least min_ratio (the window determines it
//    well on its own), or
//  - its ratio is at least 1 and the step the window asks along it is
//    significant: chi-square (1 dof) of the step >= correction_chi2. Where
//    the current value is right, the window's step is noise, and a weakly
//    observed direction stays put; where the guess is wrong by more than
//    the data's noise, the data move it.
struct ObservabilityRule {
  double min_ratio = 100.0;
  double correction_chi2 = 9.0;
};

// The directions to hold: for each unobserved eigenvector v of S I S, the
// row v^T S^-1, so that (row . dx) is the move of the tangent dx along v in
// guess sigmas. No rows: all observed.
Eigen::MatrixXd heldDirectionRows(const CalibrationEvidence& evidence, const Eigen::VectorXd& stds,
                                  const ObservabilityRule& rule);


}  // namespace balins
