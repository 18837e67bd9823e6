// Tables IV, V and VI built from hand-made run folders (no estimator runs),
// the variant option files, name resolution and the plan file.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "tools/ablate/ablate_plan.h"
#include "tools/ablate/ablate_runner.h"
#include "tools/ablate/ablate_tables.h"
#include "tools/ablate/file_utils.h"
#include "tools/ablate/run_outcome.h"
#include "tools/eval/json_value.h"

using namespace balins::ablate;

namespace {

const std::string kTmp = std::string(BALINS_TEST_TMP_DIR) + "/ablate_tables";

// The keys readEvaluationMetrics needs (format balins-eval/1) and run.json's.
// ms and fps are the CPU figures (Table V); the wall figures are written as
// twice and half of them, so a table that took those would show it. The
// unaligned ARE is are / 10, the fit's rotation are / 2.
void writeRun(const std::string& dir, double ate, double are, double ms, double fps, double iterations = -1.0,
              double converged = -1.0, double other_load = -1.0) {
  makeDirectories(dir);
  std::ostringstream m;
  m << "{\"format\": \"balins-eval/1\", \"matched_poses\": 100, \"alignment\": \"se3\", "
    << "\"ate_m\": {\"rmse\": " << ate << "}, \"are_deg\": {\"rmse\": " << are << "}, "
    << "\"are_unaligned_deg\": {\"rmse\": " << are / 10 << "}, \"alignment_rotation_deg\": " << are / 2 << ", "
    << "\"rpe_translation_pct\": {\"count\": 0}, \"gt_path_length_m\": 10, \"matched_duration_s\": 20, "
    << "\"end_to_end_m\": 0.1}\n";
  writeText(dir + "/metrics.json", m.str());
  std::ostringstream r;
  r << "{\"format\": \"balins-run/1\", \"duration_s\": 20, \"processing_s\": 2, "
    << "\"state_estimation_ms_per_keyframe\": " << 2 * ms << ", \"equivalent_fps\": " << fps / 2
    << ", \"cpu_ms_per_keyframe\": " << ms << ", \"cpu_equivalent_fps\": " << fps;
  if (iterations >= 0.0) r << ", \"lm_iterations_per_window\": " << iterations;
  if (converged >= 0.0) r << ", \"windows_converged_fraction\": " << converged;
  if (other_load >= 0.0) r << ", \"other_load_cores\": " << other_load;
  r << "}\n";
  writeText(dir + "/run.json", r.str());
}

std::string lineStartingWith(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) return line;
  }
  return "(no line starting with '" + prefix + "')";
}

// Two sequences; variants in table order. seq_b / sigma_0.01 failed.
AblationPlan handMadePlan(const std::string& out) {
  removeTree(out);
  AblationPlan plan;
  plan.out_dir = out;
  plan.base_config = "/x/base.yaml";
  plan.sequences = {{"seq_a", "/nonexistent/seq_a.yaml"}, {"seq_b", "/nonexistent/seq_b.yaml"}};
  plan.variants = {{"sigma_0.01", "/x/sigma_0.01.yaml"}, {"proposed", "/x/proposed.yaml"},
                   {"ff_lins", "/x/ff_lins.yaml"}};
  // Values chosen so that the means are exact in 3 decimals (hand-computed below).
  writeRun(runDir(plan, "seq_a", "sigma_0.01"), 1.0, 0.5, 10.0, 100.0);
  writeRun(runDir(plan, "seq_a", "proposed"), 1.25, 0.4, 19.5, 104.0, 8.5, 0.75);
  writeRun(runDir(plan, "seq_b", "proposed"), 0.75, 0.6, 20.5, 120.0, 9.5, 0.55);
  writeRun(runDir(plan, "seq_a", "ff_lins"), 1.5, 0.41, 27.7, 48.0);
  writeRun(runDir(plan, "seq_b", "ff_lins"), 2.5, 0.65, 27.3, 50.0);
  const std::string failed = runDir(plan, "seq_b", "sigma_0.01");
  makeDirectories(failed);
  writeText(failed + "/stderr.txt", "line 1\nbalins run: error: too few LiDAR constraints\n");
  return plan;
}

}  // namespace

