// The figures of Tables IV, V and VI, computed once for tables.md,
// tables.csv and tables.json: one CellFigures per (sequence, variant) and
// one per variant for its average over the sequences.
//
// Spread: the accuracy (ARE, ATE, unaligned ARE, the fit's rotation) is
// taken over the seeds, from each seed's first repeat (the estimator is
// deterministic: repeats give the same trajectory); the cost (CPU and wall
// time, iterations, converged share) over every run (seeds x repeats). A
// variant's average is the mean over the sequences of each run's figure,
// per trial, and its spread that of these per-trial means.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "tools/ablate/run_outcome.h"

namespace balins::ablate {

struct Figure {
  double mean = std::nan("");  // NaN when a run does not give the figure (older run.json)
  double std = std::nan("");   // sample standard deviation; NaN with fewer than two values
  int count = 0;               // values it is made of
};
// Mean and sample standard deviation of values (NaN if one is NaN).
Figure figureOf(const std::vector<double>& values);

struct CellFigures {
  std::string sequence;  // "Average" for a variant's average row
  std::string variant;
  bool average = false;
  int runs = 0;    // runs the cell is made of (an average: of the whole column)
  int failed = 0;  // of them failed: the figures are NaN
  Figure are_deg, ate_m, are_unaligned_deg, alignment_rotation_deg;  // over seeds
  Figure cpu_ms_per_keyframe, cpu_equivalent_fps, wall_ms_per_keyframe, iterations_per_window,
      converged_fraction, other_load_cores;  // over every run
};

// Cells sequence-major in grid order, then one average per variant.
std::vector<CellFigures> tableFigures(const ResultGrid& grid);
// The cell of (sequence s, variant v), or the average of v when s is the
// number of sequences.
const CellFigures& cellAt(const std::vector<CellFigures>& cells, const ResultGrid& grid, std::size_t s,
                          std::size_t v);
// The distinct `--jobs` values the grid's runs were made with, ascending (0: unknown).
std::vector<int> jobsOf(const ResultGrid& grid);

// The machine's other load over the finished runs that recorded it.
struct OtherLoad {
  int runs = 0;              // runs with other_load_cores
  double mean_cores = std::nan("");
  // The largest load beyond the ablation's own other jobs (--jobs - 1 runs
  // beside each one; --jobs unknown counts as 1), in cores.
  double max_foreign_cores = std::nan("");
};
OtherLoad otherLoadOf(const ResultGrid& grid);

}  // namespace balins::ablate
