// The streamed result files of `balins run` (tools/cli/result_streams.h,
// line_file.h): headers, one line per output, timings written once, events
// in time order even when the estimator reports them late.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <string>
#include <vector>

#include "tests/tools/run_result_files.h"
#include "tools/cli/line_file.h"
#include "tools/cli/result_streams.h"
#include "tools/eval/tum_trajectory.h"

namespace balins {
namespace {

// One folder per test case: CTest runs the cases as parallel processes.
std::string folder(const std::string& name) {
  const std::string dir = std::string(BALINS_TEST_TMP_DIR) + "/" + name;
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

EstimatorEvent event(EventKind kind, double t, const std::string& message) { return EstimatorEvent{kind, t, message}; }

RealtimePose poseAt(double t) {
  RealtimePose p;
  p.t = t;
  p.p_w_b = Eigen::Vector3d(t, 2.0 * t, -t);
  return p;
}

}  // namespace

TEST_CASE("LineFile: whole lines, visible before the file is closed; atomic whole-file writes", "[cli]") {
  const std::string dir = folder("line_file");
  const std::string path = dir + "/line_file.txt";
  cli::LineFile f(path);
  f.writeLine("first");
  f.writeLine("second, longer");
  // Read while the writer is still open: nothing is held in user space.
  CHECK(test::readLines(path) == std::vector<std::string>{"first", "second, longer"});
  cli::writeFileAtomically(dir + "/atomic.txt", "a\nb\n");
  CHECK(test::readLines(dir + "/atomic.txt") == std::vector<std::string>{"a", "b"});
  CHECK_THROWS_WITH(cli::LineFile(dir + "/no_such_dir/x.txt"), Catch::Contains("no_such_dir/x.txt"));
}

TEST_CASE("ResultStreams: trajectories and timings streamed", "[cli]") {
  const std::string dir = folder("streams_trajectories");
  cli::ResultStreams s(dir, 7.0);
  s.writeRealtime(poseAt(1.0));
  s.writeRealtime(poseAt(1.005));
  for (int k = 0; k < 3; ++k) {
    KeyframeTiming timing;
    timing.keyframe = k;
    s.writeTiming(timing);
  }
  const eval::Trajectory rt = eval::readTumTrajectory(dir + "/trajectory_realtime.txt");
  REQUIRE(rt.size() == 2);
  CHECK(rt[1].t == 1.005);
  CHECK(rt[1].p_w_b.y() == 2.01);
  const std::vector<std::string> t = test::readLines(dir + "/timings.csv");
  REQUIRE(t.size() == 4);
  for (int k = 0; k < 3; ++k) CHECK(test::csvFields(t[k + 1]).front() == std::to_string(k));
  CHECK(test::csvFields(t[0]).size() == test::csvFields(t[1]).size());
  CalibrationEstimate c;
  c.q_b_r = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);  // w, x, y, z
  s.writeCalibration(c);
  const std::vector<std::string> cal = test::readLines(dir + "/calibration.csv");
  REQUIRE(cal.size() == 2);
  CHECK(cal[0] == "t,px,py,pz,qx,qy,qz,qw,time_delay,extrinsic_free,time_delay_free");
  CHECK(cal[1] == "0,0,0,0,0.5,-0.5,0.5,0.5,0,0,0");
}

TEST_CASE("ResultStreams: events held for the horizon come out in time order", "[cli]") {
  const std::string dir = folder("streams_events");
  cli::ResultStreams s(dir, 7.0);
  s.writeEvent(event(EventKind::kInitWaiting, 1.0, "collecting"));
  s.writeEvent(event(EventKind::kInitWaiting, 3.0, "still"));
  s.writeEvent(event(EventKind::kInitialized, 2.0, "dated to the end of the still period"));
  s.writeEvent(event(EventKind::kFrameDropped, 1.5, "two\nlines"));
  s.writeRealtime(poseAt(9.9));  // 9.9 - 7: releases t <= 2.9
  std::vector<std::string> lines = test::readLines(dir + "/events.txt");
  REQUIRE(lines.size() == 4);
  CHECK(lines[1] == "1.000000 init_waiting collecting");
  CHECK(lines[2] == "1.500000 frame_dropped two lines");
  CHECK(lines[3] == "2.000000 initialized dated to the end of the still period");
  s.close();
  CHECK(test::checkEventsFile(dir + "/events.txt") ==
        std::vector<std::string>{"init_waiting", "frame_dropped", "initialized", "init_waiting"});
}

TEST_CASE("ResultStreams: an event later than the horizon is written at once and put in order at close", "[cli]") {
  const std::string dir = folder("streams_late_event");
  cli::ResultStreams s(dir, 1.0);
  s.writeEvent(event(EventKind::kFewConstraints, 5.0, "a"));
  s.writeRealtime(poseAt(7.0));
  s.writeEvent(event(EventKind::kFrameDropped, 2.0, "very late"));
  CHECK(test::readLines(dir + "/events.txt").size() == 3);  // streamed, out of order
  s.close();
  const std::vector<std::string> lines = test::readLines(dir + "/events.txt");
  REQUIRE(lines.size() == 3);
  CHECK(lines[1] == "2.000000 frame_dropped very late");
  CHECK(lines[2] == "5.000000 few_constraints a");
}

TEST_CASE("ResultStreams: the events still held are written when the run ends on an error", "[cli]") {
  const std::string dir = folder("streams_error_end");
  {
    cli::ResultStreams s(dir, 7.0);
    s.writeEvent(event(EventKind::kInitWaiting, 1.0, "collecting"));
    CHECK(test::readLines(dir + "/events.txt").size() == 1);  // held: the header only
  }  // no close(): an exception left the run
  CHECK(test::checkEventsFile(dir + "/events.txt") == std::vector<std::string>{"init_waiting"});
}

}  // namespace balins
