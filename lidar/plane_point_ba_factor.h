// The LiDAR plane-point BA factor (paper IV.D, eqs. 8-13) with the time delay.
//
// Blocks (in this order; N = number of keyframes of the measurement, 5..11):
//   0 .. N-1 : IMU pose of keyframe i, [p_w_b, q_w_b], PoseManifold, tangent [dp, dphi]
//   N        : extrinsic [p_b_r, q_b_r], PoseManifold, tangent [dp_br, dphi_rb]
//   N + 1    : time delay t_d (s), scalar
// Residual (1): the whitened plane thickness r = Gamma / sigma_Gamma, with
//   p^w_i  = R'_i (R_b_r p^ri + p_b_r) + p'_i                      (eq. 8)
//   R'_i   = R_w_bi Exp(omega_i dt_i), p'_i = p_w_bi + v_i dt_i,  dt_i = t_d - t_d_ref_i
//            (the t_d model of lidar/keyframe_motion.h)
//   Gamma  = 1/N sum_i (n^T p^w_i + d)^2                          (eq. 9, 10)
// where (n, d) is fitted to the p^w_i themselves at every evaluation, and
// sigma_Gamma = sqrt(Sigma^R) (eq. 14 adaptive, eq. 7 fixed). Gamma is a
// squared quantity (m^2): the factor returns it whitened; the solver applies
// Huber to the whitened residual.
//
// Jacobians, right perturbations (docs/design.md):
//   kPaper: (n, d) held constant, eqs. (11)-(13):
//     dGamma/dp^w_i = J_i = 2/N eps_i n^T                          (eq. 12)
//     d/ddp_i = J_i, d/ddphi_i = -J_i R_i [Exp(w dt) u_i]x          (eq. 11; = -J R [u]x at dt = 0)
//     d/ddp_br = sum J_i R'_i, d/ddphi_rb = -sum J_i R'_i R_b_r [p^ri]x  (eq. 13)
//     d/dt_d = sum J_i (R'_i [omega_i]x u_i + v_i)                  (the FF-LINS time-delay model)
//   kWithPlaneTerms: the total derivative including d(n, d)/d(states) (the
//     "tiny terms" of Table VI), derived in plane_point_ba_factor.cpp.
// Which fit each variant uses:
//   - kAlgebraic (default; the paper's "overdetermined linear equation" of
//     IV.B, FF-LINS's A m = -1): with kPaper this is the published BA-LINS;
//     with kWithPlaneTerms it is Table VI's "with the tiny terms" (exact
//     gradient). The fit origin o is the newest keyframe's LiDAR centre,
//     o = R'_n p_b_r + p'_n, computed from the states, so the residual is
//     invariant to a rigid motion of the whole window (gauge freedom kept).
//   - kTotalLeastSquares: Gamma = smallest scatter eigenvalue; the plane
//     terms vanish (envelope theorem), so kPaper is already exact and
//     kWithPlaneTerms gives the same numbers.
//
// Second-order curvature (second_order_curvature, TLS fit only). The
// Hessian of the cost 1/2 r^2 is J^T J + r d2r; J^T J has rank 1 per
// cluster, while r d2r = Gamma d2Gamma / sigma_Gamma^2 has N - 3
// eigenvalues 2/N Gamma / sigma_Gamma^2 over the normal motions of the
// points (plus two tilt-shear ones, plane_thickness_curvature.h) and
// dominates at the optimum. With it the factor returns (Factor::
// evaluateWithCurvature, solver/factor.h)
//   C = Gamma / sigma_Gamma^2 * J_p^T clamp(d2Gamma/dp^2) J_p,
// d2Gamma/dp^2 the closed form of plane_thickness_curvature.h, clamp its
// projection onto the PSD cone (in closed form there: its spectrum is known,
// N - 3 eigenvalues 2/N along the normal and two tilt-shear pairs), J_p
// the 3N x (6N + 7) point Jacobian d p^w_i / d(states) (world_point.h). The
// second derivatives of p^w with respect to the rotations and t_d are
// dropped: they enter as sum_i (dGamma/dp_i)^T d2p^w_i = 2/N sum eps_i n^T
// d2p^w_i, proportional to the residuals eps_i, the term Gauss-Newton
// drops everywhere else (measured: 0.2-1 % of J^T J + C in Frobenius norm
// for 3 cm noise and 10 m lever arms, tests/lidar/test_thickness_curvature.cpp;
// up to ~40 % in a single block pair whose kept part is small, e.g. a
// rotation that moves a point within its plane). If lambda_1 is not simple
// (no unique plane) C is zero.
// The algebraic fit's Gamma is not the scatter eigenvalue this
// differentiates: the constructor rejects that combination.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidar/plane_fit.h"
#include "lidar/keyframe_motion.h"
#include "solver/factor.h"

