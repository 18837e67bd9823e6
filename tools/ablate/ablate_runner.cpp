#include "tools/ablate/ablate_runner.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "tools/ablate/ablate_tables.h"
#include "tools/ablate/file_utils.h"
#include "tools/ablate/process_pool.h"
#include "tools/ablate/table_files.h"

namespace balins::ablate {
namespace {

const char* kSequenceStamp = "ablate_sequence.txt";

std::string formatNumber(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

AblationPlan makePlan(const AblateOptions& o) {
  if (o.out.empty()) throw std::invalid_argument("--out is required (see --help)");
  if (o.collect && o.suite.empty() && o.variants.empty()) return readPlan(o.out);
  if (o.suite.empty()) throw std::invalid_argument("--suite is required (see --help)");
  if (o.variants.empty()) throw std::invalid_argument("--variants is required (see --help)");
  if (!(o.duration >= 0.0)) throw std::invalid_argument("--duration must be positive");
  AblationPlan plan;
  plan.out_dir = absolutePath(o.out);
  plan.sequences = resolveSuite(o.suite, o.search);
  plan.variants = resolveVariants(o.variants, o.search);
  sortVariants(&plan.variants);
  plan.base_config = resolveBaseConfig(o.base, o.search);
  if (o.seeds.empty()) throw std::invalid_argument("--seeds needs at least one seed");
  if (o.repeats < 1) throw std::invalid_argument("--repeats must be >= 1");
  plan.seeds = o.seeds;
  plan.repeats = o.repeats;
  plan.duration = o.duration;
  return plan;
}

// Seeds and repeats set the folder layout: an OUT made with others is refused.
void checkSameLayout(const AblationPlan& plan) {
  if (!fileExists(plan.out_dir + "/plan.txt")) return;
  const AblationPlan old = readPlan(plan.out_dir);
  if (old.seeds != plan.seeds || old.repeats != plan.repeats) {
    throw std::runtime_error(plan.out_dir + "/plan.txt was made with other seeds or repeats (" +
                             std::to_string(old.seeds.size()) + " seed(s), " + std::to_string(old.repeats) +
                             " repeat(s)); use another --out");
  }
}

std::string sequenceStamp(const AblationPlan& plan, const SequenceSpec& s, unsigned long long seed) {
  return "config " + s.config_path + "\nseed " + std::to_string(seed) + "\nduration " +
         (plan.duration > 0.0 ? formatNumber(plan.duration) : std::string("from config")) + "\n";
}

// " (seed 2, repeat 3)" for plans with several of either; "" otherwise.
std::string trialName(const AblationPlan& plan, const Trial& t) {
  std::string parts;
  if (plan.seeds.size() > 1) parts += "seed " + std::to_string(t.seed);
  if (plan.repeats > 1) parts += (parts.empty() ? "" : ", ") + std::string("repeat ") + std::to_string(t.repeat);
  return parts.empty() ? "" : " (" + parts + ")";
}

void say(const AblateOptions& o, const std::string& text) {
  if (!o.quiet) std::fprintf(stderr, "ablate: %s\n", text.c_str());
}

// Variant option files; a changed variant over existing runs is refused.
void writeVariantOptions(const AblationPlan& plan) {
  makeDirectories(plan.out_dir + "/variants");
  for (const VariantSpec& v : plan.variants) {
    const std::string text = variantOptionsYaml(plan.base_config, v.overlay_path);
    const std::string path = variantOptionsPath(plan, v.name);
    if (fileExists(path) && readTextFile(path) != text) {
      bool has_runs = false;
      for (const SequenceSpec& s : plan.sequences) has_runs = has_runs || directoryExists(runDir(plan, s.name, v.name));
      if (has_runs) {
        throw std::runtime_error("variant '" + v.name + "' (" + v.overlay_path + " over " + plan.base_config +
                                 ") differs from " + path + " that the runs in " + plan.out_dir +
                                 "/runs were made with; use another --out or delete those runs");
      }
    }
    writeText(path, text);
  }
}

std::vector<std::pair<SequenceSpec, unsigned long long>> sequenceSeeds(const AblationPlan& plan) {
  std::vector<std::pair<SequenceSpec, unsigned long long>> out;
  for (const SequenceSpec& s : plan.sequences) {
    for (unsigned long long seed : plan.seeds) out.emplace_back(s, seed);
  }
  return out;
}

// Simulates the sequences not cached yet (into <name>.partial, renamed when
// complete, so a present folder is a complete one).
void simulateSequences(const AblationPlan& plan, const AblateOptions& o, const std::string& exe) {
  makeDirectories(plan.out_dir + "/sequences");
  std::vector<ProcessJob> jobs;
  std::vector<std::string> errors;
  int done = 0, pending = 0;
  for (const auto& [s, seed] : sequenceSeeds(plan)) {
    const std::string dir = sequenceDir(plan, s.name, seed);
    const std::string stamp = sequenceStamp(plan, s, seed);
    if (directoryExists(dir)) {
      const std::string stamp_path = dir + "/" + kSequenceStamp;
      if (!fileExists(stamp_path) || readTextFile(stamp_path) != stamp) {
        throw std::runtime_error("sequence folder " + dir + " was not made with the same settings (" + stamp_path +
                                 " differs from: " + stamp + "); use another --out or delete it");
      }
      continue;
    }
    ++pending;
    const std::string partial = dir + ".partial";
    removeTree(partial);
    ProcessJob job;
    job.argv = {exe, "simulate", "--config", s.config_path, "--seed", std::to_string(seed), "--out", partial,
                "--quiet"};
    if (plan.duration > 0.0) {
      job.argv.push_back("--duration");
      job.argv.push_back(formatNumber(plan.duration));
    }
    job.stdout_path = partial + ".stdout.txt";
    job.stderr_path = partial + ".stderr.txt";
    job.done = [&, s, dir, partial, stamp, job_stderr = job.stderr_path](int status) {
      ++done;
      if (status != 0 || !directoryExists(partial)) {
        errors.push_back("simulating " + s.name + " (" + s.config_path + ") failed with exit status " +
                         std::to_string(status) + ":\n" + tailOfFile(job_stderr, 15));
        say(o, "sequence " + std::to_string(done) + "/" + std::to_string(pending) + " " + s.name + ": FAILED");
        return;
      }
      writeText(partial + "/" + kSequenceStamp, stamp);
      if (::rename(partial.c_str(), dir.c_str()) != 0) errors.push_back("cannot rename " + partial + " to " + dir);
      ::unlink((partial + ".stdout.txt").c_str());
      ::unlink(job_stderr.c_str());
      say(o, "sequence " + std::to_string(done) + "/" + std::to_string(pending) + " " + s.name + " simulated");
    };
    jobs.push_back(job);
  }
  if (jobs.empty()) return;
  say(o, "simulating " + std::to_string(jobs.size()) + " sequence(s) into " + plan.out_dir + "/sequences");
  runProcessJobs(jobs, o.jobs);
  if (!errors.empty()) throw std::runtime_error(errors.front());
}

struct RunKey {
  const SequenceSpec* sequence;
  const VariantSpec* variant;
  Trial trial;
};

// Every run of the plan, trial-major: a first pass over all pairs finishes
// before any repeat starts, so a stopped ablation has whole passes.
std::vector<RunKey> runKeys(const AblationPlan& plan) {
  std::vector<RunKey> keys;
  for (const Trial& t : trialsOf(plan)) {
    for (const SequenceSpec& s : plan.sequences) {
      for (const VariantSpec& v : plan.variants) keys.push_back({&s, &v, t});
    }
  }
  return keys;
}

std::vector<std::string> runArguments(const AblationPlan& plan, const std::string& exe, const std::string& seq,
                                      const std::string& variant, const Trial& trial) {
  return {exe,      "run", sequenceDir(plan, seq, trial.seed), "--config", variantOptionsPath(plan, variant),
          "--out", runDir(plan, seq, variant, trial), "--quiet"};
}

// Clears what a previous unfinished attempt left, so results are never mixed.
void prepareRunDir(const std::string& dir) {
  makeDirectories(dir);
  for (const char* f : {"metrics.json", "metrics_keyframes.json", "run.json", "failure.txt", "jobs.txt"}) {
    ::unlink((dir + "/" + f).c_str());
  }
}

std::string outcomeText(const RunOutcome& r) {
  char buf[160];
  if (!r.ok) return "FAILED: " + r.reason;
  std::snprintf(buf, sizeof buf, "ok, ARE %.3f deg, ATE %.3f m, %.1f CPU ms/keyframe, %.0f FPS", r.are_deg, r.ate_m,
                r.cpu_ms_per_keyframe, r.cpu_equivalent_fps);
  return buf;
}

std::string seedList(const AblationPlan& plan) {
  std::string text;
  for (unsigned long long seed : plan.seeds) text += (text.empty() ? "" : ",") + std::to_string(seed);
  return text;
}

// tables.md, tables.csv and tables.json; returns the path of tables.md.
std::string writeTablesFiles(const AblationPlan& plan, const AblateOptions& o, const ResultGrid& grid) {
  TablesHeader h;
  h.command_line = o.command_line;
  h.version = o.version;
  h.cpu = cpuModel();
  h.date = utcDate();
  h.base_config = plan.base_config;
  h.seeds = seedList(plan);
  h.repeats = plan.repeats;
  h.duration = plan.duration > 0.0 ? formatNumber(plan.duration) + " s (--duration)" : "from each config";
  h.runs_dir = plan.out_dir + "/runs";
  h.jobs = jobsOf(grid);
  const std::vector<CellFigures> cells = tableFigures(grid);
  writeText(plan.out_dir + "/tables.csv", tablesCsv(cells));
  writeText(plan.out_dir + "/tables.json", tablesJson(h, cells));
  const std::string path = plan.out_dir + "/tables.md";
  writeText(path, tablesMarkdownHeader(h) + formatTables(grid));
  return path;
}

}  // namespace

ResultGrid collectResults(const AblationPlan& plan) {
  ResultGrid grid;
  for (const SequenceSpec& s : plan.sequences) grid.sequences.push_back(s.name);
  for (const VariantSpec& v : plan.variants) grid.variants.push_back(v.name);
  grid.trials = trialsOf(plan);
  for (const SequenceSpec& s : plan.sequences) {
    std::vector<std::vector<RunOutcome>> row;
    for (const VariantSpec& v : plan.variants) {
      std::vector<RunOutcome> cell;
      for (const Trial& t : grid.trials) {
        const std::string dir = runDir(plan, s.name, v.name, t);
        if (!isRunFinished(dir) && fileExists(dir + "/stderr.txt") && !fileExists(dir + "/failure.txt")) {
          recordFailure(dir, std::string("no ") + (fileExists(dir + "/metrics.json") ? "run.json" : "metrics.json") +
                                 " (run not finished or failed)");
        }
        cell.push_back(readRunOutcome(dir));
      }
      row.push_back(cell);
    }
    grid.runs.push_back(row);
  }
  return grid;
}

AblateSummary runAblation(const AblateOptions& o) {
  if (o.jobs < 1) throw std::invalid_argument("--jobs must be >= 1");
  if (o.collect && !o.emit_jobs.empty()) throw std::invalid_argument("--collect and --emit-jobs exclude each other");
  const AblationPlan plan = makePlan(o);
  AblateSummary summary;
  summary.runs = static_cast<int>(plan.sequences.size() * plan.variants.size() * trialsOf(plan).size());
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  if (!o.collect) {
    const std::string exe = o.executable.empty() ? selfExecutable() : o.executable;
    makeDirectories(plan.out_dir);
    checkSameLayout(plan);
    writeVariantOptions(plan);  // validates every overlay before anything runs
    simulateSequences(plan, o, exe);  // refuses a cache made with other settings
    writeText(plan.out_dir + "/plan.txt", planToText(plan));

    std::vector<ProcessJob> jobs;
    std::string emitted;
    for (const RunKey& key : runKeys(plan)) {
      const std::string& seq = key.sequence->name;
      const std::string& variant = key.variant->name;
      const std::string dir = runDir(plan, seq, variant, key.trial);
      if (isRunFinished(dir)) {
        ++summary.skipped;
        continue;
      }
      const std::vector<std::string> argv = runArguments(plan, exe, seq, variant, key.trial);
      std::string command;
      for (const std::string& a : argv) command += (command.empty() ? "" : " ") + shellQuote(a);
      if (!o.emit_jobs.empty()) {
        emitted += "mkdir -p " + shellQuote(dir) + " && " + command + " > " + shellQuote(dir + "/stdout.txt") +
                   " 2> " + shellQuote(dir + "/stderr.txt") + "\n";
        ++summary.started;
        continue;
      }
      prepareRunDir(dir);
      writeText(dir + "/command.txt", command + "\n");
      writeText(dir + "/jobs.txt", std::to_string(o.jobs) + "\n");
      ProcessJob job;
      job.argv = argv;
      job.stdout_path = dir + "/stdout.txt";
      job.stderr_path = dir + "/stderr.txt";
      const std::string name = seq + " / " + variant + trialName(plan, key.trial);
      job.done = [&, dir, name](int status) {
        ++summary.started;
        if (status != 0) {
          recordFailure(dir, "exit status " + std::to_string(status));
        } else if (!isRunFinished(dir)) {
          recordFailure(dir, "exit status 0 but no metrics.json / run.json");
        }
        char head[64];
        std::snprintf(head, sizeof head, "[%d/%zu, %.0f s] ", summary.started, jobs.size(), elapsed());
        say(o, head + name + ": " + outcomeText(readRunOutcome(dir)));
      };
      jobs.push_back(job);
    }
    if (!o.emit_jobs.empty()) {
      writeText(o.emit_jobs, emitted);
      say(o, std::to_string(summary.started) + " command(s) written to " + o.emit_jobs + " (" +
                 std::to_string(summary.skipped) + " finished runs left out); run them, e.g. `parallel -j N < " +
                 o.emit_jobs + "`, then `balins ablate --out " + plan.out_dir + " --collect`");
      return summary;
    }
    say(o, std::to_string(jobs.size()) + " run(s) to do, " + std::to_string(summary.skipped) +
               " already finished, " + std::to_string(o.jobs) + " at a time");
    runProcessJobs(jobs, o.jobs);
  }

  const ResultGrid grid = collectResults(plan);
  for (const auto& row : grid.runs) {
    for (const auto& cell : row) {
      for (const RunOutcome& r : cell) summary.failed += r.ok ? 0 : 1;
    }
  }
  summary.tables_path = writeTablesFiles(plan, o, grid);
  say(o, "tables written to " + summary.tables_path + " (" + std::to_string(summary.failed) + " failed run(s))");
  return summary;
}

}  // namespace balins::ablate
