#include "core/lidar_constraints.h"

#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>

#include <Eigen/Eigenvalues>

#include "lidar/plane_landmark_factor.h"
#include "lidar/plane_manifold.h"
#include "lidar/plane_point_ba_factor.h"
#include "lidar/point_to_plane_factor.h"
#include "solver/manifold.h"

namespace balins {

namespace {

Eigen::Isometry3d poseOf(const ParameterBlock* block) {
  return makeIsometry(Eigen::Quaterniond(poseRotation(block->values())), Eigen::Vector3d(posePosition(block->values())));
}

using KeyframesById = std::unordered_map<int, const ConstraintKeyframe*>;

// The paper's formulations: one thickness factor per same-plane measurement
// over [poses of its points' keyframes, extrinsic, t_d].
void addThicknessFactors(const std::vector<SamePlaneMeasurement>& measurements, const KeyframesById& by_id,
                         ParameterBlock* extrinsic, ParameterBlock* time_delay, const PlanePointBaOptions& factor_options,
                         LidarConstraints* constraints) {
  constraints->factors.reserve(measurements.size());
  for (const SamePlaneMeasurement& m : measurements) {
    std::vector<KeyframeMotion> motions;
    LidarConstraint c;
    for (const SamePlanePoint& p : m.points) {
      const ConstraintKeyframe* k = by_id.at(p.keyframe);
      motions.push_back(k->motion);
      c.blocks.push_back(k->pose);
    }
    c.newest_block = static_cast<int>(m.points.size()) - 1;  // the query point is last
    c.blocks.push_back(extrinsic);
    c.blocks.push_back(time_delay);
    c.factor = makePlanePointBaFactor(m, std::move(motions), factor_options);
    constraints->factors.push_back(std::move(c));
  }
}

// Plane landmarks: per measurement a plane block (fitted to its points at the
// current states) and one factor per point over [its pose, extrinsic, t_d,
// plane]. The newest keyframe's point is the measurement's last.
void addPlaneLandmarks(const std::vector<SamePlaneMeasurement>& measurements, const KeyframesById& by_id,
                       ParameterBlock* extrinsic, ParameterBlock* time_delay, const EstimatorOptions& options,
                       LidarConstraints* constraints, LidarConstraintStats* stats) {
  for (const SamePlaneMeasurement& m : measurements) {
    std::vector<KeyframeMotion> motions;
    std::vector<const double*> pose_values;
    std::vector<ParameterBlock*> poses;
    for (const SamePlanePoint& p : m.points) {
      const ConstraintKeyframe* k = by_id.at(p.keyframe);
      motions.push_back(k->motion);
      pose_values.push_back(k->pose->values());
      poses.push_back(k->pose);
    }
    const double sigma = sigmaEpsFromNeighbourhoods(m, options.association.num_neighbors, options.same_plane);
    const PlaneLandmarkCluster cluster = buildPlaneLandmark(m, motions, pose_values, extrinsic->values(),
                                                            time_delay->values()[0], sigma, options.ba.plane_fit);
    if (!cluster.ok()) {
      ++stats->degenerate_landmarks;
      continue;
    }
    const int plane = static_cast<int>(constraints->planes.size());
    constraints->planes.push_back(makePlaneBlock(cluster.blockValue(), "plane_" + std::to_string(m.query)));
    for (std::size_t i = 0; i < cluster.factors.size(); ++i) {
      LidarConstraint c;
      c.factor = cluster.factors[i];
      c.blocks = {poses[i], extrinsic, time_delay, constraints->planes.back().get()};
      c.newest_block = i + 1 == cluster.factors.size() ? 0 : -1;
      c.plane = plane;
      constraints->factors.push_back(std::move(c));
    }
  }
}

// FF-LINS: one point-to-plane factor per F2F association over [newest pose,
// other pose, extrinsic, t_d].
void addPointToPlaneFactors(const F2FResult& f2f, const std::vector<Eigen::Vector3d>& query_points_r,
                            const ConstraintKeyframe& newest, const KeyframesById& by_id, ParameterBlock* extrinsic,
                            ParameterBlock* time_delay, double sigma, LidarConstraints* constraints) {
  constraints->factors.reserve(f2f.associations.size());
  for (const std::uint32_t i : f2f.by_query) {  // grouped by query point, keyframes in window order
    const F2FAssociation& a = f2f.associations[i];
    const ConstraintKeyframe* k = by_id.at(a.keyframe);
    LidarConstraint c;
    c.factor = makePointToPlaneFactor(a, query_points_r[a.query], newest.motion, k->motion, sigma);
    c.blocks = {newest.pose, k->pose, extrinsic, time_delay};
    c.newest_block = 0;
    constraints->factors.push_back(std::move(c));
  }
}

}  // namespace

PlanePointBaOptions baFactorOptions(const EstimatorOptions& options) {
  PlanePointBaOptions o = options.ba;
  o.second_order_curvature = options.formulation == BaFormulation::kThicknessCurvature;
  return o;
}

LidarConstraints buildLidarConstraints(const std::vector<ConstraintKeyframe>& keyframes,
                                       const std::vector<Eigen::Vector3d>& query_points_r, ParameterBlock* extrinsic,
                                       ParameterBlock* time_delay, const EstimatorOptions& options,
                                       LidarConstraintStats* stats) {
  LidarConstraints constraints;
  LidarConstraintStats local;
  if (keyframes.size() < 2 || query_points_r.empty()) {
    if (stats != nullptr) *stats = local;
    return constraints;
  }
  const Eigen::Isometry3d T_b_r = poseOf(extrinsic);
  const ConstraintKeyframe& newest = keyframes.back();
  const Eigen::Isometry3d T_w_rn = poseOf(newest.pose) * T_b_r;

  // Eq. (8) uses T_w_r = T_w_b T_b_r of the current estimates.
  std::vector<F2FKeyframe> others;
  KeyframesById by_id;
  for (std::size_t i = 0; i + 1 < keyframes.size(); ++i) {
    const ConstraintKeyframe& k = keyframes[i];
    by_id[k.id] = &k;
    if (k.map == nullptr || !k.map->isBuilt()) continue;
    others.push_back(F2FKeyframe{k.id, k.map, poseOf(k.pose) * T_b_r});
  }
  by_id[newest.id] = &newest;
  const F2FResult f2f = associateFrameToFrame(query_points_r, T_w_rn, others, options.association);
  local.f2f = f2f.stats;

  // A same-plane measurement needs min_points keyframes (the query point and
  // min_points - 1 others).
  const bool ba_possible = static_cast<int>(others.size()) + 1 >= options.same_plane.min_points;
  const bool use_ba = options.model == MeasurementModel::kBaLins && ba_possible;
  const bool use_p2p = options.model == MeasurementModel::kFfLins || (!use_ba && options.ba_point_to_plane_warmup);
  if (use_ba) {
    // The association culls with the residual that will carry the
    // measurement (same_plane_association.h SamePlaneCulling): the thickness
    // residuals with the paper's rule and their plane fit, plane landmarks
    // with their own noise model and the total-least-squares plane.
    const bool landmarks = options.formulation == BaFormulation::kPlaneLandmarks;
    const SamePlaneCulling culling{landmarks ? PlaneFitMethod::kTotalLeastSquares : options.ba.fit,
                                   options.ba.plane_fit, landmarks};
    const std::vector<SamePlaneMeasurement> measurements = associateSamePlanePoints(
        f2f, query_points_r, newest.id, T_w_rn, others, options.same_plane, culling, &local.same_plane);
    if (landmarks) {
      addPlaneLandmarks(measurements, by_id, extrinsic, time_delay, options, &constraints, &local);
    } else {
      addThicknessFactors(measurements, by_id, extrinsic, time_delay, baFactorOptions(options), &constraints);
    }
  } else if (use_p2p) {
    local.used_point_to_plane = true;
    addPointToPlaneFactors(f2f, query_points_r, newest, by_id, extrinsic, time_delay, options.point_to_plane_sigma,
                           &constraints);
  }
  if (stats != nullptr) *stats = local;
  return constraints;
}

namespace {

// One factor's Jacobians (row-major, residual x tangent) at the current
// values, and its curvature term (column-major, over all its blocks) if it
// has one; false if it cannot be evaluated.
struct FactorLinearization {
  std::vector<std::vector<double>> jacobians;
  std::vector<int> offsets;  // tangent offset of each block in the curvature
  Eigen::MatrixXd curvature;
};

bool linearizeFactor(const LidarConstraint& c, FactorLinearization* out) {
  const Factor& f = *c.factor;
  std::vector<const double*> values;
  for (const ParameterBlock* b : c.blocks) values.push_back(b->values());
  std::vector<double> residuals(f.residualSize(), 0.0);
  out->jacobians.assign(f.numBlocks(), {});
  out->offsets.assign(f.numBlocks(), 0);
  std::vector<double*> ptrs(f.numBlocks(), nullptr);
  int total = 0;
  for (int i = 0; i < f.numBlocks(); ++i) {
    out->offsets[i] = total;
    total += f.tangentSizes()[i];
    out->jacobians[i].assign(static_cast<std::size_t>(f.residualSize()) * f.tangentSizes()[i], 0.0);
    ptrs[i] = out->jacobians[i].data();
  }
  bool ok = false;
  if (f.hasCurvature()) {
    out->curvature.setZero(total, total);
    ok = f.evaluateWithCurvature(values.data(), residuals.data(), ptrs.data(), out->curvature.data());
  } else {
    out->curvature.resize(0, 0);
    ok = f.evaluate(values.data(), residuals.data(), ptrs.data());
  }
  for (const auto& J : out->jacobians) ok = ok && Eigen::Map<const Eigen::VectorXd>(J.data(), J.size()).allFinite();
  return ok;
}

Eigen::Map<const RowMajorMatrixXd> jacobianOf(const FactorLinearization& l, const Factor& f, int block) {
  return Eigen::Map<const RowMajorMatrixXd>(l.jacobians[block].data(), f.residualSize(), f.tangentSizes()[block]);
}

}  // namespace

Eigen::Matrix<double, 6, 6> newestPoseInformation(const LidarConstraints& constraints) {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  // Per plane landmark: the information on [newest pose (6), plane (3)].
  std::vector<Eigen::Matrix<double, 9, 9>> clusters(constraints.planes.size(), Eigen::Matrix<double, 9, 9>::Zero());
  FactorLinearization l;
  for (const LidarConstraint& c : constraints.factors) {
    if (!linearizeFactor(c, &l)) continue;
    const Factor& f = *c.factor;
    if (c.plane < 0) {
      const auto J = jacobianOf(l, f, c.newest_block);
      H += J.transpose() * J;
      if (l.curvature.size() > 0) {
        const int o = l.offsets[c.newest_block];
        H += l.curvature.block<6, 6>(o, o);
      }
      continue;
    }
    Eigen::Matrix<double, 1, 9> row = Eigen::Matrix<double, 1, 9>::Zero();
    row.tail<3>() = jacobianOf(l, f, f.numBlocks() - 1);
    if (c.newest_block >= 0) row.head<6>() = jacobianOf(l, f, c.newest_block);
    clusters[c.plane] += row.transpose() * row;
  }
  for (const Eigen::Matrix<double, 9, 9>& A : clusters) {
    const Eigen::Matrix3d A_ee = A.bottomRightCorner<3, 3>();
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(A_ee);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * A_ee.trace())) continue;
    H += A.topLeftCorner<6, 6>() - A.topRightCorner<6, 3>() * ldlt.solve(A.bottomLeftCorner<3, 6>());
  }
  return H;
}