TEST_CASE("ablate tables: Table IV/VI layout, numbers, failed and invalid averages", "[ablate]") {
  const AblationPlan plan = handMadePlan(kTmp + "/grid");
  const ResultGrid grid = collectResults(plan);
  // The unfinished run with a stderr.txt got a failure.txt holding its tail.
  const std::string failure = readTextFile(runDir(plan, "seq_b", "sigma_0.01") + "/failure.txt");
  CHECK(failure.find("no metrics.json") != std::string::npos);
  CHECK(failure.find("too few LiDAR constraints") != std::string::npos);
  REQUIRE_FALSE(grid.runs[1][0][0].ok);

  const std::string iv = formatTableIV(grid);
  CHECK(lineStartingWith(iv, "| ARE") == "| ARE / ATE (deg / m) | FF-LINS | Proposed (BA-LINS) |");
  CHECK(lineStartingWith(iv, "|---") == "|---|---|---|");
  CHECK(lineStartingWith(iv, "| *seq_a*") == "| *seq_a* | 0.410 / 1.500 | 0.400 / 1.250 |");
  CHECK(lineStartingWith(iv, "| *seq_b*") == "| *seq_b* | 0.650 / 2.500 | 0.600 / 0.750 |");
  // (0.41 + 0.65) / 2 = 0.53, (1.5 + 2.5) / 2 = 2; (0.4 + 0.6) / 2 = 0.5, (1.25 + 0.75) / 2 = 1.
  CHECK(lineStartingWith(iv, "| Average") == "| Average | 0.530 / 2.000 | 0.500 / 1.000 |");

  const std::string vi = formatTableVI(grid);
  CHECK(lineStartingWith(vi, "| ARE") == "| ARE / ATE (deg / m) | Fixed sigma_eps = 0.01 m | Proposed (BA-LINS) |");
  CHECK(lineStartingWith(vi, "| *seq_a*") == "| *seq_a* | 0.500 / 1.000 | 0.400 / 1.250 |");
  CHECK(lineStartingWith(vi, "| *seq_b*") == "| *seq_b* | failed | 0.600 / 0.750 |");
  CHECK(lineStartingWith(vi, "| Average") == "| Average | invalid | 0.500 / 1.000 |");
  CHECK(vi.find("FF-LINS") == std::string::npos);

  // The solve cost: (8.5 + 9.5) / 2 = 9.0 iterations, (75 + 55) / 2 = 65 %
  // and (19.5 + 20.5) / 2 = 20.0 ms; the
  // failed column is invalid, a run.json without the keys gives "-".
  const std::string cost = formatTableVICost(grid);
  CHECK(lineStartingWith(cost, "| LM iterations") == "| LM iterations per window | invalid | 9.0 |");
  CHECK(lineStartingWith(cost, "| Windows converged") == "| Windows converged before the caps (%) | invalid | 65 |");
  CHECK(lineStartingWith(cost, "| Estimator CPU") == "| Estimator CPU time per keyframe (ms) | invalid | 20.0 |");
  const ResultGrid without_keys = collectResults(handMadePlan(kTmp + "/grid_no_keys"));
  ResultGrid one = without_keys;
  one.variants = {"sigma_0.01"};
  one.sequences = {"seq_a"};
  one.trials = without_keys.trials;
  one.runs = {{without_keys.runs[0][0]}};
  CHECK(lineStartingWith(formatTableVICost(one), "| LM iterations") == "| LM iterations per window | - |");
}

