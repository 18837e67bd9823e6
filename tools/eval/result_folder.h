// Evaluation of a run's result folder: the ground truth and the estimated
// trajectories that `balins run` (and each run of `balins ablate`) writes.
//
// Folder layout (names are options; ".txt" is accepted as well as ".tum",
// since `balins run` writes trajectory_*.txt):
//   groundtruth.tum            ground truth (optional: loop sequences have none)
//   run.json                   `balins run` records there the ground truth it
//                              used ("groundtruth": absolute path or null),
//                              taken when the folder holds none of its own
//   trajectory_realtime.tum    causal IMU-rate poses (what a robot would use)
//   trajectory_keyframes.tum   keyframe states as they leave the window
// Each estimate found is labelled by its file stem without "trajectory_"
// ("realtime", "keyframes").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/eval/trajectory_metrics.h"
#include "tools/eval/trajectory_plots.h"

namespace balins::eval {

struct ResultFolderOptions {
  // The first that exists is the ground truth (none: no ground truth).
  std::vector<std::string> gt_names = {"groundtruth.tum", "groundtruth.txt"};
  // Looked for in this order; missing files are skipped, but at least one must exist.
  std::vector<std::string> estimate_names = {"trajectory_realtime.tum", "trajectory_keyframes.tum",
                                             "trajectory_realtime.txt", "trajectory_keyframes.txt"};
  std::string gt_path;             // if set, used instead of <folder>/<gt_names> and run.json's
  EvaluationOptions evaluation;
};

struct EvaluatedEstimate {
  std::string label;               // "realtime", "keyframes", ...
  std::string path;
  Trajectory trajectory;
  TrajectorySummary summary;       // always
  std::optional<EvaluationResult> result;  // with ground truth only
};

struct ResultFolderEvaluation {
  std::string folder;
  std::string gt_path;             // empty without ground truth
  Trajectory gt;
  std::vector<EvaluatedEstimate> estimates;
};

// "realtime" from "trajectory_realtime.tum"; "a" from "dir/a.tum".
std::string labelFromTrajectoryPath(const std::string& path);

// The ground truth a `balins run` folder records: run.json's "groundtruth";
// "" when the folder has no run.json or it records none (null, or a run.json
// written before the key existed). Throws std::runtime_error naming the path
// when the recorded file no longer exists, or on a malformed run.json.
std::string recordedGroundTruth(const std::string& folder);

// Reads and evaluates the folder. The ground truth: options.gt_path, else
// the first of <folder>/<gt_names>, else recordedGroundTruth(folder). Throws
// std::runtime_error when the folder does not exist, when no estimate is
// found (the message lists the names looked for), when the recorded ground
// truth is gone, or on any bad file (file:line from the TUM reader).
ResultFolderEvaluation evaluateResultFolder(const std::string& folder,
                                            const ResultFolderOptions& options = {});

// Writes <folder>/metrics_<label>.json for every estimate (evaluationToJson,
// or summaryToJson without ground truth); returns the paths written.
std::vector<std::string> writeResultFolderMetrics(const ResultFolderEvaluation& evaluation);

// The curves for writeTrajectoryPlots (aligned estimates with their errors).
std::vector<EstimateCurve> plotCurves(const ResultFolderEvaluation& evaluation);

}  // namespace balins::eval
