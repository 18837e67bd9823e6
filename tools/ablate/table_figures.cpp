#include "tools/ablate/table_figures.h"

#include <algorithm>
#include <functional>

namespace balins::ablate {
namespace {

using Pick = std::function<double(const RunOutcome&)>;

// One value per trial of runs[s][v] for each s in rows: the mean over those
// sequences (a single sequence: its value). Only first repeats when
// first_repeats_only.
std::vector<double> perTrial(const ResultGrid& g, const std::vector<std::size_t>& rows, std::size_t v,
                             const Pick& pick, bool first_repeats_only) {
  std::vector<double> values;
  for (std::size_t t = 0; t < g.trials.size(); ++t) {
    if (first_repeats_only && g.trials[t].repeat != 1) continue;
    double sum = 0.0;
    for (std::size_t s : rows) sum += pick(g.runs[s][v][t]);
    values.push_back(sum / static_cast<double>(rows.size()));
  }
  return values;
}

CellFigures figuresOf(const ResultGrid& g, const std::vector<std::size_t>& rows, std::size_t v) {
  CellFigures c;
  c.variant = g.variants[v];
  for (std::size_t s : rows) {
    for (const RunOutcome& r : g.runs[s][v]) {
      ++c.runs;
      c.failed += r.ok ? 0 : 1;
    }
  }
  if (c.failed > 0 || rows.empty()) return c;
  const auto seeds = [&](const Pick& pick) { return figureOf(perTrial(g, rows, v, pick, true)); };
  const auto all = [&](const Pick& pick) { return figureOf(perTrial(g, rows, v, pick, false)); };
  c.are_deg = seeds([](const RunOutcome& r) { return r.are_deg; });
  c.ate_m = seeds([](const RunOutcome& r) { return r.ate_m; });
  c.are_unaligned_deg = seeds([](const RunOutcome& r) { return r.are_unaligned_deg; });
  c.alignment_rotation_deg = seeds([](const RunOutcome& r) { return r.alignment_rotation_deg; });
  c.cpu_ms_per_keyframe = all([](const RunOutcome& r) { return r.cpu_ms_per_keyframe; });
  c.cpu_equivalent_fps = all([](const RunOutcome& r) { return r.cpu_equivalent_fps; });
  c.wall_ms_per_keyframe = all([](const RunOutcome& r) { return r.ms_per_keyframe; });
  c.iterations_per_window = all([](const RunOutcome& r) { return r.iterations_per_window; });
  c.converged_fraction = all([](const RunOutcome& r) { return r.converged_fraction; });
  c.other_load_cores = all([](const RunOutcome& r) { return r.other_load_cores; });
  return c;
}

}  // namespace

Figure figureOf(const std::vector<double>& values) {
  Figure f;
  f.count = static_cast<int>(values.size());
  if (values.empty()) return f;
  double sum = 0.0;
  for (double x : values) sum += x;
  f.mean = sum / f.count;
  if (f.count < 2) return f;
  double ss = 0.0;
  for (double x : values) ss += (x - f.mean) * (x - f.mean);
  f.std = std::sqrt(ss / (f.count - 1));
  return f;
}

std::vector<CellFigures> tableFigures(const ResultGrid& g) {
  std::vector<CellFigures> cells;
  std::vector<std::size_t> all_rows;
  for (std::size_t s = 0; s < g.sequences.size(); ++s) {
    all_rows.push_back(s);
    for (std::size_t v = 0; v < g.variants.size(); ++v) {
      cells.push_back(figuresOf(g, {s}, v));
      cells.back().sequence = g.sequences[s];
    }
  }
  for (std::size_t v = 0; v < g.variants.size(); ++v) {
    cells.push_back(figuresOf(g, all_rows, v));
    cells.back().sequence = "Average";
    cells.back().average = true;
  }
  return cells;
}

const CellFigures& cellAt(const std::vector<CellFigures>& cells, const ResultGrid& g, std::size_t s,
                          std::size_t v) {
  return cells.at(s * g.variants.size() + v);
}

std::vector<int> jobsOf(const ResultGrid& g) {
  std::vector<int> jobs;
  for (const auto& row : g.runs) {
    for (const auto& cell : row) {
      for (const RunOutcome& r : cell) {
        if (r.ok && std::find(jobs.begin(), jobs.end(), r.jobs) == jobs.end()) jobs.push_back(r.jobs);
      }
    }
  }
  std::sort(jobs.begin(), jobs.end());
  return jobs;
}

OtherLoad otherLoadOf(const ResultGrid& g) {
  OtherLoad load;
  double sum = 0.0, max_foreign = -1e300;
  for (const auto& row : g.runs) {
    for (const auto& cell : row) {
      for (const RunOutcome& r : cell) {
        if (!r.ok || std::isnan(r.other_load_cores)) continue;
        ++load.runs;
        sum += r.other_load_cores;
        max_foreign = std::max(max_foreign, r.other_load_cores - (std::max(r.jobs, 1) - 1));
      }
    }
  }
  if (load.runs == 0) return load;
  load.mean_cores = sum / load.runs;
  load.max_foreign_cores = max_foreign;
  return load;
}

}  // namespace balins::ablate