TEST_CASE("ablate tables: Table V running time and equivalent FPS", "[ablate]") {
  const ResultGrid grid = collectResults(handMadePlan(kTmp + "/grid_v"));
  const std::string v = formatTableV(grid);
  CHECK(lineStartingWith(v, "| \\") == "| \\ | Running time (ms) | | Equivalent FPS (Hz) | |");
  CHECK(lineStartingWith(v, "|---") == "|---|---|---|---|---|");
  CHECK(lineStartingWith(v, "| |") == "| | FF-LINS | Proposed (BA-LINS) | FF-LINS | Proposed (BA-LINS) |");
  CHECK(lineStartingWith(v, "| *seq_a*") == "| *seq_a* | 27.7 | 19.5 | 48 | 104 |");
  // Means: (27.7 + 27.3) / 2 = 27.5, (19.5 + 20.5) / 2 = 20.0, (48 + 50) / 2 = 49, (104 + 120) / 2 = 112.
  CHECK(lineStartingWith(v, "| Average") == "| Average | 27.5 | 20.0 | 49 | 112 |");
  const std::string all = formatTables(grid);
  CHECK(all.find("- seq_b / sigma_0.01: no metrics.json") != std::string::npos);
}

TEST_CASE("ablate run outcome: unreadable or missing results are failures with a reason", "[ablate]") {
  const std::string dir = kTmp + "/bad_run";
  removeTree(dir);
  CHECK(readRunOutcome(dir).reason.find("not run") != std::string::npos);
  writeRun(dir, 1.0, 1.0, 1.0, 1.0);
  writeText(dir + "/metrics.json", "{\"format\": \"balins-eval/1\", \"ate_m\": {\"rmse\": 1");  // truncated
  const RunOutcome r = readRunOutcome(dir);
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("metrics.json") != std::string::npos);
  CHECK(std::isnan(r.ate_m));
  writeRun(dir, 1.0, 1.0, 1.0, 1.0);
  writeText(dir + "/run.json", "{\"format\": \"balins-run/1\", \"duration_s\": 20}");  // keys missing
  CHECK(readRunOutcome(dir).reason.find("state_estimation_ms_per_keyframe") != std::string::npos);
}

TEST_CASE("ablate run outcome: a run stopped by a signal is not finished, so resuming runs it again", "[ablate]") {
  const std::string dir = kTmp + "/interrupted_run";
  removeTree(dir);
  writeRun(dir, 1.0, 1.0, 1.0, 1.0);
  CHECK(isRunFinished(dir));
  writeText(dir + "/run.json", "{\"format\": \"balins-run/1\", \"interrupted\": true, \"duration_s\": 8}");
  CHECK_FALSE(isRunFinished(dir));
  const RunOutcome r = readRunOutcome(dir);
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("interrupted") != std::string::npos);
  writeText(dir + "/run.json", "{\"format\": \"balins-run/1\", \"interrupted\": false, \"duration_s\": 20, "
                               "\"processing_s\": 2, \"state_estimation_ms_per_keyframe\": 1, \"equivalent_fps\": 1}");
  CHECK(isRunFinished(dir));
  CHECK(readRunOutcome(dir).ok);
}

TEST_CASE("ablate variant options: only non-default keys, strict overlay errors", "[ablate]") {
  const std::string dir = kTmp + "/variants";
  removeTree(dir);
  makeDirectories(dir);
  writeText(dir + "/base.yaml", "window_size: 8\nmeasurement:\n  sigma_eps: 0.03\n");
  writeText(dir + "/fixed.yaml", "measurement:\n  covariance: fixed\n  sigma_eps: 0.01\n");
  const std::string yaml = variantOptionsYaml(dir + "/base.yaml", dir + "/fixed.yaml");
  CHECK(yaml.find("window_size: 8\n") != std::string::npos);               // from the base
  CHECK(yaml.find("measurement:\n  covariance: fixed\n") != std::string::npos);  // section + overlay
  CHECK(yaml.find("  sigma_eps: 0.01\n") != std::string::npos);            // overlay wins over base
  CHECK(yaml.find("imu:") == std::string::npos);  // defaults left out: sensors.yaml keeps its say
  CHECK(yaml.find("model:") == std::string::npos);

  writeText(dir + "/typo.yaml", "measurement:\n  point_selectoin: second\n");
  CHECK_THROWS_WITH(variantOptionsYaml(dir + "/base.yaml", dir + "/typo.yaml"),
                    Catch::Contains("typo.yaml") && Catch::Contains("point_selectoin"));
  writeText(dir + "/badvalue.yaml", "measurement:\n  point_selection: closest\n");
  CHECK_THROWS_WITH(variantOptionsYaml(dir + "/base.yaml", dir + "/badvalue.yaml"), Catch::Contains("closest"));
}

