// `balins plot`: SVG figures of estimated trajectories against ground truth
// (top view, height, position and attitude errors; tools/eval/trajectory_plots.h).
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

namespace fs = std::filesystem;

const char* kPlotUsage =
    "usage: balins plot RESULT_DIR [options]        a run's result folder\n"
    "       balins plot --gt GT --est EST [--est ...] --out DIR\n"
    "\n"
    "  --gt FILE                ground truth (TUM); default RESULT_DIR/groundtruth.tum (or .txt),\n"
    "                           else the one `balins run` recorded in RESULT_DIR/run.json\n"
    "  --est [LABEL=]FILE       an estimate (TUM); repeat to compare several (label: file stem)\n"
    "  --out DIR                output folder (default RESULT_DIR/plots)\n"
    "  --gt-name NAME           ground-truth file in a result folder (default groundtruth.tum|.txt)\n"
    "  --est-names A,B          estimate files looked for in a result folder (default\n"
    "                           trajectory_realtime.tum,trajectory_keyframes.tum and the same .txt)\n"
    "  --align se3|sim3|none    alignment before plotting (default se3)\n"
    "  --max-dt S               association tolerance in s (default 0.005)\n"
    "  --title TEXT             start of every figure title (default: the folder name)\n"
    "\n"
    "Writes trajectory_top.svg, trajectory_height.svg and, with ground truth,\n"
    "position_errors.svg and attitude_errors.svg.\n";

struct NamedFile {
  std::string label;
  std::string path;
};

NamedFile parseEstimateArgument(const std::string& text) {
  const auto eq = text.find('=');
  if (eq != std::string::npos && eq > 0 && !fs::exists(text)) return {text.substr(0, eq), text.substr(eq + 1)};
  return {eval::labelFromTrajectoryPath(text), text};
}

std::vector<std::string> splitCommaList(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma - start);
    if (!item.empty()) items.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

}  // namespace

int runPlot(int argc, char** argv) {
  eval::EvaluationOptions options;
  std::string result_dir, gt_path, out_dir, title;
  bool title_given = false;
  const eval::ResultFolderOptions defaults;
  std::vector<std::string> gt_names = defaults.gt_names;
  std::vector<std::string> est_names = defaults.estimate_names;
  std::vector<NamedFile> estimates;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + ": missing value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kPlotUsage, stdout);
      return 0;
    } else if (arg == "--gt") {
      gt_path = value();
    } else if (arg == "--est") {
      estimates.push_back(parseEstimateArgument(value()));
    } else if (arg == "--out") {
      out_dir = value();
    } else if (arg == "--gt-name") {
      gt_names = {value()};
    } else if (arg == "--est-names") {
      est_names = splitCommaList(value());
    } else if (arg == "--align") {
      options.alignment = eval::parseAlignmentMode(value());
    } else if (arg == "--max-dt") {
      options.max_dt = eval::parseNumberArgument(arg, value());
    } else if (arg == "--title") {
      title = value();
      title_given = true;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "balins plot: unknown option '%s'\n\n%s", arg.c_str(), kPlotUsage);
      return 2;
    } else if (result_dir.empty()) {
      result_dir = arg;
    } else {
      std::fputs(kPlotUsage, stderr);
      return 2;
    }
  }

  eval::Trajectory gt;
  std::vector<eval::EstimateCurve> curves;
  auto report = [](const std::string& label, const std::string& path, const eval::TrajectorySummary& summary,
                   const eval::EvaluationResult* r) {
    if (r) {
      std::printf("%-12s ATE %.4f m, ARE %.4f deg over %zu matched poses (%s)\n", label.c_str(),
                  r->ate_m.rmse, r->are_deg.rmse, r->matched_poses, path.c_str());
    } else {
      std::printf("%-12s end-to-end %.4f m, path %.2f m (%s, no ground truth)\n", label.c_str(),
                  summary.end_to_end_m, summary.path_length, path.c_str());
    }
  };
  if (!result_dir.empty() && estimates.empty()) {
    eval::ResultFolderOptions folder_options;
    folder_options.gt_names = gt_names;
    folder_options.estimate_names = est_names;
    folder_options.gt_path = gt_path;
    folder_options.evaluation = options;
    const eval::ResultFolderEvaluation folder = eval::evaluateResultFolder(result_dir, folder_options);
    for (const auto& e : folder.estimates) report(e.label, e.path, e.summary, e.result ? &*e.result : nullptr);
    gt = folder.gt;
    curves = eval::plotCurves(folder);
  } else {
    for (const auto& name : gt_names) {
      if (result_dir.empty() || !gt_path.empty()) break;
      if (fs::exists(fs::path(result_dir) / name)) gt_path = (fs::path(result_dir) / name).string();
    }
    if (!result_dir.empty() && gt_path.empty()) gt_path = eval::recordedGroundTruth(result_dir);
    if (estimates.empty() || (result_dir.empty() && out_dir.empty())) {
      std::fputs(kPlotUsage, stderr);
      return 2;
    }
    if (!gt_path.empty()) gt = eval::readTumTrajectory(gt_path);
    for (const auto& e : estimates) {
      const eval::Trajectory est = eval::readTumTrajectory(e.path);
      if (gt.empty()) {
        report(e.label, e.path, eval::summarizeTrajectory(est), nullptr);
        curves.push_back({e.label, est, {}});
      } else {
        const eval::EvaluationResult r = eval::evaluateTrajectory(gt, est, options);
        report(e.label, e.path, eval::summarizeTrajectory(est), &r);
        curves.push_back(eval::curveFromEvaluation(e.label, r));
      }
    }
  }
  if (!result_dir.empty()) {
    if (out_dir.empty()) out_dir = (fs::path(result_dir) / "plots").string();
    if (!title_given) title = fs::weakly_canonical(result_dir).filename().string();
  }
  for (const auto& path : eval::writeTrajectoryPlots(gt, curves, out_dir, title)) {
    std::printf("plot: %s\n", path.c_str());
  }
  return 0;
}

}  // namespace balins::cli
