// Degeneracy-aware LiDAR factors (core/degeneracy_projection.h): the weak
// position directions of the newest pose's information, and the factor
// whose pose Jacobians lose them.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "core/degeneracy_projection.h"
#include "core/lidar_constraints.h"
#include "lidar/plane_fit.h"
#include "lidar/plane_landmark_factor.h"
#include "lidar/plane_manifold.h"
#include "solver/lie.h"
#include "solver/parameter_block.h"
#include "solver/numeric_jacobian.h"

namespace balins {
namespace {

// r = n^T (p_w_b + R_w_b y) - d: a point y of the body (a Euclidean block)
// on the world plane (n, d); blocks [pose (tangent dp, dphi), y]. Right
// perturbation R Exp(phi): d(R y)/dphi = -R [y]x. Its curvature (for the
// projection of second-order factors) is any symmetric matrix: J^T J + I.
class PointOnPlaneFactor final : public Factor {
 public:
  PointOnPlaneFactor(const Eigen::Vector3d& n, double d) : Factor(1, {6, 3}), n_(n.normalized()), d_(d) {}
  bool evaluate(const double* const* x, double* r, double** J) const override {
    const Eigen::Map<const Eigen::Vector3d> p(x[0]);
    const Eigen::Quaterniond q(x[0][6], x[0][3], x[0][4], x[0][5]);
    const Eigen::Map<const Eigen::Vector3d> y(x[1]);
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    r[0] = n_.dot(p + R * y) - d_;
    if (J && J[0]) {
      Eigen::Map<Eigen::Matrix<double, 1, 6>> J0(J[0]);
      J0.head<3>() = n_.transpose();
      J0.tail<3>() = -n_.transpose() * R * skew(y);
    }
    if (J && J[1]) {
      Eigen::Map<Eigen::Matrix<double, 1, 3>> J1(J[1]);
      J1 = n_.transpose() * R;
    }
    return true;
  }
  bool hasCurvature() const override { return true; }
  bool evaluateWithCurvature(const double* const* x, double* r, double** J, double* C) const override {
    Eigen::Matrix<double, 1, 6> J0;
    Eigen::Matrix<double, 1, 3> J1;
    double* own[2] = {J0.data(), J1.data()};
    if (!evaluate(x, r, own)) return false;
    Eigen::Matrix<double, 1, 9> row;
    row << J0, J1;
    Eigen::Map<Eigen::Matrix<double, 9, 9>> curvature(C);
    curvature = row.transpose() * row + Eigen::Matrix<double, 9, 9>::Identity();
    if (J && J[0]) std::copy(J0.data(), J0.data() + 6, J[0]);
    if (J && J[1]) std::copy(J1.data(), J1.data() + 3, J[1]);
    return true;
  }

 private:
  Eigen::Vector3d n_;
  double d_;
};

Eigen::Matrix<double, 7, 1> randomPose(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix<double, 7, 1> x;
  const Eigen::Quaterniond q(Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng)).normalized());
  x << 3 * g(rng), 3 * g(rng), g(rng), q.x(), q.y(), q.z(), q.w();
  return x;
}

// A symmetric 6x6 information whose position block has eigenvalues e along
// the columns of the rotation Q.
Eigen::Matrix<double, 6, 6> informationWith(const Eigen::Matrix3d& Q, const Eigen::Vector3d& e) {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Identity() * 50.0;
  H.topLeftCorner<3, 3>() = Q * e.asDiagonal() * Q.transpose();
  return H;
}

}  // namespace

TEST_CASE("degenerate directions: the eigenvectors below the ratio of the strongest", "[core][degeneracy]") {
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  SECTION("one weak direction") {
    const Eigen::MatrixXd V = degeneratePositionDirections(informationWith(Q, {1e3, 2e5, 1e6}), 1e-2);
    REQUIRE(V.cols() == 1);
    CHECK(std::abs(V.col(0).dot(Q.col(0))) == Approx(1.0).epsilon(1e-12));
  }
  SECTION("two weak directions (a single plane in view)") {
    const Eigen::MatrixXd V = degeneratePositionDirections(informationWith(Q, {1e2, 5e3, 1e6}), 1e-2);
    REQUIRE(V.cols() == 2);
    CHECK((V * V.transpose() - (Q.col(0) * Q.col(0).transpose() + Q.col(1) * Q.col(1).transpose())).norm() <
          1e-10);
  }
  SECTION("just above the ratio: none") {
    CHECK(degeneratePositionDirections(informationWith(Q, {1.01e4, 2e5, 1e6}), 1e-2).cols() == 0);
  }
  SECTION("ratio 0 (off), and no information at all: none") {
    CHECK(degeneratePositionDirections(informationWith(Q, {1e-6, 2e5, 1e6}), 0.0).cols() == 0);
    CHECK(degeneratePositionDirections(Eigen::Matrix<double, 6, 6>::Zero(), 1e-2).cols() == 0);
  }
}

