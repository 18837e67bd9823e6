// Same-plane point association (paper IV.C, Fig. 5) and the measurement
// covariance (paper IV.E).
//
// For a query point q of the newest keyframe n with successful F2F
// associations in the keyframes C (one per keyframe):
//   1. one neighbour per keyframe is picked by its rank among the F2F
//      neighbours sorted by distance to the projected query point (nearest:
//      the paper; second / middle / furthest: Table VI), plus q itself;
//   2. all points go to w with eq. (8): p^w_i = R_w_bi (R_b_r p^ri + p_b_r) + p_w_bi;
//   3. the measurement covariance Sigma^R is eq. (14), 1/(N-1) sum Gamma_i^2
//      over the F2F neighbourhood thicknesses (adaptive), or 2 sigma_eps^4
//      (eq. 7, fixed);
//   4. a plane is fitted and outliers beyond +-3 sigma_eps^w are removed,
//      sigma_eps^w = (Sigma^R / 2)^(1/4) (eq. 7): the worst point first, then
//      refit, until none is left beyond the bound (one-shot culling would let
//      one gross outlier tilt the plane and condemn good points);
//   5. the measurement is kept with at least 5 points, the query point
//      among them (every BA factor then involves the newest keyframe, the
//      star structure of FF-LINS that the marginalization relies on);
//      Sigma^R is recomputed from the keyframes left.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lidar/f2f_association.h"
#include "lidar/plane_fit.h"