TEST_CASE("ablate plan: names, directories, order, unknown entries", "[ablate]") {
  const std::string dir = kTmp + "/names";
  removeTree(dir);
  makeDirectories(dir + "/empty");
  for (const char* n : {"proposed", "zeta", "ff_lins", "sigma_0.05", "selection_second", "sigma_0.01"}) {
    writeText(dir + "/" + n + ".yaml", "model: ba_lins\n");
  }
  SearchPath search;
  search.variant_dirs = {dir};
  search.sequence_dirs = {dir};
  std::vector<VariantSpec> v = resolveVariants(dir, search);
  sortVariants(&v);
  std::string order;
  for (const VariantSpec& s : v) order += s.name + " ";
  CHECK(order == "sigma_0.01 sigma_0.05 selection_second proposed ff_lins zeta ");
  CHECK(resolveVariants("proposed,zeta", search).at(1).overlay_path == dir + "/zeta.yaml");
  CHECK_THROWS_WITH(resolveVariants("proposed,nosuch", search),
                    Catch::Contains("'nosuch'") && Catch::Contains(dir + "/nosuch.yaml"));
  CHECK_THROWS_WITH(resolveSuite(dir + "/empty", search), Catch::Contains("no *.yaml"));
  CHECK_THROWS_WITH(resolveSuite("proposed," + dir + "/proposed.yaml", search), Catch::Contains("two entries"));
  CHECK(variantLabel("selection_furthest") == "Furthest point");
  CHECK(variantLabel("zeta") == "zeta");
}

TEST_CASE("ablate plan file: round trip and errors naming the line", "[ablate]") {
  const std::string out = kTmp + "/plan";
  removeTree(out);
  makeDirectories(out);
  AblationPlan plan;
  plan.out_dir = out;
  plan.base_config = "/b/sim_run.yaml";
  plan.seeds = {7, 3};
  plan.repeats = 2;
  plan.duration = 12.5;
  plan.sequences = {{"s1", "/c/s 1.yaml"}};
  plan.variants = {{"proposed", "/v/proposed.yaml"}, {"ff_lins", "/v/ff_lins.yaml"}};
  writeText(out + "/plan.txt", planToText(plan));
  const AblationPlan back = readPlan(out);
  CHECK(back.base_config == plan.base_config);
  CHECK(back.seeds == std::vector<unsigned long long>{7, 3});
  CHECK(back.repeats == 2);
  CHECK(back.duration == 12.5);
  REQUIRE(back.sequences.size() == 1);
  CHECK(back.sequences[0].config_path == "/c/s 1.yaml");
  REQUIRE(back.variants.size() == 2);
  CHECK(back.variants[1].name == "ff_lins");
  writeText(out + "/plan.txt", "base /b.yaml\nsequense s1 /c.yaml\n");
  CHECK_THROWS_WITH(readPlan(out), Catch::Contains("plan.txt:2") && Catch::Contains("sequense"));
  CHECK_THROWS_WITH(readPlan(kTmp + "/no_such_out"), Catch::Contains("plan.txt does not exist"));
}

TEST_CASE("ablate --collect: tables.md from the run folders of a plan", "[ablate]") {
  const AblationPlan plan = handMadePlan(kTmp + "/collect");
  writeText(plan.out_dir + "/plan.txt", planToText(plan));
  AblateOptions o;
  o.out = plan.out_dir;
  o.collect = true;
  o.quiet = true;
  o.command_line = "balins ablate --out X --collect";
  const AblateSummary s = runAblation(o);
  CHECK(s.runs == 6);
  CHECK(s.failed == 1);
  const std::string tables = readTextFile(s.tables_path);
  CHECK(tables.find("Made by: `balins ablate --out X --collect`") != std::string::npos);
  CHECK(lineStartingWith(tables, "| *seq_b* | failed |") == "| *seq_b* | failed | 0.600 / 0.750 |");
  o.emit_jobs = plan.out_dir + "/jobs.txt";
  CHECK_THROWS_WITH(runAblation(o), Catch::Contains("exclude"));
}