Eigen::Matrix3d newestPositionNoiseFloor(const LidarConstraints& constraints) {
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  // Per plane landmark: the plane's information (all its points) and the
  // whitening 1/sigma^2 of the newest keyframe's point(s).
  std::vector<Eigen::Matrix3d> plane_information(constraints.planes.size(), Eigen::Matrix3d::Zero());
  std::vector<double> newest_weight(constraints.planes.size(), 0.0);
  FactorLinearization l;
  for (const LidarConstraint& c : constraints.factors) {
    if (c.plane < 0 || !linearizeFactor(c, &l)) continue;
    const Factor& f = *c.factor;
    const auto J_plane = jacobianOf(l, f, f.numBlocks() - 1);
    plane_information[c.plane] += J_plane.transpose() * J_plane;
    if (c.newest_block >= 0) newest_weight[c.plane] += jacobianOf(l, f, c.newest_block).leftCols<3>().squaredNorm();
  }
  for (std::size_t p = 0; p < constraints.planes.size(); ++p) {
    if (!(newest_weight[p] > 0.0)) continue;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(plane_information[p]);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * plane_information[p].trace())) continue;
    const Eigen::Matrix2d cov_tilt = ldlt.solve(Eigen::Matrix3d::Identity()).topLeftCorner<2, 2>();
    const Eigen::Matrix<double, 3, 2> B = planeTangentBasis(planeFromValues(constraints.planes[p]->values()).n);
    F += newest_weight[p] * B * cov_tilt * B.transpose();
  }
  return F;
}

Eigen::Vector2d degeneracyRatios(const Eigen::Matrix<double, 6, 6>& information) {
  Eigen::Vector2d ratios;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix3d block = information.block<3, 3>(3 * k, 3 * k);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(block, Eigen::EigenvaluesOnly).eigenvalues();
    ratios[k] = ev[2] > 0.0 ? std::max(ev[0], 0.0) / ev[2] : 0.0;
  }
  return ratios;
}

}  // namespace balins
