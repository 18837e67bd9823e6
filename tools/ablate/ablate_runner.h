// `balins ablate`: simulate each sequence once, run every (sequence, variant)
// pair as its own `balins run` process, and build Tables IV, V and VI.
// Folder layout: tools/ablate/ablate_plan.h.
#pragma once

#include <string>
#include <vector>

#include "tools/ablate/ablate_plan.h"
#include "tools/ablate/run_outcome.h"

namespace balins::ablate {

struct AblateOptions {
  std::string suite;             // LIST_OR_DIR of simulator configs (resolveSuite)
  std::string variants;          // DIR_OR_LIST of overlays (resolveVariants)
  std::string base = "sim_run";  // base estimator config: configs/sim_run.yaml
  std::string out;               // output folder (required)
  std::vector<unsigned long long> seeds = {1};  // simulator seeds (--seeds 1,2,3): each sequence with each
  int repeats = 1;               // runs of each (seed, sequence, variant), for the CPU time's spread
  double duration = 0.0;         // s, passed to `balins simulate --duration`; 0: config's
  int jobs = 1;                  // processes at a time
  std::string emit_jobs;         // if set: prepare, write one command per pending run here, run nothing
  bool collect = false;          // only build the tables from the run folders
  bool quiet = false;            // no progress lines
  std::string executable;        // the balins binary; empty: /proc/self/exe
  std::string command_line;      // recorded at the top of tables.md
  std::string version;           // `balins --version` of the build, for the tables' header
  SearchPath search = defaultSearchPath();
};

struct AblateSummary {
  int runs = 0;          // pairs in the plan
  int skipped = 0;       // already finished before this call
  int started = 0;       // run (or emitted) by this call
  int failed = 0;        // pairs without results when the tables were built
  std::string tables_path;  // OUT/tables.md ("" for --emit-jobs)
};

// Throws std::invalid_argument / std::runtime_error with a clear message on
// bad arguments, unknown files, invalid overlays, a failed simulation, or an
// OUT made with different settings (stale cache). A failed *run* is not an
// error: it is recorded in its folder and shows as "failed" in the tables.
AblateSummary runAblation(const AblateOptions& options);

// The outcomes of every pair of the plan (unfinished runs that have a
// stderr.txt but no failure.txt get one: jobs run from --emit-jobs).
ResultGrid collectResults(const AblationPlan& plan);

}  // namespace balins::ablate
