// Markdown tables laid out like the paper's Tables IV, V and VI.
//
//   Table IV   ARE / ATE (deg / m) per sequence for FF-LINS and BA-LINS
//              (variants ff_lins* and "proposed"), and their averages.
//   Table V    average state-estimation time per keyframe (ms) and the
//              equivalent FPS (sequence duration / total processing time x
//              LiDAR frame rate, as `balins run` computes it) per sequence,
//              FF-LINS and BA-LINS, and their averages.
//   Table VI   ARE / ATE of every variant that is not ff_lins* (the ablation),
//              and its solve cost: LM iterations per window, the share of
//              windows that converged before their caps, ms per keyframe
//              (column means; "-" where a run.json does not give them).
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
// The three tables with titles, and a list of the failed runs with reasons.
std::string formatTables(const ResultGrid& grid);

}  // namespace balins::ablate
