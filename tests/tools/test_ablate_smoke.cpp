// Smoke test of `balins ablate` end to end: two short simulated sequences x
// two variants (proposed, ff_lins) through real `balins simulate` and
// `balins run` processes; the tables are checked against the run folders.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "tools/ablate/ablate_runner.h"
#include "tools/ablate/file_utils.h"
#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"

using namespace balins::ablate;

namespace {

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream ss(row);
  std::string c;
  std::getline(ss, c, '|');  // before the first bar
  while (std::getline(ss, c, '|')) {
    const std::size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
  }
  return out;
}

std::string rowOf(const std::string& table, const std::string& first_cell) {
  std::istringstream in(table);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| " + first_cell + " |", 0) == 0) return line;
  }
  FAIL("no row '" << first_cell << "' in\n" << table);
  return "";
}

// The part of tables.md after a "## Table X" title, up to the next title.
std::string section(const std::string& md, const std::string& title) {
  const std::size_t a = md.find(title);
  REQUIRE(a != std::string::npos);
  const std::size_t b = md.find("\n## ", a + 1);
  return md.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

}  // namespace

TEST_CASE("ablate smoke: 2 sequences x 2 variants, tables match the run folders, resume, emit-jobs",
          "[ablate][slow]") {
  const std::string out = std::string(BALINS_TEST_TMP_DIR) + "/ablate_smoke";
  removeTree(out);
  AblateOptions o;
  o.suite = "quick_campus,campus_robot_01";
  o.variants = "proposed,ff_lins";
  o.out = out;
  // 14 s: the still periods (quick_campus 3 + 1 s, campus_robot_01 5 + 2 s)
  // leave more than the 5 s of motion planMotion requires; the four runs take
  // seconds each.
  o.duration = 14.0;
  o.jobs = 2;
  o.quiet = true;
  o.executable = BALINS_EXECUTABLE;
  const AblateSummary s = runAblation(o);
  CHECK(s.runs == 4);
  CHECK(s.started == 4);
  CHECK(s.skipped == 0);
  REQUIRE(s.failed == 0);
  const std::string md = readTextFile(s.tables_path);

  const std::vector<std::string> seqs = {"quick_campus", "campus_robot_01"};
  const std::vector<std::string> vars = {"ff_lins", "proposed"};  // Table IV/V column order
  const std::string iv = section(md, "## Table IV"), v = section(md, "## Table V"), vi = section(md, "## Table VI");
  CHECK(cells(rowOf(iv, "ARE / ATE (deg / m)")) ==
        std::vector<std::string>{"ARE / ATE (deg / m)", "FF-LINS", "Proposed (BA-LINS)"});
  CHECK(cells(rowOf(vi, "ARE / ATE (deg / m)")) ==
        std::vector<std::string>{"ARE / ATE (deg / m)", "Proposed (BA-LINS)"});
  double sum_ate[2] = {0, 0}, sum_are[2] = {0, 0}, sum_ms[2] = {0, 0}, sum_fps[2] = {0, 0};
  for (const std::string& seq : seqs) {
    const std::vector<std::string> row4 = cells(rowOf(iv, "*" + seq + "*"));
    const std::vector<std::string> row5 = cells(rowOf(v, "*" + seq + "*"));
    const std::vector<std::string> row6 = cells(rowOf(vi, "*" + seq + "*"));
    REQUIRE(row4.size() == 3);
    REQUIRE(row5.size() == 5);
    REQUIRE(row6.size() == 2);
    for (std::size_t k = 0; k < vars.size(); ++k) {
      const std::string dir = out + "/runs/" + seq + "/" + vars[k];
      // Independent reading of what `balins run` wrote (eval's reader, not ablate's).
      const balins::eval::EvaluationMetrics m = balins::eval::readEvaluationMetrics(dir + "/metrics.json");
      const balins::eval::JsonValue run = balins::eval::JsonValue::parseFile(dir + "/run.json");
      const double ms = run.at("cpu_ms_per_keyframe", "run").asNumber("ms");
      const double fps = run.at("cpu_equivalent_fps", "run").asNumber("fps");
      CHECK(fileExists(dir + "/config.yaml"));
      double are = 0, ate = 0;
      REQUIRE(std::sscanf(row4[1 + k].c_str(), "%lf / %lf", &are, &ate) == 2);
      // Printed with 3 decimals: at most half a unit of the last digit off.
      CHECK(are == Approx(m.are_rmse_deg).margin(0.0005 + 1e-12));
      CHECK(ate == Approx(m.ate_rmse_m).margin(0.0005 + 1e-12));
      // Time 1 decimal, FPS 0 decimals.
      CHECK(std::atof(row5[1 + k].c_str()) == Approx(ms).margin(0.05 + 1e-9));
      CHECK(std::atof(row5[3 + k].c_str()) == Approx(fps).margin(0.5 + 1e-9));
      if (vars[k] == "proposed") CHECK(row6[1] == row4[1 + k]);
      sum_ate[k] += m.ate_rmse_m;
      sum_are[k] += m.are_rmse_deg;
      sum_ms[k] += ms;
      sum_fps[k] += fps;
    }
  }
  const std::vector<std::string> avg4 = cells(rowOf(iv, "Average")), avg5 = cells(rowOf(v, "Average"));
  for (std::size_t k = 0; k < vars.size(); ++k) {
    double are = 0, ate = 0;
    REQUIRE(std::sscanf(avg4[1 + k].c_str(), "%lf / %lf", &are, &ate) == 2);
    CHECK(are == Approx(sum_are[k] / 2).margin(0.0005 + 1e-12));
    CHECK(ate == Approx(sum_ate[k] / 2).margin(0.0005 + 1e-12));
    CHECK(std::atof(avg5[1 + k].c_str()) == Approx(sum_ms[k] / 2).margin(0.05 + 1e-9));
    CHECK(std::atof(avg5[3 + k].c_str()) == Approx(sum_fps[k] / 2).margin(0.5 + 1e-9));
  }
  // The runs really differ in their model (resolved configs).
  CHECK(readTextFile(out + "/runs/quick_campus/ff_lins/config.yaml").find("model: ff_lins") != std::string::npos);
  CHECK(readTextFile(out + "/runs/quick_campus/proposed/config.yaml").find("model: ba_lins") != std::string::npos);

  // Resume: nothing left to do.
  const AblateSummary again = runAblation(o);
  CHECK(again.skipped == 4);
  CHECK(again.started == 0);

  // An unfinished run (results removed) is the only command emitted.
  std::remove((out + "/runs/campus_robot_01/ff_lins/run.json").c_str());
  o.emit_jobs = out + "/jobs.txt";
  const AblateSummary emitted = runAblation(o);
  CHECK(emitted.started == 1);
  const std::string jobs = readTextFile(out + "/jobs.txt");
  CHECK(std::count(jobs.begin(), jobs.end(), '\n') == 1);
  CHECK(jobs.find("/runs/campus_robot_01/ff_lins") != std::string::npos);
  CHECK(jobs.find(" 'run' ") != std::string::npos);  // arguments are shell-quoted
  // Run it as a cluster node would, then collect.
  REQUIRE(std::system(("sh " + out + "/jobs.txt").c_str()) == 0);
  AblateOptions c;
  c.out = out;
  c.collect = true;
  c.quiet = true;
  CHECK(runAblation(c).failed == 0);

  // A different --duration over the same folder is refused (stale cache).
  o.emit_jobs.clear();
  o.duration = 15.0;
  CHECK_THROWS_WITH(runAblation(o), Catch::Contains("not made with the same settings"));
}
