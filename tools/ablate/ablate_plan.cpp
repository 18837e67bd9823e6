#include "tools/ablate/ablate_plan.h"

#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/estimator_config.h"
#include "tools/ablate/file_utils.h"

namespace balins::ablate {
namespace {

// The paper's Table VI columns (left to right), then FF-LINS (Tables IV/V).
struct KnownVariant {
  const char* name;
  const char* label;
};
const KnownVariant kKnownVariants[] = {
    {"sigma_0.01", "Fixed sigma_eps = 0.01 m"},
    {"sigma_0.02", "Fixed sigma_eps = 0.02 m"},
    {"sigma_0.05", "Fixed sigma_eps = 0.05 m"},
    {"selection_second", "Second point"},
    {"selection_middle", "Middle point"},
    {"selection_furthest", "Furthest point"},
    {"algebraic_fit", "Thickness, algebraic plane fit"},
    {"tiny_terms", "Thickness, algebraic fit with the tiny terms"},
    {"formulation_thickness", "Thickness (paper's residual)"},
    {"formulation_thickness_curvature", "Thickness with its curvature"},
    {"proposed", "Proposed (BA-LINS)"},
    {"ff_lins", "FF-LINS"},
};

int knownRank(const std::string& name) {
  int i = 0;
  for (const KnownVariant& k : kKnownVariants) {
    if (name == k.name) return i;
    ++i;
  }
  return i;
}

std::vector<std::string> splitList(const std::string& arg) {
  std::vector<std::string> items;
  std::stringstream ss(arg);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

// Every item of a LIST_OR_DIR argument as (stem, absolute path).
std::vector<std::pair<std::string, std::string>> resolveFiles(const std::string& arg,
                                                              const std::vector<std::string>& dirs,
                                                              const std::string& what) {
  std::vector<std::pair<std::string, std::string>> out;
  if (arg.empty()) throw std::invalid_argument(what + ": empty list");
  if (directoryExists(arg)) {
    for (const std::string& f : listFiles(arg, ".yaml")) {
      out.emplace_back(fileStem(f), absolutePath(arg + "/" + f));
    }
    if (out.empty()) throw std::invalid_argument(what + ": directory " + arg + " holds no *.yaml file");
    return out;
  }
  for (const std::string& item : splitList(arg)) {
    std::vector<std::string> tried = {item};
    std::string found = fileExists(item) ? item : "";
    for (const std::string& dir : dirs) {
      if (!found.empty()) break;
      const std::string candidate = dir + "/" + item + (item.size() > 5 && item.substr(item.size() - 5) == ".yaml" ? "" : ".yaml");
      tried.push_back(candidate);
      if (fileExists(candidate)) found = candidate;
    }
    if (found.empty()) {
      std::string list;
      for (const std::string& t : tried) list += (list.empty() ? "" : ", ") + t;
      throw std::invalid_argument(what + ": no file for '" + item + "' (tried " + list + ")");
    }
    out.emplace_back(fileStem(found), absolutePath(found));
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (out[i].first == out[j].first) {
        throw std::invalid_argument(what + ": two entries named '" + out[i].first + "' (" + out[j].second +
                                    ", " + out[i].second + ")");
      }
    }
  }
  return out;
}

std::string parentDir(const std::string& dir) {
  const std::string abs = absolutePath(dir);
  const std::size_t slash = abs.find_last_of('/');
  return slash == 0 ? "/" : abs.substr(0, slash);
}

}  // namespace

SearchPath defaultSearchPath() {
  SearchPath s;
  s.sequence_dirs = {"configs/sim"};
  s.variant_dirs = {"configs/ablation"};
#ifdef BALINS_SOURCE_DIR
  s.sequence_dirs.push_back(std::string(BALINS_SOURCE_DIR) + "/configs/sim");
  s.variant_dirs.push_back(std::string(BALINS_SOURCE_DIR) + "/configs/ablation");
#endif
  return s;
}

std::vector<SequenceSpec> resolveSuite(const std::string& arg, const SearchPath& search) {
  std::vector<SequenceSpec> out;
  for (const auto& f : resolveFiles(arg, search.sequence_dirs, "--suite")) out.push_back({f.first, f.second});
  return out;
}

std::vector<VariantSpec> resolveVariants(const std::string& arg, const SearchPath& search) {
  std::vector<VariantSpec> out;
  for (const auto& f : resolveFiles(arg, search.variant_dirs, "--variants")) out.push_back({f.first, f.second});
  return out;
}

std::string resolveBaseConfig(const std::string& arg, const SearchPath& search) {
  std::vector<std::string> dirs;
  for (const std::string& d : search.sequence_dirs) dirs.push_back(parentDir(d));
  const auto files = resolveFiles(arg, dirs, "--base");
  if (files.size() != 1) throw std::invalid_argument("--base: exactly one config file expected, got '" + arg + "'");
  return files.front().second;
}

void sortVariants(std::vector<VariantSpec>* variants) {
  std::stable_sort(variants->begin(), variants->end(), [](const VariantSpec& a, const VariantSpec& b) {
    const int ra = knownRank(a.name), rb = knownRank(b.name);
    return ra != rb ? ra < rb : a.name < b.name;
  });
}

std::string variantLabel(const std::string& name) {
  for (const KnownVariant& k : kKnownVariants) {
    if (name == k.name) return k.label;
  }
  return name;
}

bool isFfLinsVariant(const std::string& name) { return name.rfind("ff_lins", 0) == 0; }

std::string variantOptionsYaml(const std::string& base_path, const std::string& overlay_path) {
  const EstimatorOptions defaults;
  const EstimatorOptions merged = loadEstimatorConfig(overlay_path, loadEstimatorConfig(base_path, defaults));
  // The writer emits every key in a fixed order, one per line, so the two
  // dumps align line by line; keep the lines that differ and their sections.
  std::istringstream a(estimatorConfigToYaml(defaults)), b(estimatorConfigToYaml(merged));
  std::string la, lb, section, out;
  bool section_written = false;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la));
    const bool gb = static_cast<bool>(std::getline(b, lb));
    if (ga != gb) throw std::logic_error("estimatorConfigToYaml wrote different key layouts");
    if (!ga) break;
    if (la.empty() || la[0] == '#') continue;
    if (la[0] != ' ') {
      const bool is_section = la.back() == ':';
      if (is_section) {
        section = la;
        section_written = false;
        continue;
      }
      section.clear();
    }
    if (la == lb) continue;
    if (!section.empty() && !section_written && la[0] == ' ') {
      out += section + "\n";
      section_written = true;
    }
    out += lb + "\n";
  }
  return "# options of this variant that differ from the estimator defaults:\n#   base    " + base_path +
         "\n#   overlay " + overlay_path + "\n" + out;
}