// The projected Jacobians are the inner factor's central-difference
// Jacobians with the pose's dp columns times P = I - V V^T; the residual and
// the other blocks are untouched. The inner factor's own Jacobians are
// checked first, so a wrong projection (P on the rotation columns, V V^T
// instead of I - V V^T, P on the wrong side) is what a failure points at.
TEST_CASE("projected factor: pose dp columns times I - V V^T, all else unchanged", "[core][degeneracy]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    auto inner = std::make_shared<PointOnPlaneFactor>(Eigen::Vector3d(g(rng), g(rng), g(rng)), g(rng));
    const Eigen::Matrix<double, 7, 1> pose = randomPose(rng);
    const Eigen::Vector3d y(g(rng), g(rng), g(rng));
    const PoseManifold pose_manifold;
    const EuclideanManifold point_manifold(3);
    const std::vector<const double*> values{pose.data(), y.data()};
    const std::vector<const Manifold*> manifolds{&pose_manifold, &point_manifold};
    REQUIRE(checkJacobians(*inner, values, manifolds).passed(1e-6));

    const Eigen::Vector3d v = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const DegeneracyProjectedFactor projected(inner, {0}, v);
    const std::vector<RowMajorMatrixXd> Jn = numericJacobians(*inner, values, manifolds);
    const std::vector<RowMajorMatrixXd> Jp = analyticJacobians(projected, values);
    RowMajorMatrixXd expected = Jn[0];
    expected.leftCols(3) = Jn[0].leftCols(3) * (Eigen::Matrix3d::Identity() - v * v.transpose());
    CHECK((Jp[0] - expected).norm() < 1e-6 * std::max(1.0, expected.norm()));
    CHECK((Jp[1] - Jn[1]).norm() < 1e-6 * std::max(1.0, Jn[1].norm()));
    CHECK(std::abs(Jp[0].leftCols(3).row(0).dot(v)) < 1e-12);  // nothing left along v

    double r_inner = 0.0, r_projected = 0.0;
    REQUIRE(inner->evaluate(values.data(), &r_inner, nullptr));
    REQUIRE(projected.evaluate(values.data(), &r_projected, nullptr));
    CHECK(r_projected == r_inner);
  }
}

TEST_CASE("projected factor: the curvature becomes M^T C M", "[core][degeneracy]") {
  std::mt19937 rng(6);
  auto inner = std::make_shared<PointOnPlaneFactor>(Eigen::Vector3d(0.3, -0.5, 0.8), 1.2);
  const Eigen::Matrix<double, 7, 1> pose = randomPose(rng);
  const Eigen::Vector3d y(0.4, 1.1, -0.7);
  const std::vector<const double*> values{pose.data(), y.data()};
  const Eigen::Vector3d v = Eigen::Vector3d(1, 0, 0);
  const DegeneracyProjectedFactor projected(inner, {0}, v);
  REQUIRE(projected.hasCurvature());
  double r = 0.0;
  Eigen::Matrix<double, 9, 9> C_inner, C_projected;
  Eigen::Matrix<double, 1, 6> J0;
  Eigen::Matrix<double, 1, 3> J1;
  double* J[2] = {J0.data(), J1.data()};
  REQUIRE(inner->evaluateWithCurvature(values.data(), &r, J, C_inner.data()));
  REQUIRE(projected.evaluateWithCurvature(values.data(), &r, J, C_projected.data()));
  Eigen::Matrix<double, 9, 9> M = Eigen::Matrix<double, 9, 9>::Identity();
  M.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() - v * v.transpose();
  CHECK((C_projected - M.transpose() * C_inner * M).norm() < 1e-12);
  CHECK(C_projected.row(0).norm() == 0.0);  // the x row of the pose is gone
  CHECK(std::abs(J0[0]) < 1e-15);
}