namespace balins {

enum class SamePlaneSelection { kNearest, kSecond, kMiddle, kFurthest };
const char* toString(SamePlaneSelection selection);
// Rank (0-based) among num_neighbors sorted neighbours: 0, 1, num_neighbors/2, num_neighbors-1.
int selectionRank(SamePlaneSelection selection, int num_neighbors);

enum class CovarianceMode { kAdaptive, kFixed };
const char* toString(CovarianceMode mode);

struct SamePlaneOptions {
  SamePlaneSelection selection = SamePlaneSelection::kNearest;  // the paper
  CovarianceMode covariance = CovarianceMode::kAdaptive;        // the paper, eq. (14)
  double sigma_eps = 0.02;       // m, fixed mode: Sigma^R = 2 sigma_eps^4 (eq. 7); Table VI: 0.01/0.02/0.05
  double min_sigma_eps = 1e-3;   // m, floor on the adaptive sigma_eps^w (noise-free data would give 0)
  double outlier_sigmas = 3.0;   // cull |eps| > 3 sigma_eps^w
  int min_points = 5;            // a valid measurement needs at least this many points (paper: 5)
};

void validate(const SamePlaneOptions& options);

struct SamePlanePoint {
  int keyframe = -1;  // keyframe id (F2FKeyframe::id, or newest_id for the query point)
  Eigen::Vector3d p_r = Eigen::Vector3d::Zero();  // in that keyframe's LiDAR frame
  double plane_thickness = 0.0;  // Gamma_i of its F2F neighbourhood (0 for the query point)
};

struct SamePlaneMeasurement {
  int query = -1;
  // One point per keyframe; the newest keyframe's query point is LAST.
  std::vector<SamePlanePoint> points;
  double covariance = 0.0;   // Sigma^R, m^4 (eq. 14 or eq. 7)
  double sigma_gamma = 0.0;  // sqrt(Sigma^R), m^2: the factor's whitening
  Plane plane_w;             // fitted plane at association time
  double plane_thickness = 0.0;  // Gamma at association time, m^2
  std::size_t numPoints() const { return points.size(); }
};

struct SamePlaneStats {
  std::size_t queries = 0;             // query points with at least one F2F association
  std::size_t too_few_keyframes = 0;   // fewer than min_points - 1 F2F associations
  std::size_t degenerate_plane = 0;    // plane fit rejected
  std::size_t outliers_removed = 0;    // points culled (all measurements)
  std::size_t query_point_outlier = 0; // rejected: the newest keyframe's point was culled
  std::size_t too_few_after_culling = 0;
  std::size_t accepted = 0;
  std::string summary() const;
};

// Sigma^R by eq. (14) from the F2F thicknesses of the given points (the
// query point, thickness 0, is not part of the sum: N - 1 = number of
// non-newest points).
double adaptiveCovariance(const std::vector<SamePlanePoint>& points, int newest_id);
// Sigma^Gamma = 2 sigma_eps^4 (eq. 7) and its inverse sigma_eps = (Sigma / 2)^(1/4).
double covarianceFromSigmaEps(double sigma_eps);
double sigmaEpsFromCovariance(double covariance);

// sigma_eps, the standard deviation of a point's distance to its plane (m),
// for per-point residuals (plane_landmark_factor.h), from eq. (14)'s data:
// the F2F neighbourhood thicknesses Gamma_i of the measurement's points (all
// but the last, the query point, which has none).
// For K points with independent noise sigma along the normal and their
// total-least-squares plane, K Gamma_K / sigma^2 is the residual sum of a
// 3-parameter fit: chi-square with K - 3 dof to first order in
// sigma / spread, so E[Gamma_K] = (K - 3) / K sigma^2 (K = 5: 0.4 sigma^2) and
//   sigma^2 = K / (K - 3) * mean_i Gamma_i,
// floored by options.min_sigma_eps; options.covariance == kFixed returns
// options.sigma_eps (the fixed mode's point noise, eq. 7).
// The neighbourhood Gamma of f2f_association.h is the ALGEBRAIC fit's
// (A m = -1 about the keyframe's sensor centre), which is never thinner
// than the TLS plane. To second order (h: the sensor's distance from the
// plane, alpha: the incidence angle, lambda: the neighbourhood's in-plane
// scatter eigenvalue along the tilt),
//   Gamma_alg / Gamma_TLS - 1 ~ Gamma (1 / h^2 + tan^2(alpha) / lambda),
// so this sigma is biased high by half that. Measured on random 5-point
// patches (sigma 2 cm, 10 m range; tests/lidar/test_formulation_figures.cpp,
// mean Gamma over its TLS expectation): 0.6 m patches 0.99 / 1.02 / 1.54 at
// 0 / 45 / 75 deg incidence, 1 m patches 0.99 / 1.01 / 1.21 (thin patches,
// small lambda, carry the grazing-incidence excess; the TLS Gamma itself is
// 1-2 % below (K-3)/K sigma^2 on such patches). The formula is checked by
// Monte Carlo in tests/lidar/test_plane_landmark.cpp. num_neighbors: K of
// the F2F association (F2FAssociationOptions::num_neighbors), > 3. Throws
// std::invalid_argument on K <= 3.
double sigmaEpsFromNeighbourhoods(const SamePlaneMeasurement& measurement, int num_neighbors,
                                  const SamePlaneOptions& options);

// How step 4 culls: with the plane fit and the noise model of the residual
// that will carry the measurement, so that the points culled are those its
// residual would reject.
struct SamePlaneCulling {
  PlaneFitMethod method = PlaneFitMethod::kTotalLeastSquares;
  PlaneFitOptions options;
  // false, the paper's rule (thickness residuals, plane_point_ba_factor.h):
  //   every point, the query point too, against outlier_sigmas x
  //   sigma_eps^w of eq. (7) (which is ~0.63 of the points' noise for
  //   5-point neighbourhoods, so 3 "sigmas" cut at ~1.9 sigma).
  // true, the plane-landmark rule (plane_landmark_factor.h): the plane is
  //   fitted to the older keyframes' points, whose states are estimates, and
  //   only those are culled, against outlier_sigmas x the points' noise of
  //   sigmaEpsFromNeighbourhoods (the residual's own sigma). The query point
  //   is placed with the newest keyframe's predicted pose, off by the
  //   prediction's error: the F2F gates have bounded it, and the solve's
  //   culling judges it once the first step has corrected that pose.
  bool landmark_rule = false;
};

// keyframes: the same list given to associateFrameToFrame (their T_w_r must be
// the poses of eq. 8: T_w_b T_b_r; the neighbours are read from their maps);
// newest_id / T_w_rn: the newest keyframe. Throws std::invalid_argument when
// f2f does not fit the query points or the keyframes.
std::vector<SamePlaneMeasurement> associateSamePlanePoints(const F2FResult& f2f,
                                                           const std::vector<Eigen::Vector3d>& query_points_r,
                                                           int newest_id, const Eigen::Isometry3d& T_w_rn,
                                                           const std::vector<F2FKeyframe>& keyframes,
                                                           const SamePlaneOptions& options,
                                                           const SamePlaneCulling& culling,
                                                           SamePlaneStats* stats = nullptr);

}  // namespace balins
