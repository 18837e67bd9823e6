// The Estimator's public API without files: options errors, input errors,
// initialization that cannot finish, IMU-only operation, no NaN out.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "core/estimator.h"
#include "imu/imu_input.h"
#include "solver/lie.h"

namespace balins {
namespace {

constexpr double kG = 9.80665;

// A level IMU at rest (specific force +g up), with a deterministic
// "vibration" of 1e-3 rad/s and 1e-2 m/s^2 so that the stillness detector
// sees a realistic sensor (docs/design.md, "Pitfalls": vibration-free data fools it).
ImuSample stillSample(double t) {
  ImuSample s;
  s.t = t;
  s.gyro = 1e-3 * Eigen::Vector3d(std::sin(37 * t), std::cos(41 * t), std::sin(43 * t));
  s.accel = Eigen::Vector3d(0, 0, kG) + 1e-2 * Eigen::Vector3d(std::sin(29 * t), std::cos(31 * t), 0);
  return s;
}

// A constant yaw rate of 0.5 rad/s from the start: never still.
ImuSample turningSample(double t) {
  ImuSample s = stillSample(t);
  s.gyro.z() += 0.5;
  return s;
}

}  // namespace

TEST_CASE("invalid options are rejected naming the field", "[core][api]") {
  EstimatorOptions o;
  o.window_size = 1;
  CHECK_THROWS_WITH(Estimator(o), Catch::Matchers::Contains("window_size"));
  o = EstimatorOptions{};
  o.calibration.q_b_r = Eigen::Quaterniond(2, 0, 0, 0);
  CHECK_THROWS_WITH(Estimator(o), Catch::Matchers::Contains("q_b_r"));
  o = EstimatorOptions{};
  o.optimization.first_iterations = 0;
  o.optimization.second_iterations = 0;
  CHECK_THROWS_WITH(Estimator(o), Catch::Matchers::Contains("iteration"));
  o = EstimatorOptions{};
  o.calibration.time_delay_random_walk = -1e-3;
  CHECK_THROWS_WITH(Estimator(o), Catch::Matchers::Contains("time_delay_random_walk"));
  o = EstimatorOptions{};
  o.calibration.extrinsic_random_walk_rotation_deg = std::nan("");
  CHECK_THROWS_WITH(Estimator(o), Catch::Matchers::Contains("extrinsic_random_walk_rotation_deg"));
  o = EstimatorOptions{};
  o.deskew_pose_step = 0.2;
  CHECK_THROWS_WITH(Estimator(o), Catch::Matchers::Contains("deskew_pose_step"));
}

TEST_CASE("bad IMU input raises errors naming the times; frames out of order are dropped events", "[core][api]") {
  Estimator e;
  e.addImu(stillSample(0.0));
  e.addImu(stillSample(0.005));
  CHECK_THROWS_AS(e.addImu(stillSample(0.005)), ImuDataError);  // duplicate
  CHECK_THROWS_AS(e.addImu(stillSample(0.001)), ImuDataError);  // unordered
  ImuSample nan_sample = stillSample(0.01);
  nan_sample.gyro.x() = std::nan("");
  CHECK_THROWS_AS(e.addImu(nan_sample), ImuDataError);
  // A gap beyond imu_max_bridged_gap (0.5 s) is no error: before the
  // initialization the still detection starts again.
  e.addImu(stillSample(1.0));
  const std::vector<EstimatorEvent> gap_events = e.takeEvents();
  CHECK(std::count_if(gap_events.begin(), gap_events.end(), [](const EstimatorEvent& ev) {
          return ev.kind == EventKind::kImuGap && ev.message.find("starts again") != std::string::npos;
        }) == 1);
  LidarFrame f;
  f.timestamp = 0.1;
  f.points.push_back(LidarPoint{});
  e.addLidarFrame(f);
  LidarFrame earlier = f;
  earlier.timestamp = 0.05;
  e.addLidarFrame(earlier);
  e.addLidarFrame(f);  // duplicate
  LidarFrame bad = f;
  bad.timestamp = std::nan("");
  e.addLidarFrame(bad);
  std::vector<std::string> messages;
  for (const EstimatorEvent& ev : e.takeEvents()) {
    if (ev.kind == EventKind::kFrameDropped) messages.push_back(ev.message);
  }
  REQUIRE(messages.size() == 3);
  CHECK_THAT(messages[0], Catch::Matchers::Contains("0.050000") && Catch::Matchers::Contains("goes back"));
  CHECK_THAT(messages[1], Catch::Matchers::Contains("duplicate"));
  CHECK_THAT(messages[2], Catch::Matchers::Contains("non-finite timestamp"));
  CHECK(e.statistics().frames_dropped == 3);
}

TEST_CASE("initialization that cannot finish is reported and produces no pose", "[core][api]") {
  Estimator e;
  for (int i = 0; i <= 1000; ++i) e.addImu(turningSample(0.005 * i));  // 5 s of turning
  CHECK_FALSE(e.isInitialized());
  CHECK(e.takeRealtimePoses().empty());
  const auto events = e.takeEvents();
  REQUIRE_FALSE(events.empty());
  for (const auto& ev : events) CHECK(ev.kind == EventKind::kInitWaiting);
  RealtimePose p;
  CHECK_FALSE(e.latestPose(&p));
}

TEST_CASE("still-then-moving IMU data initializes and runs on the IMU alone", "[core][api]") {
  EstimatorOptions o;
  Estimator e(o);
  int realtime = 0;
  bool finite = true;
  e.setRealtimeCallback([&](const RealtimePose& p) {
    ++realtime;
    finite = finite && p.p_w_b.allFinite() && p.q_w_b.coeffs().allFinite() && p.v_w.allFinite();
  });
  // 3 s still, then a forward acceleration of 1 m/s^2 for 2 s.
  for (int i = 0; i <= 1000; ++i) {
    const double t = 0.005 * i;
    ImuSample s = stillSample(t);
    if (t > 3.0) s.accel.x() += 1.0;
    e.addImu(s);
  }
  REQUIRE(e.isInitialized());
  CHECK(realtime > 200);
  CHECK(finite);
  RealtimePose p;
  REQUIRE(e.latestPose(&p));
  // Dead reckoning of 1 m/s^2 for up to 2 s: the position must be
  // 0.5 a t^2 <= 2 m along x and the speed <= 2 m/s; a wrong gravity or
  // attitude would give tens of metres.
  CHECK(p.p_w_b.norm() < 2.5);
  CHECK(p.v_w.x() == Approx(2.0).margin(0.2));
  // Frames without any point are reported, not silently lost.
  LidarFrame empty;
  empty.timestamp = 4.0;
  e.addLidarFrame(empty);
  bool dropped = false;
  for (const auto& ev : e.takeEvents()) dropped = dropped || ev.kind == EventKind::kFrameDropped;
  CHECK(dropped);
  e.finish();
  CHECK(e.takeKeyframes().empty());  // no LiDAR frame: no keyframe
}

}  // namespace balins
