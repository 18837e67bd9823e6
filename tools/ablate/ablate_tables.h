// Markdown tables laid out like the paper's Tables IV, V and VI.
//
//   Table IV   ARE / ATE (deg / m) per sequence for FF-LINS and BA-LINS
//              (variants ff_lins* and "proposed"), and their averages.
//              Beside it: the ARE before the SE(3) fit and the fit's rotation.
//   Table V    the estimator's CPU time per keyframe (ms) and the equivalent
//              FPS (sequence duration / that CPU time x LiDAR frame rate, as
//              `balins run` computes them in run.json) per sequence, FF-LINS
//              and BA-LINS, and their averages.
//   Table VI   ARE / ATE of every variant that is not ff_lins* (the ablation),
//              its unaligned ARE, and its solve cost: LM iterations per
//              window, the share of windows that converged before their caps,
//              CPU ms per keyframe (column means; "-" where a run.json does
//              not give them).
// With several runs per cell (seeds, repeats) a figure is "mean ± sample
// std" (tools/ablate/table_figures.h says over which runs).
// A failed run shows "failed"; an average over a column with a failed run is
// "invalid" (as the paper writes for sigma_eps = 0.01 m). Averages are the
// plain means over the sequences of the per-sequence figures (the paper's
// average rows are that: e.g. its FF-LINS FPS 54 is the mean of its column).
// Number formats: ARE and ATE 3 decimals, time 1 decimal (ms), FPS integer.
#pragma once

#include <string>

#include "tools/ablate/run_outcome.h"

namespace balins::ablate {

std::string formatTableIV(const ResultGrid& grid);
std::string formatTableV(const ResultGrid& grid);
std::string formatTableVI(const ResultGrid& grid);
std::string formatTableVICost(const ResultGrid& grid);
// "unaligned ARE / fit rotation (deg)" of Table IV's columns (comparison) or
// Table VI's.
std::string formatUnalignedAre(const ResultGrid& grid, bool comparison);
// The three tables with titles, and a list of the failed runs with reasons.
std::string formatTables(const ResultGrid& grid);

}  // namespace balins::ablate
