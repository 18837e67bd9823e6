#include "tools/ablate/table_files.h"

#include <unistd.h>

#include <cmath>
#include <ctime>
#include <fstream>
#include <sstream>
#include <utility>

namespace balins::ablate {
namespace {

using NamedFigure = std::pair<const char*, const Figure*>;

std::vector<NamedFigure> figuresOf(const CellFigures& c) {
  return {{"are_deg", &c.are_deg},
          {"ate_m", &c.ate_m},
          {"are_unaligned_deg", &c.are_unaligned_deg},
          {"alignment_rotation_deg", &c.alignment_rotation_deg},
          {"cpu_ms_per_keyframe", &c.cpu_ms_per_keyframe},
          {"cpu_equivalent_fps", &c.cpu_equivalent_fps},
          {"wall_ms_per_keyframe", &c.wall_ms_per_keyframe},
          {"lm_iterations_per_window", &c.iterations_per_window},
          {"windows_converged_fraction", &c.converged_fraction},
          {"other_load_cores", &c.other_load_cores}};
}

// Shortest text that reads back to the same double; `missing` for NaN.
std::string number(double v, const char* missing) {
  if (!std::isfinite(v)) return missing;
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) {
      out += ' ';
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string jobsText(const std::vector<int>& jobs) {
  if (jobs.empty()) return "no finished run";
  std::string text;
  for (int j : jobs) text += (text.empty() ? "" : ", ") + (j > 0 ? std::to_string(j) : std::string("unknown"));
  return text;
}

}  // namespace

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown";
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon != std::string::npos) model = line.substr(line.find_first_not_of(' ', colon + 1));
    break;
  }
  const long cpus = ::sysconf(_SC_NPROCESSORS_ONLN);
  return model + (cpus > 0 ? " (" + std::to_string(cpus) + " CPUs online)" : std::string());
}

std::string utcDate() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string tablesMarkdownHeader(const TablesHeader& h) {
  std::ostringstream os;
  os << "# balins ablation: Tables IV, V and VI\n\n";
  if (!h.command_line.empty()) os << "Made by: `" << h.command_line << "`\n\n";
  os << "Build: " << (h.version.empty() ? "unknown" : h.version) << "; CPU: " << h.cpu << "; written " << h.date
     << ".\n\nBase config " << h.base_config << "; simulator seeds " << h.seeds << "; " << h.repeats
     << " run(s) per seed; sequence duration " << h.duration << "; runs made with --jobs " << jobsText(h.jobs)
     << ". Run folders: " << h.runs_dir << ". The same figures: tables.csv, tables.json.\n\n";
  return os.str();
}

std::string tablesCsv(const std::vector<CellFigures>& cells) {
  std::ostringstream os;
  os << "sequence,variant,runs,failed";
  if (!cells.empty()) {
    for (const NamedFigure& f : figuresOf(cells.front())) os << "," << f.first << "_mean," << f.first << "_std," << f.first << "_count";
  }
  os << "\n";
  for (const CellFigures& c : cells) {
    os << c.sequence << "," << c.variant << "," << c.runs << "," << c.failed;
    for (const NamedFigure& f : figuresOf(c)) {
      os << "," << number(f.second->mean, "") << "," << number(f.second->std, "") << "," << f.second->count;
    }
    os << "\n";
  }
  return os.str();
}

std::string tablesJson(const TablesHeader& h, const std::vector<CellFigures>& cells) {
  std::ostringstream os;
  os << "{\n  \"format\": \"balins-ablate-tables/1\",\n  \"command\": " << jsonString(h.command_line)
     << ",\n  \"balins\": " << jsonString(h.version) << ",\n  \"cpu\": " << jsonString(h.cpu)
     << ",\n  \"date\": " << jsonString(h.date) << ",\n  \"base_config\": " << jsonString(h.base_config)
     << ",\n  \"seeds\": [" << h.seeds << "],\n  \"repeats\": " << h.repeats << ",\n  \"duration\": "
     << jsonString(h.duration) << ",\n  \"jobs\": [";
  for (std::size_t i = 0; i < h.jobs.size(); ++i) os << (i ? ", " : "") << (h.jobs[i] > 0 ? std::to_string(h.jobs[i]) : "null");
  os << "],\n  \"cells\": [";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellFigures& c = cells[i];
    os << (i ? "," : "") << "\n    {\"sequence\": " << jsonString(c.sequence) << ", \"variant\": " << jsonString(c.variant)
       << ", \"runs\": " << c.runs << ", \"failed\": " << c.failed;
    for (const NamedFigure& f : figuresOf(c)) {
      os << ", \"" << f.first << "\": {\"mean\": " << number(f.second->mean, "null")
         << ", \"std\": " << number(f.second->std, "null") << ", \"count\": " << f.second->count << "}";
    }
    os << "}";
  }
  os << "\n  ]\n}\n";
  return os.str();
}

}  // namespace balins::ablate
