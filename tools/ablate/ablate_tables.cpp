#include "tools/ablate/ablate_tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <vector>

#include "tools/ablate/ablate_plan.h"
#include "tools/ablate/table_figures.h"

namespace balins::ablate {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// "0.410", or "0.410 ± 0.012" when the figure has a spread; "-" when a run
// does not give it.
std::string shown(const Figure& f, int decimals, double scale = 1.0) {
  if (std::isnan(f.mean)) return "-";
  std::string text = fixed(scale * f.mean, decimals);
  if (f.count > 1 && !std::isnan(f.std)) text += " ± " + fixed(scale * f.std, decimals);
  return text;
}

// A failed run makes its cell "failed" and its column's average "invalid"
// (as the paper writes for sigma_eps = 0.01 m).
std::string cellText(const CellFigures& c, const std::function<std::string(const CellFigures&)>& text) {
  if (c.failed > 0) return c.average ? "invalid" : "failed";
  return text(c);
}

// Columns of Tables IV and V: FF-LINS variants, then the proposed method.
std::vector<std::size_t> comparisonColumns(const ResultGrid& g) {
  std::vector<std::size_t> cols;
  for (std::size_t v = 0; v < g.variants.size(); ++v) {
    if (isFfLinsVariant(g.variants[v])) cols.push_back(v);
  }
  for (std::size_t v = 0; v < g.variants.size(); ++v) {
    if (g.variants[v] == "proposed") cols.push_back(v);
  }
  return cols;
}

std::vector<std::size_t> ablationColumns(const ResultGrid& g) {
  std::vector<std::size_t> cols;
  for (std::size_t v = 0; v < g.variants.size(); ++v) {
    if (!isFfLinsVariant(g.variants[v])) cols.push_back(v);
  }
  return cols;
}

std::string header(const std::string& corner, const ResultGrid& g, const std::vector<std::size_t>& cols) {
  std::string h = "| " + corner + " |", rule = "|---|";
  for (std::size_t v : cols) {
    h += " " + variantLabel(g.variants[v]) + " |";
    rule += "---|";
  }
  return h + "\n" + rule + "\n";
}

// One row per sequence and the average row, each cell text(figures).
std::string gridTable(const std::string& corner, const ResultGrid& g, const std::vector<std::size_t>& cols,
                      const std::function<std::string(const CellFigures&)>& text) {
  if (cols.empty()) return "(no variant of this table in the ablation)\n";
  const std::vector<CellFigures> cells = tableFigures(g);
  std::string t = header(corner, g, cols);
  for (std::size_t s = 0; s <= g.sequences.size(); ++s) {
    t += s < g.sequences.size() ? "| *" + g.sequences[s] + "* |" : "| Average |";
    for (std::size_t v : cols) t += " " + cellText(cellAt(cells, g, s, v), text) + " |";
    t += "\n";
  }
  return t;
}

std::string areAte(const CellFigures& c) { return shown(c.are_deg, 3) + " / " + shown(c.ate_m, 3); }

std::string unalignedAre(const CellFigures& c) {
  return shown(c.are_unaligned_deg, 3) + " / " + shown(c.alignment_rotation_deg, 3);
}

}  // namespace

std::string formatTableIV(const ResultGrid& grid) {
  return gridTable("ARE / ATE (deg / m)", grid, comparisonColumns(grid), areAte);
}

std::string formatTableVI(const ResultGrid& grid) {
  return gridTable("ARE / ATE (deg / m)", grid, ablationColumns(grid), areAte);
}

std::string formatUnalignedAre(const ResultGrid& grid, bool comparison) {
  return gridTable("unaligned ARE / fit rotation (deg)", grid,
                   comparison ? comparisonColumns(grid) : ablationColumns(grid), unalignedAre);
}

std::string formatTableVICost(const ResultGrid& g) {
  const std::vector<std::size_t> cols = ablationColumns(g);
  if (cols.empty()) return "(no variant of this table in the ablation)\n";
  const std::vector<CellFigures> cells = tableFigures(g);
  std::string t = header("Average over the sequences", g, cols);
  const auto row = [&](const std::string& name, const std::function<std::string(const CellFigures&)>& text) {
    t += "| " + name + " |";
    for (std::size_t v : cols) t += " " + cellText(cellAt(cells, g, g.sequences.size(), v), text) + " |";
    t += "\n";
  };
  row("LM iterations per window", [](const CellFigures& c) { return shown(c.iterations_per_window, 1); });
  row("Windows converged before the caps (%)",
      [](const CellFigures& c) { return shown(c.converged_fraction, 0, 100.0); });
  row("Estimator CPU time per keyframe (ms)", [](const CellFigures& c) { return shown(c.cpu_ms_per_keyframe, 1); });
  return t;
}

