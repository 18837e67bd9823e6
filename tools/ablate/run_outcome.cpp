#include "tools/ablate/run_outcome.h"

#include <cstdlib>
#include <exception>
#include <sstream>

#include "tools/ablate/file_utils.h"
#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"

namespace balins::ablate {

namespace {

// An unreadable run.json counts as not interrupted: readRunOutcome reports it.
bool wasInterrupted(const std::string& run_dir) {
  const std::string what = run_dir + "/run.json";
  try {
    const eval::JsonValue run = eval::JsonValue::parseFile(what);
    return run.has("interrupted") && run.at("interrupted", what).asBool(what + " interrupted");
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

bool isRunFinished(const std::string& run_dir) {
  return fileExists(run_dir + "/metrics.json") && fileExists(run_dir + "/run.json") && !wasInterrupted(run_dir);
}

RunOutcome readRunOutcome(const std::string& run_dir) {
  RunOutcome r;
  if (!isRunFinished(run_dir)) {
    const std::string failure = run_dir + "/failure.txt";
    if (fileExists(failure)) {
      std::istringstream in(readTextFile(failure));
      std::getline(in, r.reason);
    } else if (!directoryExists(run_dir)) {
      r.reason = "not run (no folder " + run_dir + ")";
    } else if (fileExists(run_dir + "/run.json") && wasInterrupted(run_dir)) {
      r.reason = "interrupted (SIGINT / SIGTERM): the run is incomplete";
    } else {
      r.reason = std::string("no ") + (fileExists(run_dir + "/metrics.json") ? "run.json" : "metrics.json");
    }
    return r;
  }
  try {
    const eval::EvaluationMetrics m = eval::readEvaluationMetrics(run_dir + "/metrics.json");
    r.ate_m = m.ate_rmse_m;
    r.are_deg = m.are_rmse_deg;
    r.are_unaligned_deg = m.are_unaligned_rmse_deg;
    r.alignment_rotation_deg = m.alignment_rotation_deg;
    const eval::JsonValue run = eval::JsonValue::parseFile(run_dir + "/run.json");
    const std::string what = run_dir + "/run.json";
    r.ms_per_keyframe = run.at("state_estimation_ms_per_keyframe", what).asNumber(what + " state_estimation_ms_per_keyframe");
    r.equivalent_fps = run.at("equivalent_fps", what).asNumber(what + " equivalent_fps");
    r.duration_s = run.at("duration_s", what).asNumber(what + " duration_s");
    r.processing_s = run.at("processing_s", what).asNumber(what + " processing_s");
    const auto optional = [&](const std::string& key) {
      return run.has(key) && !run.at(key, what).isNull() ? run.at(key, what).asNumber(what + " " + key) : std::nan("");
    };
    r.iterations_per_window = optional("lm_iterations_per_window");
    r.converged_fraction = optional("windows_converged_fraction");
    r.cpu_ms_per_keyframe = optional("cpu_ms_per_keyframe");
    r.cpu_equivalent_fps = optional("cpu_equivalent_fps");
    r.other_load_cores = optional("other_load_cores");
    if (fileExists(run_dir + "/jobs.txt")) r.jobs = std::atoi(readTextFile(run_dir + "/jobs.txt").c_str());
    r.ok = true;
  } catch (const std::exception& e) {
    r = RunOutcome{};
    r.reason = std::string("unreadable results: ") + e.what();
  }
  return r;
}

void recordFailure(const std::string& run_dir, const std::string& reason, int stderr_lines) {
  const std::string tail = tailOfFile(run_dir + "/stderr.txt", stderr_lines);
  writeText(run_dir + "/failure.txt",
            reason + "\n--- last " + std::to_string(stderr_lines) + " lines of stderr.txt ---\n" + tail);
}

}  // namespace balins::ablate
