#include "tools/eval/result_folder.h"

#include <filesystem>
#include <stdexcept>

#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"

namespace balins::eval {

namespace fs = std::filesystem;

std::string labelFromTrajectoryPath(const std::string& path) {
  std::string stem = fs::path(path).stem().string();
  const std::string prefix = "trajectory_";
  if (stem.rfind(prefix, 0) == 0 && stem.size() > prefix.size()) stem = stem.substr(prefix.size());
  return stem;
}

std::string recordedGroundTruth(const std::string& folder) {
  const fs::path run_json = fs::path(folder) / "run.json";
  if (!fs::exists(run_json)) return "";
  const std::string what = run_json.string();
  const JsonValue run = JsonValue::parseFile(what);
  if (!run.has("groundtruth") || run.at("groundtruth", what).isNull()) return "";
  const std::string path = run.at("groundtruth", what).asString(what + ": groundtruth");
  if (!fs::exists(path)) {
    throw std::runtime_error(what + " records the ground truth " + path +
                             ", which no longer exists (moved or deleted?): give it with --gt FILE");
  }
  return path;
}

ResultFolderEvaluation evaluateResultFolder(const std::string& folder,
                                            const ResultFolderOptions& options) {
  if (!fs::is_directory(folder)) throw std::runtime_error(folder + ": not a folder");
  ResultFolderEvaluation out;
  out.folder = folder;
  if (!options.gt_path.empty()) {
    out.gt_path = options.gt_path;
  } else {
    for (const auto& name : options.gt_names) {
      if (fs::exists(fs::path(folder) / name)) {
        out.gt_path = (fs::path(folder) / name).string();
        break;
      }
    }
    if (out.gt_path.empty()) out.gt_path = recordedGroundTruth(folder);
  }
  if (!out.gt_path.empty()) out.gt = readTumTrajectory(out.gt_path);

  for (const auto& name : options.estimate_names) {
    const fs::path path = fs::path(folder) / name;
    if (!fs::exists(path)) continue;
    EvaluatedEstimate e;
    e.label = labelFromTrajectoryPath(name);
    e.path = path.string();
    e.trajectory = readTumTrajectory(e.path);
    e.summary = summarizeTrajectory(e.trajectory);
    if (!out.gt.empty()) e.result = evaluateTrajectory(out.gt, e.trajectory, options.evaluation);
    out.estimates.push_back(std::move(e));
  }
  if (out.estimates.empty()) {
    std::string looked;
    for (const auto& name : options.estimate_names) looked += " " + name;
    throw std::runtime_error(folder + ": no estimate found (looked for" + looked + ")");
  }
  return out;
}

std::vector<std::string> writeResultFolderMetrics(const ResultFolderEvaluation& evaluation) {
  std::vector<std::string> written;
  for (const auto& e : evaluation.estimates) {
    const std::string path = (fs::path(evaluation.folder) / ("metrics_" + e.label + ".json")).string();
    writeTextFile(path, e.result ? evaluationToJson(*e.result) : summaryToJson(e.summary));
    written.push_back(path);
  }
  return written;
}

std::vector<EstimateCurve> plotCurves(const ResultFolderEvaluation& evaluation) {
  std::vector<EstimateCurve> curves;
  for (const auto& e : evaluation.estimates) {
    curves.push_back(e.result ? curveFromEvaluation(e.label, *e.result)
                              : EstimateCurve{e.label, e.trajectory, {}});
  }
  return curves;
}

}  // namespace balins::eval