TEST_CASE("projected factor rejects a block that is not a pose, and bad directions", "[core][degeneracy]") {
  auto inner = std::make_shared<PointOnPlaneFactor>(Eigen::Vector3d(0, 0, 1), 0.0);
  CHECK_THROWS_WITH(DegeneracyProjectedFactor(inner, {1}, Eigen::Vector3d(1, 0, 0)),
                    Catch::Contains("block 1 is not a pose block"));
  CHECK_THROWS_WITH(DegeneracyProjectedFactor(inner, {2}, Eigen::Vector3d(1, 0, 0)),
                    Catch::Contains("block 2"));
  CHECK_THROWS_WITH(DegeneracyProjectedFactor(inner, {0}, Eigen::MatrixXd::Zero(2, 1)),
                    Catch::Contains("3 rows"));
}

// newestPositionNoiseFloor's claim: along a direction u in the plane (which
// the plane does not constrain), the newest point's whitened information
// (n_hat^T u)^2 / sigma^2 has the expectation u^T F u over the noise. One
// horizontal plane seen by 6 keyframes (one point each, within 0.3 m, 2 cm
// of noise along z), poses held; 3000 draws. With noise along z only the
// fit is a linear least-squares one, so for each draw's point layout
// (n_hat^T u)^2 / (sigma^2 u^T F u) is a chi-square of 1 dof: its mean is 1
// with a std of sqrt(2 / 3000) = 2.6 %, and the tolerance is 4 of those. A
// floor that used the offset's variance, or forgot the whitening, is off by
// far more.
TEST_CASE("noise floor of a plane landmark: the mean information along a free direction", "[core][degeneracy]") {
  constexpr int kKeyframes = 6, kDraws = 3000;
  constexpr double kSigma = 0.02;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> spread(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, kSigma);
  auto extrinsic = ParameterBlock::pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  auto t_d = ParameterBlock::scalar(0.0);
  std::vector<std::shared_ptr<ParameterBlock>> poses;
  for (int k = 0; k < kKeyframes; ++k) {
    poses.push_back(ParameterBlock::pose(Eigen::Vector3d(0.5 * k, 0.0, 1.0), Eigen::Quaterniond::Identity()));
  }
  const Eigen::Vector3d u = Eigen::Vector3d(1.0, 2.0, 0.0).normalized();
  double normalized_mean = 0.0;
  for (int draw = 0; draw < kDraws; ++draw) {
    std::vector<Eigen::Vector3d> points_w;
    for (int k = 0; k < kKeyframes; ++k) points_w.emplace_back(spread(rng) + 0.5 * k, spread(rng), noise(rng));
    const PlaneFitResult fit = fitPlane(points_w.data(), kKeyframes, PlaneFitMethod::kTotalLeastSquares);
    REQUIRE(fit.ok());
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : points_w) anchor += p / kKeyframes;
    LidarConstraints constraints;
    constraints.planes.push_back(makePlaneBlock(Plane{fit.plane.n, fit.plane.d + fit.plane.n.dot(anchor)}));
    for (int k = 0; k < kKeyframes; ++k) {
      const Eigen::Vector3d p_r = points_w[k] - poses[k]->vector().head<3>();
      LidarConstraint c;
      c.factor = std::make_shared<PlaneLandmarkFactor>(p_r, KeyframeMotion{}, kSigma, anchor);
      c.blocks = {poses[k].get(), extrinsic.get(), t_d.get(), constraints.planes[0].get()};
      c.newest_block = k == kKeyframes - 1 ? 0 : -1;
      c.plane = 0;
      constraints.factors.push_back(c);
    }
    const double along = fit.plane.n.dot(u);
    const double floor = u.dot(newestPositionNoiseFloor(constraints) * u);
    REQUIRE(floor > 0.0);
    normalized_mean += along * along / (kSigma * kSigma) / floor / kDraws;
  }
  CHECK(normalized_mean == Approx(1.0).epsilon(4 * std::sqrt(2.0 / kDraws)));
  // Normal to the plane the floor holds nothing: its information is real.
  LidarConstraints none;
  CHECK(newestPositionNoiseFloor(none).norm() == 0.0);
}

}  // namespace balins
