// `balins ablate`: the paper's Tables IV, V and VI over a suite of simulated
// sequences and a set of estimator variants (tools/ablate).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "git_commit.h"  // generated at build time (cmake/BalinsGitCommit.cmake)

#include "tools/ablate/ablate_runner.h"
#include "tools/ablate/file_utils.h"
#include "tools/eval/argument_parsing.h"

namespace balins::cli {
namespace {

const char* kAblateUsage =
    "usage: balins ablate --suite LIST_OR_DIR --variants DIR_OR_LIST --out DIR [options]\n"
    "       balins ablate --out DIR --collect\n"
    "\n"
    "Simulates each sequence once (cached in DIR/sequences/), runs every (sequence, variant)\n"
    "pair as its own `balins run` process (DIR/runs/<sequence>/<variant>/: resolved config,\n"
    "trajectories, metrics.json, run.json, stderr.txt, failure.txt when it failed), and writes\n"
    "DIR/tables.md laid out like the paper's Tables IV (ARE/ATE, FF-LINS vs BA-LINS), V (CPU time\n"
    "per keyframe, equivalent FPS) and VI (ARE/ATE of the ablation variants), with the build,\n"
    "CPU and date in its header and the same figures in DIR/tables.csv and DIR/tables.json. Finished runs\n"
    "(metrics.json and run.json present) are skipped, so an interrupted ablation resumes.\n"
    "\n"
    "  --suite X         comma-separated simulator configs (paths or names in configs/sim/),\n"
    "                    or a directory of them (every *.yaml)\n"
    "  --variants X      a directory of variant overlays (configs/ablation/), or a comma-separated\n"
    "                    list of paths or names; each overlay is applied over --base\n"
    "  --base FILE       base estimator config (default sim_run: configs/sim_run.yaml)\n"
    "  --out DIR         output folder\n"
    "  --jobs N          processes at a time (default 1)\n"
    "  --duration S      simulate every sequence with this duration (s) instead of its own\n"
    "  --seed N          simulator seed (default 1)\n"
    "  --seeds A,B,...   several seeds: every sequence simulated and run with each; accuracy as\n"
    "                    mean ± sample std over the seeds\n"
    "  --repeats K       run every (seed, sequence, variant) K times (default 1): Table V's CPU time\n"
    "                    as mean ± sample std over the runs\n"
    "  --emit-jobs FILE  prepare (simulate, write variant options) and write one shell command\n"
    "                    per unfinished run to FILE (for GNU parallel or a Slurm array); run nothing\n"
    "  --collect         build the tables from the run folders only (the plan in DIR/plan.txt,\n"
    "                    or --suite/--variants when given)\n"
    "  --quiet           no progress output\n"
    "\n"
    "Variant names with a meaning in the tables: sigma_0.01/0.02/0.05, selection_second/middle/\n"
    "furthest, tiny_terms, proposed (Table VI, in this order), ff_lins* (Tables IV and V, with\n"
    "proposed as BA-LINS). Exit status 0 when the tables were written, even if runs failed.\n";

unsigned long long parseSeed(const std::string& text) {
  const double seed = eval::parseNumberArgument("--seed", text);
  if (seed < 0 || seed != static_cast<double>(static_cast<unsigned long long>(seed))) {
    throw std::invalid_argument("a seed must be a whole number >= 0, got '" + text + "'");
  }
  return static_cast<unsigned long long>(seed);
}

// "1,2,3": distinct seeds in the order given.
std::vector<unsigned long long> parseSeeds(const std::string& list) {
  std::vector<unsigned long long> seeds;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const unsigned long long seed = parseSeed(item);
    if (std::find(seeds.begin(), seeds.end(), seed) != seeds.end()) {
      throw std::invalid_argument("--seeds lists seed " + item + " twice");
    }
    seeds.push_back(seed);
  }
  if (seeds.empty()) throw std::invalid_argument("--seeds needs a comma-separated list of seeds");
  return seeds;
}

}  // namespace

int runAblate(int argc, char** argv) {
  ablate::AblateOptions o;
  std::string command = "balins ablate";
  auto value = [&](int& i, const char* name) -> std::string {
    if (i + 1 >= argc) throw std::invalid_argument(std::string(name) + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    command += " " + arg;
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", kAblateUsage);
      return 0;
    } else if (arg == "--suite") {
      o.suite = value(i, "--suite");
    } else if (arg == "--variants") {
      o.variants = value(i, "--variants");
    } else if (arg == "--base") {
      o.base = value(i, "--base");
    } else if (arg == "--out") {
      o.out = value(i, "--out");
    } else if (arg == "--jobs") {
      const double jobs = eval::parseNumberArgument("--jobs", value(i, "--jobs"));
      if (jobs < 1 || jobs != static_cast<int>(jobs)) throw std::invalid_argument("--jobs needs a whole number >= 1");
      o.jobs = static_cast<int>(jobs);
    } else if (arg == "--duration") {
      o.duration = eval::parseNumberArgument("--duration", value(i, "--duration"));
      if (!(o.duration > 0.0)) throw std::invalid_argument("--duration needs a positive number of seconds");
    } else if (arg == "--seed") {
      o.seeds = {parseSeed(value(i, "--seed"))};
    } else if (arg == "--seeds") {
      o.seeds = parseSeeds(value(i, "--seeds"));
    } else if (arg == "--repeats") {
      const double repeats = eval::parseNumberArgument("--repeats", value(i, "--repeats"));
      if (repeats < 1 || repeats != static_cast<int>(repeats)) {
        throw std::invalid_argument("--repeats needs a whole number >= 1");
      }
      o.repeats = static_cast<int>(repeats);
    } else if (arg == "--emit-jobs") {
      o.emit_jobs = value(i, "--emit-jobs");
    } else if (arg == "--collect") {
      o.collect = true;
    } else if (arg == "--quiet") {
      o.quiet = true;
    } else {
      throw std::invalid_argument("unknown option '" + arg + "' (see --help)");
    }
    if (arg != "--collect" && arg != "--quiet") command += " " + std::string(argv[i]);
  }
  o.command_line = command;
  o.version = std::string("balins ") + BALINS_VERSION + " (git " + BALINS_GIT_COMMIT + ")";
  const ablate::AblateSummary s = ablate::runAblation(o);
  if (!s.tables_path.empty() && !o.quiet) {
    std::printf("%s", ablate::readTextFile(s.tables_path).c_str());
  }
  return 0;
}

}  // namespace balins::cli
