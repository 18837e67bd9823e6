// The result of one (sequence, variant) run, read back from its folder.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "tools/ablate/ablate_plan.h"

namespace balins::ablate {

struct RunOutcome {
  bool ok = false;           // metrics.json and run.json present and readable
  std::string reason;        // why not ok ("exit status 1: ...", "no metrics.json")
  double ate_m = std::nan("");           // metrics.json ate_m.rmse (real-time trajectory)
  double are_deg = std::nan("");         // metrics.json are_deg.rmse
  // metrics.json are_unaligned_deg.rmse and alignment_rotation_deg (NaN in
  // a metrics.json written before they existed).
  double are_unaligned_deg = std::nan("");
  double alignment_rotation_deg = std::nan("");
  double ms_per_keyframe = std::nan(""); // run.json state_estimation_ms_per_keyframe (wall)
  double equivalent_fps = std::nan("");  // run.json equivalent_fps (duration / wall processing x frame rate)
  // run.json cpu_ms_per_keyframe and cpu_equivalent_fps: Table V (NaN in a
  // run.json written before they existed).
  double cpu_ms_per_keyframe = std::nan("");
  double cpu_equivalent_fps = std::nan("");
  int jobs = 0;  // jobs.txt: `balins ablate --jobs` of the run; 0: unknown (--emit-jobs)
  // run.json other_load_cores: cores busy with other processes during the
  // run (tools/dataset/machine_load.h); NaN in a run.json without it.
  double other_load_cores = std::nan("");
  double duration_s = std::nan("");      // run.json duration_s
  double processing_s = std::nan("");    // run.json processing_s
  // run.json lm_iterations_per_window and windows_converged_fraction (NaN
  // in a run.json written before they existed).
  double iterations_per_window = std::nan("");
  double converged_fraction = std::nan("");
};

// A run is finished when `balins run` wrote both metrics.json and run.json
// (run.json is its last file) and was not interrupted (a run stopped by
// SIGINT / SIGTERM writes them too, with "interrupted": true). This is what
// resuming skips on.
bool isRunFinished(const std::string& run_dir);
// Never throws: an unreadable folder is a failed outcome whose reason says
// why (first line of failure.txt when the runner recorded one).
RunOutcome readRunOutcome(const std::string& run_dir);
// Writes run_dir/failure.txt: the reason and the last lines of stderr.txt.
void recordFailure(const std::string& run_dir, const std::string& reason, int stderr_lines = 30);

// Outcomes of every run: runs[s][v][t] for sequences[s], variants[v], trials[t].
struct ResultGrid {
  std::vector<std::string> sequences;
  std::vector<std::string> variants;
  std::vector<Trial> trials;
  std::vector<std::vector<std::vector<RunOutcome>>> runs;
};

}  // namespace balins::ablate
