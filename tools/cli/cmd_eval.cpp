// `balins eval GT EST` or `balins eval RESULT_DIR`: trajectory accuracy (ATE,
// ARE, RPE, end-to-end) as a table, optionally as JSON and plots. Definitions: tools/eval/trajectory_metrics.h.
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/eval/argument_parsing.h"
#include "tools/eval/metrics_report.h"
#include "tools/eval/result_folder.h"
#include "tools/eval/trajectory_metrics.h"
#include "tools/eval/trajectory_plots.h"
#include "tools/eval/tum_trajectory.h"

namespace balins::cli {
namespace {

const char* kEvalUsage =
    "usage: balins eval GT EST [options]     ground truth and estimate, TUM files\n"
    "       balins eval RESULT_DIR [options] a `balins run` folder against the ground truth its\n"
    "                                        run.json records (the run's groundtruth.txt)\n"
    "       balins eval --no-gt EST|RESULT_DIR [--json FILE]   end-to-end error only (loop sequences)\n"
    "\n"
    "  --gt FILE                with RESULT_DIR: this ground truth instead of the recorded one\n"
    "  --est FILE               with RESULT_DIR: the estimate, in RESULT_DIR unless absolute\n"
    "                           (default trajectory_realtime.txt; trajectory_keyframes.txt also there)\n"
    "  --max-dt S               association tolerance in s (default 0.005)\n"
    "  --align se3|sim3|none    alignment of the estimate's positions (default se3, as evo -a)\n"
    "  --rpe-segments L1,L2,..  RPE segment lengths in m (default 50,100,150,200,250,300)\n"
    "  --rpe-stride N           every N-th matched pose starts an RPE segment (default 1)\n"
    "  --json FILE              also write the metrics as JSON (format balins-eval/1)\n"
    "  --plot DIR               also write the SVG plots into DIR\n"
    "  --label NAME             name of the estimate in the plots (default: estimate)\n"
    "\n"
    "ATE: RMSE of |p_est - p_gt| after alignment (m); ARE: RMSE of angle(R_gt^-1 R_est) (deg);\n"
    "RPE: KITTI-style over travelled-distance segments (%, deg/100 m); end-to-end: |p_end - p_start|.\n";

// The estimate of a result folder: est_name in it, or the real-time
// trajectory (the one the run's metrics.json evaluates).
std::string folderEstimate(const std::string& folder, const std::string& est_name) {
  const std::filesystem::path name(est_name.empty() ? "trajectory_realtime.txt" : est_name);
  return name.is_absolute() ? name.string() : (std::filesystem::path(folder) / name).string();
}

// The ground truth of a result folder: gt_flag, else the recorded one.
std::string folderGroundTruth(const std::string& folder, const std::string& gt_flag) {
  if (!gt_flag.empty()) return gt_flag;
  const std::string recorded = eval::recordedGroundTruth(folder);
  if (recorded.empty()) {
    throw std::runtime_error(folder + "/run.json records no ground truth (its input had none, or there is no run.json):"
                             " pass --gt FILE, or --no-gt for the end-to-end error only");
  }
  return recorded;
}

}  // namespace

int runEval(int argc, char** argv) {
  eval::EvaluationOptions options;
  std::vector<std::string> positional;
  std::string json_path, plot_dir, label = "estimate", gt_flag, est_name;
  bool no_gt = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + ": missing value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kEvalUsage, stdout);
      return 0;
    } else if (arg == "--max-dt") {
      options.max_dt = eval::parseNumberArgument(arg, value());
    } else if (arg == "--align") {
      options.alignment = eval::parseAlignmentMode(value());
    } else if (arg == "--rpe-segments") {
      options.rpe_segment_lengths = eval::parseNumberListArgument(arg, value());
    } else if (arg == "--rpe-stride") {
      const double stride = eval::parseNumberArgument(arg, value());
      if (stride < 1 || stride != double(std::size_t(stride))) {
        throw std::invalid_argument("--rpe-stride: expected an integer >= 1");
      }
      options.rpe_start_stride = std::size_t(stride);
    } else if (arg == "--json") {
      json_path = value();
    } else if (arg == "--plot") {
      plot_dir = value();
    } else if (arg == "--label") {
      label = value();
    } else if (arg == "--gt") {
      gt_flag = value();
    } else if (arg == "--est") {
      est_name = value();
    } else if (arg == "--no-gt") {
      no_gt = true;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "balins eval: unknown option '%s'\n\n%s", arg.c_str(), kEvalUsage);
      return 2;
    } else {
      positional.push_back(arg);
    }
  }
  const bool folder = positional.size() == 1 && std::filesystem::is_directory(positional[0]);
  if (positional.size() != (no_gt || folder ? 1u : 2u)) {
    std::fputs(kEvalUsage, stderr);
    return 2;
  }
  if ((!gt_flag.empty() || !est_name.empty()) && !folder) {
    throw std::invalid_argument("--gt and --est choose files of a RESULT_DIR, and " + positional[0] + " is not a folder");
  }
  if (no_gt && !gt_flag.empty()) throw std::invalid_argument("--gt and --no-gt contradict each other");
  std::string gt_path, est_path = positional.back();
  if (folder) {
    est_path = folderEstimate(positional[0], est_name);
    if (!no_gt) gt_path = folderGroundTruth(positional[0], gt_flag);
  } else if (!no_gt) {
    gt_path = positional[0];
  }

  if (no_gt) {
    const eval::Trajectory est = eval::readTumTrajectory(est_path);
    const eval::TrajectorySummary summary = eval::summarizeTrajectory(est);
    std::printf("estimate: %s\n%s", est_path.c_str(), eval::formatSummaryTable(summary).c_str());
    if (!json_path.empty()) eval::writeTextFile(json_path, eval::summaryToJson(summary));
    if (!plot_dir.empty()) {
      for (const auto& path : eval::writeTrajectoryPlots({}, {{label, est, {}}}, plot_dir)) {
        std::printf("plot: %s\n", path.c_str());
      }
    }
    return 0;
  }

  const eval::Trajectory gt = eval::readTumTrajectory(gt_path);
  const eval::Trajectory est = eval::readTumTrajectory(est_path);
  const eval::EvaluationResult result = eval::evaluateTrajectory(gt, est, options);
  std::printf("ground truth: %s\nestimate:     %s\n%s", gt_path.c_str(), est_path.c_str(),
              eval::formatEvaluationTable(result).c_str());
  if (!json_path.empty()) {
    eval::writeTextFile(json_path, eval::evaluationToJson(result));
    std::printf("metrics: %s\n", json_path.c_str());
  }
  if (!plot_dir.empty()) {
    for (const auto& path :
         eval::writeTrajectoryPlots(gt, {eval::curveFromEvaluation(label, result)}, plot_dir)) {
      std::printf("plot: %s\n", path.c_str());
    }
  }
  return 0;
}

}  // namespace balins::cli