std::string formatTableV(const ResultGrid& g) {
  const std::vector<std::size_t> cols = comparisonColumns(g);
  if (cols.empty()) return "(no variant of this table in the ablation)\n";
  const std::vector<CellFigures> cells = tableFigures(g);
  std::string t = "| \\ | Running time (ms) |", rule = "|---|---|";
  for (std::size_t i = 1; i < cols.size(); ++i) {
    t += " |";
    rule += "---|";
  }
  t += " Equivalent FPS (Hz) |";
  rule += "---|";
  for (std::size_t i = 1; i < cols.size(); ++i) {
    t += " |";
    rule += "---|";
  }
  t += "\n" + rule + "\n|";
  for (int twice = 0; twice < 2; ++twice) {
    for (std::size_t v : cols) t += " | " + variantLabel(g.variants[v]);
  }
  t += " |\n";
  for (std::size_t s = 0; s <= g.sequences.size(); ++s) {
    t += s < g.sequences.size() ? "| *" + g.sequences[s] + "* |" : "| Average |";
    for (std::size_t v : cols) {
      t += " " + cellText(cellAt(cells, g, s, v), [](const CellFigures& c) { return shown(c.cpu_ms_per_keyframe, 1); }) +
           " |";
    }
    for (std::size_t v : cols) {
      t += " " + cellText(cellAt(cells, g, s, v), [](const CellFigures& c) { return shown(c.cpu_equivalent_fps, 0); }) +
           " |";
    }
    t += "\n";
  }
  return t;
}

namespace {

// What the machine ran beside the runs (run.json other_load_cores). CPU time
// grows with other load on the same cores: the same plan at --jobs 1 gave an
// FF-LINS average of 22.5 and, minutes later, 18.8 ms per keyframe on a
// 2-core VM that another user loaded, each with a spread over its repeats
// below 0.3 ms. So the spread covers the variation between this ablation's
// runs only, and the note says when foreign load makes it too small for
// another ablation's figures. A quarter of a core is far above what an
// otherwise idle system's daemons use and far below the one busy process
// that stretches the figures.
std::string otherLoadNote(const ResultGrid& grid) {
  const OtherLoad load = otherLoadOf(grid);
  if (load.runs == 0) return "The machine's other load was not recorded (run.json without other_load_cores).\n";
  std::string text = "Other processes kept " + fixed(load.mean_cores, 2) +
                     " cores busy on average during the runs (run.json other_load_cores; the ablation's own "
                     "--jobs count in it); the most beyond this ablation's own jobs: " +
                     fixed(std::max(load.max_foreign_cores, 0.0), 2) + " cores.";
  if (load.max_foreign_cores > 0.25) {
    text += " **The runs shared the machine with other work**: their CPU time carries its slowdown, which changes "
            "with that load, so an ablation made at another time can differ by more than the spread shown here.";
  }
  return text + "\n";
}

}  // namespace

std::string formatTables(const ResultGrid& grid) {
  const std::size_t trials = grid.trials.size();
  std::ostringstream os;
  os << "## Table IV: AREs and ATEs (real-time trajectory, SE(3)-aligned RMSE)\n\n"
     << formatTableIV(grid)
     << "\nThe ARE before the SE(3) fit and the fit's rotation: on a short path the fit can rotate the estimate by "
        "more than its own attitude error, and the aligned ARE then mostly measures the fit.\n\n"
     << formatUnalignedAre(grid, true)
     << "\n## Table V: average running time of the estimator per keyframe and equivalent FPS\n\n"
     << formatTableV(grid)
     << "\nCPU time of the process inside the estimator's calls (balins run's cpu_ms_per_keyframe: the feeding thread"
        " and the solver's workers; reading the data is not counted), over the keyframes; equivalent FPS = sequence"
        " duration / that CPU time x LiDAR frame rate. "
     << (trials > 1 ? "Mean ± sample standard deviation over the " + std::to_string(trials) +
                          " runs of each cell (seeds x repeats): the variation between this ablation's runs.\n"
                    : std::string("One run per cell: no spread (--repeats N gives one).\n"))
     << "\n" << otherLoadNote(grid)
     << "\n## Table VI: AREs and ATEs with different configurations\n\n"
     << formatTableVI(grid) << "\nBefore the SE(3) fit:\n\n"
     << formatUnalignedAre(grid, false) << "\nTheir solve cost:\n\n"
     << formatTableVICost(grid);
  std::string failures;
  for (std::size_t s = 0; s < grid.sequences.size(); ++s) {
    for (std::size_t v = 0; v < grid.variants.size(); ++v) {
      for (const RunOutcome& r : grid.runs[s][v]) {
        if (!r.ok) failures += "- " + grid.sequences[s] + " / " + grid.variants[v] + ": " + r.reason + "\n";
      }
    }
  }
  if (!failures.empty()) os << "\n### Failed runs\n\n" << failures;
  return os.str();
}

}  // namespace balins::ablate
