#include "tools/ablate/ablate_tables.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <vector>

#include "tools/ablate/ablate_plan.h"

namespace balins::ablate {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string areAte(double are, double ate) { return fixed(are, 3) + " / " + fixed(ate, 3); }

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

// Mean of f over the sequences of column v; nullopt-like flag when any failed.
bool columnMean(const ResultGrid& g, std::size_t v, const std::function<double(const RunOutcome&)>& f,
                double* mean) {
  double sum = 0.0;
  for (std::size_t s = 0; s < g.sequences.size(); ++s) {
    if (!g.runs[s][v].ok) return false;
    sum += f(g.runs[s][v]);
  }
  *mean = g.sequences.empty() ? 0.0 : sum / static_cast<double>(g.sequences.size());
  return true;
}

std::string header(const std::string& corner, const ResultGrid& g, const std::vector<std::size_t>& cols) {
  std::string h = "| " + corner + " |", rule = "|---|";
  for (std::size_t v : cols) {
    h += " " + variantLabel(g.variants[v]) + " |";
    rule += "---|";
  }
  return h + "\n" + rule + "\n";
}

std::string accuracyTable(const ResultGrid& g, const std::vector<std::size_t>& cols) {
  if (cols.empty()) return "(no variant of this table in the ablation)\n";
  std::string t = header("ARE / ATE (deg / m)", g, cols);
  for (std::size_t s = 0; s < g.sequences.size(); ++s) {
    t += "| *" + g.sequences[s] + "* |";
    for (std::size_t v : cols) {
      const RunOutcome& r = g.runs[s][v];
      t += " " + (r.ok ? areAte(r.are_deg, r.ate_m) : std::string("failed")) + " |";
    }
    t += "\n";
  }
  t += "| Average |";
  for (std::size_t v : cols) {
    double are = 0.0, ate = 0.0;
    const bool ok = columnMean(g, v, [](const RunOutcome& r) { return r.are_deg; }, &are) &&
                    columnMean(g, v, [](const RunOutcome& r) { return r.ate_m; }, &ate);
    t += " " + (ok ? areAte(are, ate) : std::string("invalid")) + " |";
  }
  return t + "\n";
}

}  // namespace

std::string formatTableIV(const ResultGrid& grid) { return accuracyTable(grid, comparisonColumns(grid)); }

std::string formatTableVI(const ResultGrid& grid) { return accuracyTable(grid, ablationColumns(grid)); }

std::string formatTableVICost(const ResultGrid& g) {
  const std::vector<std::size_t> cols = ablationColumns(g);
  if (cols.empty()) return "(no variant of this table in the ablation)\n";
  std::string t = header("Average over the sequences", g, cols);
  const auto row = [&](const std::string& name, const std::function<double(const RunOutcome&)>& f, double scale,
                       int decimals) {
    t += "| " + name + " |";
    for (std::size_t v : cols) {
      double mean = 0.0;
      const bool ok = columnMean(g, v, f, &mean);
      t += " " + (!ok ? std::string("invalid") : std::isnan(mean) ? std::string("-") : fixed(scale * mean, decimals)) +
           " |";
    }
    t += "\n";
  };
  row("LM iterations per window", [](const RunOutcome& r) { return r.iterations_per_window; }, 1.0, 1);
  row("Windows converged before the caps (%)", [](const RunOutcome& r) { return r.converged_fraction; }, 100.0, 0);
  row("State estimation per keyframe (ms)", [](const RunOutcome& r) { return r.ms_per_keyframe; }, 1.0, 1);
  return t;
}

std::string formatTableV(const ResultGrid& g) {
  const std::vector<std::size_t> cols = comparisonColumns(g);
  if (cols.empty()) return "(no variant of this table in the ablation)\n";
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
  const auto cell = [](const RunOutcome& r, bool fps) {
    return r.ok ? (fps ? fixed(r.equivalent_fps, 0) : fixed(r.ms_per_keyframe, 1)) : std::string("failed");
  };
  for (std::size_t s = 0; s < g.sequences.size(); ++s) {
    t += "| *" + g.sequences[s] + "* |";
    for (std::size_t v : cols) t += " " + cell(g.runs[s][v], false) + " |";
    for (std::size_t v : cols) t += " " + cell(g.runs[s][v], true) + " |";
    t += "\n";
  }
  t += "| Average |";
  for (int fps = 0; fps < 2; ++fps) {
    for (std::size_t v : cols) {
      double mean = 0.0;
      const bool ok = columnMean(
          g, v, [fps](const RunOutcome& r) { return fps ? r.equivalent_fps : r.ms_per_keyframe; }, &mean);
      t += " " + (ok ? fixed(mean, fps ? 0 : 1) : std::string("invalid")) + " |";
    }
  }
  return t + "\n";
}

std::string formatTables(const ResultGrid& grid) {
  std::ostringstream os;
  os << "## Table IV: AREs and ATEs (real-time trajectory, SE(3)-aligned RMSE)\n\n"
     << formatTableIV(grid)
     << "\n## Table V: average running time of the state estimation per keyframe and equivalent FPS\n\n"
     << formatTableV(grid)
     << "\nEquivalent FPS = sequence duration / total processing time x LiDAR frame rate.\n"
     << "\n## Table VI: AREs and ATEs with different configurations\n\n"
     << formatTableVI(grid) << "\nTheir solve cost:\n\n"
     << formatTableVICost(grid);
  std::string failures;
  for (std::size_t s = 0; s < grid.sequences.size(); ++s) {
    for (std::size_t v = 0; v < grid.variants.size(); ++v) {
      const RunOutcome& r = grid.runs[s][v];
      if (!r.ok) failures += "- " + grid.sequences[s] + " / " + grid.variants[v] + ": " + r.reason + "\n";
    }
  }
  if (!failures.empty()) os << "\n### Failed runs\n\n" << failures;
  return os.str();
}

}  // namespace balins::ablate
