// What an ablation runs: the sequences of the suite, the estimator variants
// (small YAML overlays over a base config), and where everything goes.
//
// Output folder layout (OUT = --out):
//   OUT/plan.txt                      the plan (read back by --collect)
//   OUT/sequences/<sequence>/         simulated dataset (balins simulate), cached
//   OUT/variants/<variant>.yaml       the options each variant passes to `balins run`
//   OUT/runs/<sequence>/<variant>/    one `balins run` result folder per pair, plus
//                                     command.txt, jobs.txt, stdout.txt, stderr.txt,
//                                     failure.txt
//   OUT/tables.md                     Tables IV, V and VI; tables.csv and tables.json
//                                     hold the same figures (tools/ablate/table_files.h)
// With several seeds each sequence is simulated once per seed and every
// folder above gets a seed_<N>/ level (sequences/<sequence>/seed_<N>/,
// runs/<sequence>/<variant>/seed_<N>/); with repeats > 1 each run folder gets
// repeat_<K>/ levels under it. A level appears only when it has more than
// one value, so a one-seed, one-repeat plan keeps the layout above.
#pragma once

#include <string>
#include <vector>

namespace balins::ablate {

struct SequenceSpec {
  std::string name;         // file stem of the config: "campus_robot_01"
  std::string config_path;  // absolute path of the simulator config
};

struct VariantSpec {
  std::string name;         // file stem of the overlay: "sigma_0.01"
  std::string overlay_path; // absolute path of the YAML overlay
};

struct AblationPlan {
  std::string out_dir;                 // absolute
  std::string base_config;             // absolute path of the base estimator config
  // Simulator seeds: each sequence is simulated with each (accuracy: mean and
  // spread over the seeds).
  std::vector<unsigned long long> seeds = {1};
  // Runs of every (seed, sequence, variant): the same inputs again, for the
  // spread of the CPU time (the estimator is deterministic, the accuracy is not
  // repeated).
  int repeats = 1;
  double duration = 0.0;               // s; 0: each sequence config's own duration
  std::vector<SequenceSpec> sequences;
  std::vector<VariantSpec> variants;   // in table order (sortVariants)
};

// Where names are looked up: a list item that is not an existing file is
// tried as <dir>/<name>.yaml for each dir in order.
struct SearchPath {
  std::vector<std::string> sequence_dirs;  // e.g. configs/sim of the cwd and of the source tree
  std::vector<std::string> variant_dirs;   // e.g. configs/ablation
};
SearchPath defaultSearchPath();

// "a.yaml,b" (comma-separated paths or names) or a directory (every *.yaml
// in it, sorted). Throws std::invalid_argument naming the item and the places
// tried when an item is not found, or when a directory holds no *.yaml.
std::vector<SequenceSpec> resolveSuite(const std::string& arg, const SearchPath& search);
std::vector<VariantSpec> resolveVariants(const std::string& arg, const SearchPath& search);
// A base config given by path or as a name in the sequence dirs' parent
// ("sim_run" -> configs/sim_run.yaml). Throws when not found.
std::string resolveBaseConfig(const std::string& arg, const SearchPath& search);

// Paper order first (Table VI left to right, then FF-LINS), other names
// after them in alphabetical order.
void sortVariants(std::vector<VariantSpec>* variants);
// Column title of a variant ("sigma_0.01" -> "Fixed sigma_eps = 0.01 m"); the
// name itself for variants the paper does not have.
std::string variantLabel(const std::string& name);
// Tables IV and V compare FF-LINS with BA-LINS: variants named ff_lins* and
// "proposed". Table VI holds every variant that is not ff_lins*.
bool isFfLinsVariant(const std::string& name);

// The options file a variant's runs get: the keys of base + overlay (read by
// core's strict reader, so unknown keys or values are errors naming the file,
// line and key) whose values differ from the estimator defaults. Keys left
// at their defaults are omitted so that each dataset's sensors.yaml (IMU
// noise, extrinsic and t_d guesses) still applies, as in a plain `balins run
// --config base`. Caveat: a base key set explicitly to its default value
// therefore does not override sensors.yaml.
std::string variantOptionsYaml(const std::string& base_path, const std::string& overlay_path);

// plan.txt: one "key value" per line (base, seed (one line per seed),
// repeats, duration, sequence NAME PATH, variant NAME PATH). readPlan throws naming the file and line on bad content.
std::string planToText(const AblationPlan& plan);
AblationPlan readPlan(const std::string& out_dir);

// One run of a pair: its seed and its repeat (1..repeats).
struct Trial {
  unsigned long long seed = 1;
  int repeat = 1;
};
// Every (seed, repeat) of the plan, seed-major.
std::vector<Trial> trialsOf(const AblationPlan& plan);

// Folder helpers (layout above).
std::string sequenceDir(const AblationPlan& plan, const std::string& sequence, unsigned long long seed);
std::string runDir(const AblationPlan& plan, const std::string& sequence, const std::string& variant,
                   const Trial& trial);
// The run folder of a plan with one seed and one repeat; throws
// std::logic_error for other plans.
std::string runDir(const AblationPlan& plan, const std::string& sequence, const std::string& variant);
std::string variantOptionsPath(const AblationPlan& plan, const std::string& variant);

}  // namespace balins::ablate