namespace {

// One sequence, two variants, seeds {1, 2} x 2 repeats, every run made with
// --jobs 2. proposed: CPU ms 10, 12 (seed 1) and 14, 16 (seed 2); ARE / ATE
// 0.4 / 1.0 (seed 1) and 0.6 / 1.2 (seed 2) in the first repeats; the second
// repeats hold ARE 9.9, which must not enter the accuracy (taken over seeds).
AblationPlan trialPlan(const std::string& out, double other_load = -1.0) {
  removeTree(out);
  AblationPlan plan;
  plan.out_dir = out;
  plan.base_config = "/x/base.yaml";
  plan.seeds = {1, 2};
  plan.repeats = 2;
  plan.sequences = {{"seq_a", "/nonexistent/seq_a.yaml"}};
  plan.variants = {{"proposed", "/x/proposed.yaml"}, {"ff_lins", "/x/ff_lins.yaml"}};
  for (const Trial& t : trialsOf(plan)) {
    const double k = 2.0 * (t.seed - 1) + (t.repeat - 1);  // 0, 1, 2, 3
    const bool first = t.repeat == 1;
    const std::string p = runDir(plan, "seq_a", "proposed", t), f = runDir(plan, "seq_a", "ff_lins", t);
    writeRun(p, first ? 1.0 + 0.2 * (t.seed - 1) : 9.9, first ? 0.4 + 0.2 * (t.seed - 1) : 9.9, 10.0 + 2.0 * k,
             100.0 + 10.0 * k, -1.0, -1.0, other_load);
    writeRun(f, 2.0, 0.5, 30.0, 50.0, -1.0, -1.0, other_load < 0.0 ? other_load : other_load + 0.5);
    writeText(p + "/jobs.txt", "2\n");
    writeText(f + "/jobs.txt", "2\n");
  }
  writeText(out + "/plan.txt", planToText(plan));
  return plan;
}

}  // namespace

TEST_CASE("ablate tables over seeds and repeats: folder levels, mean ± sample std", "[ablate]") {
  const AblationPlan plan = trialPlan(kTmp + "/trials");
  CHECK(runDir(plan, "seq_a", "proposed", Trial{2, 2}) == kTmp + "/trials/runs/seq_a/proposed/seed_2/repeat_2");
  CHECK(sequenceDir(plan, "seq_a", 2) == kTmp + "/trials/sequences/seq_a/seed_2");
  CHECK_THROWS_AS(runDir(plan, "seq_a", "proposed"), std::logic_error);
  const ResultGrid grid = collectResults(plan);
  REQUIRE(grid.trials.size() == 4);
  // Accuracy over the seeds' first repeats: ARE (0.4, 0.6) -> 0.5 ± 0.1414,
  // ATE (1.0, 1.2) -> 1.1 ± 0.1414; ff_lins is the same in every run (± 0).
  const std::string iv = formatTableIV(grid);
  CHECK(lineStartingWith(iv, "| *seq_a*") == "| *seq_a* | 0.500 ± 0.000 / 2.000 ± 0.000 | 0.500 ± 0.141 / 1.100 ± 0.141 |");
  // Unaligned ARE = ARE / 10 -> 0.05 ± 0.0141; fit rotation = ARE / 2 -> 0.25 ± 0.0707.
  CHECK(lineStartingWith(formatUnalignedAre(grid, true), "| *seq_a*") ==
        "| *seq_a* | 0.050 ± 0.000 / 0.250 ± 0.000 | 0.050 ± 0.014 / 0.250 ± 0.071 |");
  // CPU time over all four runs: (10, 12, 14, 16) -> 13 ± sqrt(20 / 3) = 2.58;
  // FPS (100, 110, 120, 130) -> 115 ± 12.9.
  const std::string v = formatTableV(grid);
  CHECK(lineStartingWith(v, "| *seq_a*") == "| *seq_a* | 30.0 ± 0.0 | 13.0 ± 2.6 | 50 ± 0 | 115 ± 13 |");
  CHECK(lineStartingWith(v, "| Average") == "| Average | 30.0 ± 0.0 | 13.0 ± 2.6 | 50 ± 0 | 115 ± 13 |");
  CHECK(formatTables(grid).find("over the 4 runs of each cell") != std::string::npos);
}