namespace balins {

struct SamePlaneMeasurement;

enum class BaJacobian { kPaper, kWithPlaneTerms };
const char* toString(BaJacobian jacobian);

struct PlanePointBaOptions {
  // The total-least-squares fit: the paper's Jacobian is then its exact
  // gradient (above); kAlgebraic is the paper's IV.B fit (Table VI).
  PlaneFitMethod fit = PlaneFitMethod::kTotalLeastSquares;
  BaJacobian jacobian = BaJacobian::kPaper;          // eqs. (11)-(13)
  PlaneFitOptions plane_fit;
  // Adds the projected second-order term r d2r to the solver's H (see
  // above). Needs fit = kTotalLeastSquares. Default off: the paper's
  // Gauss-Newton J^T J.
  bool second_order_curvature = false;
};

class PlanePointBaFactor final : public Factor {
 public:
  static constexpr int kMinKeyframes = 4;  // 3 points always fit a plane exactly (Gamma = 0)

  // points_r[i]: the same-plane point in keyframe i's LiDAR frame; motions[i]:
  // that keyframe's frozen velocity / angular rate / t_d_ref; newest: index of
  // the newest keyframe's point (defines the algebraic fit origin);
  // sigma_gamma > 0 (m^2). Throws std::invalid_argument on bad sizes or
  // values, and on second_order_curvature with the algebraic fit.
  PlanePointBaFactor(std::vector<Eigen::Vector3d> points_r, std::vector<KeyframeMotion> motions, int newest,
                     double sigma_gamma, const PlanePointBaOptions& options = {});

  bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;
  std::string typeName() const override;
  bool hasCurvature() const override { return options_.second_order_curvature; }
  // evaluate() plus C (T = 6N + 7, column-major, block order): the projected
  // second-order term when second_order_curvature is set, else zero.
  bool evaluateWithCurvature(const double* const* parameters, double* residuals, double** jacobians,
                             double* curvature) const override;
  // r d2r mapped to the states, T x T (for tests and diagnostics):
  // projected onto the PSD cone (what evaluateWithCurvature returns) or not.
  // Works whatever second_order_curvature says; false when the fit or the
  // second derivative does not exist. TLS fit only (throws otherwise).
  bool thicknessCurvature(const double* const* parameters, bool psd_projection, Eigen::MatrixXd* curvature) const;

  int numKeyframes() const { return static_cast<int>(points_r_.size()); }
  int extrinsicBlock() const { return numKeyframes(); }
  int timeDelayBlock() const { return numKeyframes() + 1; }
  double sigmaGamma() const { return sigma_gamma_; }
  const PlanePointBaOptions& options() const { return options_; }

  // Unwhitened Gamma (m^2) and the fitted plane at the given block values;
  // false when the fit is degenerate.
  bool planeThickness(const double* const* parameters, double* gamma, Plane* plane_w = nullptr) const;

 private:
  struct Projection;  // the points in w and the moved poses of one evaluation (.cpp)
  Projection project(const double* const* parameters) const;
  bool residualAndJacobians(const Projection& P, double* residuals, double** jacobians) const;
  // Writes the T x T curvature (column-major) into `curvature`.
  bool curvatureOf(const Projection& P, double residual, bool psd_projection, double* curvature) const;

  std::vector<Eigen::Vector3d> points_r_;
  std::vector<KeyframeMotion> motions_;
  int newest_;
  double sigma_gamma_;
  PlanePointBaOptions options_;
};

// Builds the factor for a same-plane measurement. motions[i] belongs to
// measurement.points[i].keyframe; the newest keyframe's point is the last.
// The caller adds it with blocks [pose of points[0].keyframe, ...,
// pose of points[N-1].keyframe, extrinsic, t_d]. motions is moved into the
// factor (pass an rvalue to spare a copy).
std::unique_ptr<PlanePointBaFactor> makePlanePointBaFactor(const SamePlaneMeasurement& measurement,
                                                           std::vector<KeyframeMotion> motions,
                                                           const PlanePointBaOptions& options = {});

}  // namespace balins