std::string planToText(const AblationPlan& plan) {
  std::ostringstream os;
  os << "# balins ablate plan (read by --collect)\nbase " << plan.base_config << "\n";
  for (unsigned long long seed : plan.seeds) os << "seed " << seed << "\n";
  os << "repeats " << plan.repeats << "\nduration " << std::setprecision(17) << plan.duration << "\n";
  for (const SequenceSpec& s : plan.sequences) os << "sequence " << s.name << " " << s.config_path << "\n";
  for (const VariantSpec& v : plan.variants) os << "variant " << v.name << " " << v.overlay_path << "\n";
  return os.str();
}

AblationPlan readPlan(const std::string& out_dir) {
  const std::string path = out_dir + "/plan.txt";
  if (!fileExists(path)) {
    throw std::invalid_argument(path + " does not exist: give --suite and --variants, or run (or --emit-jobs) first");
  }
  std::istringstream in(readTextFile(path));
  AblationPlan plan;
  plan.out_dir = absolutePath(out_dir);
  plan.seeds.clear();
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key, a, b;
    ls >> key >> a;
    std::getline(ls >> std::ws, b);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (a.empty()) throw std::runtime_error(where + "'" + key + "' has no value");
    if (key == "base") {
      plan.base_config = a;
    } else if (key == "seed") {
      plan.seeds.push_back(std::strtoull(a.c_str(), nullptr, 10));
    } else if (key == "repeats") {
      plan.repeats = std::atoi(a.c_str());
      if (plan.repeats < 1) throw std::runtime_error(where + "bad repeats '" + a + "'");
    } else if (key == "duration") {
      char* end = nullptr;
      plan.duration = std::strtod(a.c_str(), &end);
      if (*end != '\0' || plan.duration < 0.0) throw std::runtime_error(where + "bad duration '" + a + "'");
    } else if (key == "sequence" && !b.empty()) {
      plan.sequences.push_back({a, b});
    } else if (key == "variant" && !b.empty()) {
      plan.variants.push_back({a, b});
    } else {
      throw std::runtime_error(where + "unexpected line '" + line + "'");
    }
  }
  if (plan.sequences.empty() || plan.variants.empty()) {
    throw std::runtime_error(path + ": no sequence or no variant listed");
  }
  if (plan.seeds.empty()) plan.seeds = {1};
  return plan;
}

std::vector<Trial> trialsOf(const AblationPlan& plan) {
  std::vector<Trial> trials;
  for (unsigned long long seed : plan.seeds) {
    for (int k = 1; k <= plan.repeats; ++k) trials.push_back({seed, k});
  }
  return trials;
}

std::string sequenceDir(const AblationPlan& plan, const std::string& sequence, unsigned long long seed) {
  const std::string dir = plan.out_dir + "/sequences/" + sequence;
  return plan.seeds.size() > 1 ? dir + "/seed_" + std::to_string(seed) : dir;
}

std::string runDir(const AblationPlan& plan, const std::string& sequence, const std::string& variant,
                   const Trial& trial) {
  std::string dir = plan.out_dir + "/runs/" + sequence + "/" + variant;
  if (plan.seeds.size() > 1) dir += "/seed_" + std::to_string(trial.seed);
  if (plan.repeats > 1) dir += "/repeat_" + std::to_string(trial.repeat);
  return dir;
}

std::string runDir(const AblationPlan& plan, const std::string& sequence, const std::string& variant) {
  if (plan.seeds.size() != 1 || plan.repeats != 1) {
    throw std::logic_error("runDir without a trial on a plan with several seeds or repeats");
  }
  return runDir(plan, sequence, variant, Trial{plan.seeds.front(), 1});
}

std::string variantOptionsPath(const AblationPlan& plan, const std::string& variant) {
  return plan.out_dir + "/variants/" + variant + ".yaml";
}

}  // namespace balins::ablate