TEST_CASE("ablate tables.csv and tables.json: the tables' figures and header", "[ablate]") {
  const AblationPlan plan = trialPlan(kTmp + "/files");
  AblateOptions o;
  o.out = plan.out_dir;
  o.collect = true;
  o.quiet = true;
  o.version = "balins 9.9 (git abc)";
  runAblation(o);
  const std::string md = readTextFile(plan.out_dir + "/tables.md");
  CHECK(md.find("Build: balins 9.9 (git abc); CPU: ") != std::string::npos);
  CHECK(md.find("runs made with --jobs 2.") != std::string::npos);
  CHECK(md.find("simulator seeds 1,2; 2 run(s) per seed") != std::string::npos);

  std::istringstream csv(readTextFile(plan.out_dir + "/tables.csv"));
  std::string head, row;
  std::getline(csv, head);
  CHECK(head.rfind("sequence,variant,runs,failed,are_deg_mean,are_deg_std,are_deg_count,ate_m_mean,", 0) == 0);
  CHECK(head.find(",cpu_ms_per_keyframe_mean,cpu_ms_per_keyframe_std,cpu_ms_per_keyframe_count,") != std::string::npos);
  std::getline(csv, row);  // seq_a / proposed
  CHECK(row.rfind("seq_a,proposed,4,0,0.5", 0) == 0);

  const balins::eval::JsonValue doc = balins::eval::JsonValue::parseFile(plan.out_dir + "/tables.json");
  const std::string w = "tables.json";
  CHECK(doc.at("format", w).asString(w) == "balins-ablate-tables/1");
  CHECK(doc.at("balins", w).asString(w) == "balins 9.9 (git abc)");
  CHECK(doc.at("repeats", w).asNumber(w) == 2);
  const auto& cells = doc.at("cells", w).asArray(w);
  REQUIRE(cells.size() == 4);  // 2 cells + 2 averages
  const balins::eval::JsonValue& cpu = cells[0].at("cpu_ms_per_keyframe", w);
  CHECK(cpu.at("mean", w).asNumber(w) == Approx(13.0).epsilon(1e-12));
  CHECK(cpu.at("std", w).asNumber(w) == Approx(std::sqrt(20.0 / 3.0)).epsilon(1e-12));
  CHECK(cpu.at("count", w).asNumber(w) == 4);
  CHECK(cells[3].at("sequence", w).asString(w) == "Average");
}

TEST_CASE("ablate Table V note: the machine's other load beside the runs, and when it exceeds their own jobs",
          "[ablate]") {
  // --jobs 2: one sibling run is the ablation's own; proposed runs beside
  // 0.9 cores, ff_lins beside 1.4 (0.4 beyond the sibling).
  const std::string loaded = formatTables(collectResults(trialPlan(kTmp + "/load_loaded", 0.9)));
  CHECK(loaded.find("Other processes kept 1.15 cores busy on average") != std::string::npos);
  CHECK(loaded.find("the most beyond this ablation's own jobs: 0.40 cores. **The runs shared the machine") !=
        std::string::npos);
  // 0.2 beyond the sibling at most: below the quarter of a core that marks foreign work.
  const std::string quiet = formatTables(collectResults(trialPlan(kTmp + "/load_quiet", 0.5)));
  CHECK(quiet.find("the most beyond this ablation's own jobs: 0.00 cores.") != std::string::npos);
  CHECK(quiet.find("shared the machine") == std::string::npos);
  const std::string unknown = formatTables(collectResults(trialPlan(kTmp + "/load_unknown")));
  CHECK(unknown.find("other load was not recorded") != std::string::npos);
  CHECK(unknown.find("the variation between this ablation's runs") != std::string::npos);
}
