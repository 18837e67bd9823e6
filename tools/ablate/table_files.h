// What tables.md says about where its figures come from, and the same
// figures as tables.csv and tables.json for scripts.
//
// tables.csv: one row per cell of tableFigures (tools/ablate/table_figures.h),
// header line first, comma-separated, no quoting (names are file stems):
//   sequence, variant, runs, failed, then for each figure F of
//   are_deg, ate_m, are_unaligned_deg, alignment_rotation_deg,
//   cpu_ms_per_keyframe, cpu_equivalent_fps, wall_ms_per_keyframe,
//   lm_iterations_per_window, windows_converged_fraction:
//   F_mean, F_std, F_count. An empty field: not available (a failed run,
//   fewer than two values for a std, a run.json without the key). The
//   average rows have sequence "Average".
// tables.json: {"format": "balins-ablate-tables/1", the header's fields,
//   "jobs": [..], "cells": [{"sequence", "variant", "runs", "failed",
//   F: {"mean", "std", "count"} ...}]} with null where the CSV is empty.
#pragma once

#include <string>
#include <vector>

#include "tools/ablate/table_figures.h"

namespace balins::ablate {

struct TablesHeader {
  std::string command_line;  // the ablate command
  std::string version;       // `balins --version` of the build that wrote the tables
  std::string cpu;           // cpuModel()
  std::string date;          // utcDate() when the tables were written
  std::string base_config;
  std::string seeds;         // "1,2,3"
  int repeats = 1;
  std::string duration;      // "14 s (--duration)" or "from each config"
  std::string runs_dir;
  std::vector<int> jobs;     // jobsOf(grid)
};

// "model name" of /proc/cpuinfo and the number of online CPUs; "unknown" elsewhere.
std::string cpuModel();
// Now, UTC, ISO 8601 to the second ("2026-12-17T21:50:07Z").
std::string utcDate();

std::string tablesMarkdownHeader(const TablesHeader& header);
std::string tablesCsv(const std::vector<CellFigures>& cells);
std::string tablesJson(const TablesHeader& header, const std::vector<CellFigures>& cells);

}  // namespace balins::ablate
