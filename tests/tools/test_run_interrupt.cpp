// `balins run` on a simulated sequence: the uninterrupted run's folder holds
// every file docs/result_folder.md documents, with its documented columns
// (documented_result_folder.h); stopped by SIGINT and by SIGTERM in the
// middle, the exit status is 128 + the signal, every result file is there
// and parseable, run.json says "interrupted", and what was written up to the
// stop is what an uninterrupted run writes (same lines).
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "core/estimator_config.h"
#include "core/estimator_options.h"
#include "tests/tools/child_process.h"
#include "tests/tools/documented_result_folder.h"
#include "tests/tools/run_result_files.h"
#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"
#include "tools/eval/tum_trajectory.h"

namespace balins {
namespace {

const std::string kTmp = std::string(BALINS_TEST_TMP_DIR) + "/run_interrupt";

std::size_t lineCount(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return 0;
  std::size_t n = 0;
  for (int c; (c = std::fgetc(f)) != EOF;) n += c == '\n';
  std::fclose(f);
  return n;
}

// The simulated sequence and the uninterrupted run, made once per process.
const std::string& sequence() {
  static const std::string dir = [] {
    ::mkdir(kTmp.c_str(), 0755);
    const std::string seq = kTmp + "/quick_campus";
    REQUIRE(test::runChild({BALINS_EXECUTABLE, "simulate", "--config", std::string(BALINS_SOURCE_DIR) +
                 "/configs/sim/quick_campus.yaml", "--seed", "1", "--out", seq}, kTmp + "/simulate.stderr") == 0);
    return seq;
  }();
  return dir;
}

const std::string& referenceRun() {
  static const std::string dir = [] {
    const std::string out = kTmp + "/reference";
    REQUIRE(test::runChild({BALINS_EXECUTABLE, "run", sequence(), "--out", out, "--quiet"}, out + ".stderr") == 0);
    return out;
  }();
  return dir;
}

// The run is signalled once `lines` keyframes have left the window: by
// then a few window solves and marginalizations have been written, and
// more than half of the 20 s sequence is still to come.
void stopMidRun(const std::string& out, int signal_number, std::size_t keyframe_lines) {
  std::remove((out + "/trajectory_keyframes.txt").c_str());  // a previous test run's
  const pid_t pid = test::startChild({BALINS_EXECUTABLE, "run", sequence(), "--out", out, "--quiet"}, out + ".stderr");
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (lineCount(out + "/trajectory_keyframes.txt") < 1 + keyframe_lines) {
    int status = 0;
    REQUIRE(::waitpid(pid, &status, WNOHANG) == 0);  // still running: else it ended before the signal
    REQUIRE(std::chrono::steady_clock::now() < give_up);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(::kill(pid, signal_number) == 0);
  CHECK(test::exitStatus(pid) == 128 + signal_number);
}

// Lines [from, to) of a and b are equal.
void checkSameLines(const std::vector<std::string>& a, const std::vector<std::string>& b, std::size_t to,
                    const std::string& what) {
  REQUIRE(a.size() >= to);
  REQUIRE(b.size() >= to);
  for (std::size_t i = 0; i < to; ++i) {
    INFO(what << " line " << i + 1);
    REQUIRE(a[i] == b[i]);
  }
}

void checkInterruptedFolder(const std::string& out, const std::string& reference) {
  const std::string what = out + "/run.json";
  const eval::JsonValue run_json = eval::JsonValue::parseFile(what);
  CHECK(run_json.at("interrupted", what).asBool(what));
  CHECK(run_json.at("duration_s", what).asNumber(what) < 19.0);
  CHECK(test::readLines(out + "/summary.txt").front().rfind("INTERRUPTED", 0) == 0);
  const eval::EvaluationMetrics m = eval::readEvaluationMetrics(out + "/metrics.json");
  CHECK(std::isfinite(m.ate_rmse_m));
  eval::readEvaluationMetrics(out + "/metrics_keyframes.json");

  // Real-time poses are causal: the interrupted run wrote a prefix of the
  // uninterrupted run's lines.
  const auto rt = test::readLines(out + "/trajectory_realtime.txt");
  const auto rt_ref = test::readLines(reference + "/trajectory_realtime.txt");
  CHECK(rt.size() < rt_ref.size());
  checkSameLines(rt, rt_ref, rt.size(), "trajectory_realtime.txt");
  eval::readTumTrajectory(out + "/trajectory_realtime.txt");
  // Keyframes: those marginalized before the stop are the reference's; the
  // last window_size ones were flushed by finish() before their final solves.
  const auto kf = test::readLines(out + "/trajectory_keyframes.txt");
  const auto kf_ref = test::readLines(reference + "/trajectory_keyframes.txt");
  const std::size_t flushed = static_cast<std::size_t>(EstimatorOptions{}.window_size);
  REQUIRE(kf.size() > flushed + 1);
  checkSameLines(kf, kf_ref, kf.size() - flushed, "trajectory_keyframes.txt");
  eval::readTumTrajectory(out + "/trajectory_keyframes.txt");
  // One calibration per solve, one timing per keyframe, as far as it went.
  const auto cal = test::readLines(out + "/calibration.csv");
  checkSameLines(cal, test::readLines(reference + "/calibration.csv"), cal.size(), "calibration.csv");
  const auto timings = test::readLines(out + "/timings.csv");
  CHECK(timings.size() == kf.size());
  for (std::size_t i = 1; i < timings.size(); ++i) CHECK(test::csvFields(timings[i]).size() == 16);
  test::checkEventsFile(out + "/events.txt");
}

}  // namespace

// The name stays short: Catch2 2.13's console reporter aborted (std::terminate
// in its text wrapping) on a failing case named in about 150 characters.
TEST_CASE("balins run: the documented result files, and stopped by SIGINT or SIGTERM the lines of a whole run",
          "[cli][slow]") {
  const std::string& reference = referenceRun();
  const std::string what = reference + "/run.json";
  CHECK_FALSE(eval::JsonValue::parseFile(what).at("interrupted", what).asBool(what));
  test::checkEventsFile(reference + "/events.txt");
  SECTION("the uninterrupted run's folder as docs/result_folder.md describes it") {
    test::checkDocumentedResultFolder(reference, sequence() + "/groundtruth.txt", {"sensor_setup.yaml"});
    // config.yaml: the resolved options, which read back as a config.
    const EstimatorOptions resolved = loadEstimatorConfig(reference + "/config.yaml");
    CHECK(estimatorConfigToYaml(resolved) == test::readText(reference + "/config.yaml"));
    const std::string summary = test::readText(reference + "/summary.txt");
    CHECK_THAT(summary, Catch::Contains("ATE") && Catch::Contains("ARE") && Catch::Contains("equivalent FPS"));
  }
  for (const int signal_number : {SIGINT, SIGTERM}) {
    DYNAMIC_SECTION("signal " << signal_number) {
      const std::string out = kTmp + "/stopped_" + std::to_string(signal_number);
      stopMidRun(out, signal_number, 3);
      checkInterruptedFolder(out, reference);
    }
  }
}

}  // namespace balins
