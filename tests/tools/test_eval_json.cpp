// Metrics JSON: written by evaluationToJson/summaryToJson, read back by
// readEvaluationMetrics (what the ablation runner's --collect uses); the JSON
// reader rejects malformed text with line and column.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>

#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"

using namespace balins::eval;
using Catch::Matchers::Contains;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = std::string(BALINS_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

Trajectory square(double error_y) {
  Trajectory t;
  const Eigen::Vector3d corners[5] = {{0, 0, 0}, {60, 0, 0}, {60, 60, 1}, {0, 60, 0}, {0, 0, 0}};
  for (int k = 0; k <= 240; ++k) {  // 1 m steps along the 240 m square
    const int side = std::min(k / 60, 3);
    const double f = (k - 60.0 * side) / 60.0;
    StampedPose p;
    p.t = k;
    p.p_w_b = corners[side] + f * (corners[side + 1] - corners[side]);
    p.p_w_b.y() += (k % 2 ? error_y : -error_y);
    t.push_back(p);
  }
  return t;
}

}  // namespace

TEST_CASE("Metrics survive the JSON round trip exactly", "[eval][json]") {
  const EvaluationResult r = evaluateTrajectory(square(0.0), square(0.05));
  const std::string path = writeTemp("metrics.json", evaluationToJson(r));
  const EvaluationMetrics read = readEvaluationMetrics(path);
  const EvaluationMetrics direct = metricsOf(r);
  CHECK(read.has_ground_truth);
  CHECK(read.matched_poses == 241);
  CHECK(read.alignment == "se3");
  // Shortest round-trip decimals: the doubles come back bit for bit.
  CHECK(read.ate_rmse_m == direct.ate_rmse_m);
  CHECK(read.are_rmse_deg == direct.are_rmse_deg);
  CHECK(read.rpe_translation_pct == direct.rpe_translation_pct);
  CHECK(read.rpe_rotation_deg_per_100m == direct.rpe_rotation_deg_per_100m);
  CHECK(read.end_to_end_m == direct.end_to_end_m);
  CHECK(read.path_length_m == direct.path_length_m);
  CHECK(read.duration_s == 240.0);
  CHECK(std::isfinite(read.rpe_translation_pct));
}

TEST_CASE("Metrics without ground truth, and without RPE segments", "[eval][json]") {
  TrajectorySummary s;
  s.poses = 10;
  s.duration = 9.0;
  s.path_length = 12.5;
  s.end_to_end_m = 0.25;
  const EvaluationMetrics m = readEvaluationMetrics(writeTemp("summary.json", summaryToJson(s)));
  CHECK_FALSE(m.has_ground_truth);
  CHECK(m.end_to_end_m == 0.25);
  CHECK(m.path_length_m == 12.5);
  CHECK(std::isnan(m.ate_rmse_m));

  // The 240 m square has no 300 m segment: RPE is "not available" (NaN), not 0.
  EvaluationOptions options;
  options.rpe_segment_lengths = {300};
  const EvaluationResult r = evaluateTrajectory(square(0.0), square(0.05), options);
  const EvaluationMetrics n = readEvaluationMetrics(writeTemp("norpe.json", evaluationToJson(r)));
  CHECK(std::isnan(n.rpe_translation_pct));
  CHECK(std::isnan(n.rpe_rotation_deg_per_100m));
}

TEST_CASE("Metrics files with missing keys or another format are rejected", "[eval][json]") {
  const std::string wrong = writeTemp("wrong.json", "{\"format\": \"other/2\", \"end_to_end_m\": 1}");
  CHECK_THROWS_WITH(readEvaluationMetrics(wrong), Contains("wrong.json") && Contains("other/2"));
  const std::string missing = writeTemp(
      "missing.json", "{\"format\": \"balins-eval/1\", \"end_to_end_m\": 1, \"ate_m\": {\"count\": 3}}");
  CHECK_THROWS_WITH(readEvaluationMetrics(missing), Contains("missing.json") && Contains("missing key"));
  const std::string typed = writeTemp("typed.json", "{\"format\": \"balins-eval/1\", \"end_to_end_m\": \"1\"}");
  CHECK_THROWS_WITH(readEvaluationMetrics(typed), Contains("typed.json: end_to_end_m: expected a number"));
  CHECK_THROWS_WITH(readEvaluationMetrics(std::string(BALINS_TEST_TMP_DIR) + "/nope.json"),
                    Contains("nope.json: cannot open"));
}

TEST_CASE("JSON reader: values, escapes and errors with line and column", "[eval][json]") {
  const JsonValue v = JsonValue::parse(
      "{\"a\": [1, -2.5e3, true, false, null], \"s\": \"x\\\"y\\\\z\\u00e9\", \"o\": {}}", "t.json");
  const auto& a = v.at("a", "t").asArray("a");
  REQUIRE(a.size() == 5);
  CHECK(a[1].asNumber("a[1]") == -2500.0);
  CHECK(a[2].asBool("a[2]"));
  CHECK(a[4].isNull());
  CHECK(v.at("s", "t").asString("s") == "x\"y\\z\xc3\xa9");  // U+00E9 as UTF-8

  auto error = [](const std::string& text) {
    try {
      JsonValue::parse(text, "t.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(error("{\"a\": 1,\n \"b\": }"), Contains("t.json:2:7:") && Contains("expected a value"));
  CHECK_THAT(error("{\"a\": 1} x"), Contains("after the JSON value"));
  CHECK_THAT(error("{\"a\": 1, \"a\": 2}"), Contains("duplicate key"));
  CHECK_THAT(error("[1, 2"), Contains("expected ',' or ']'"));
  CHECK_THAT(error("\"abc"), Contains("unterminated string"));
  CHECK_THAT(error("[NaN]"), Contains("expected a value"));
  CHECK_THAT(error("[01]"), Contains("expected ',' or ']'"));
  CHECK_THAT(error(std::string(100, '[')), Contains("nesting deeper"));
}

TEST_CASE("jsonString quotes any string so that the reader gives it back", "[eval][json]") {
  const std::string text = "/data/a \"b\"\\c\n\td\x01/\xc3\xa9t\xc3\xa9";
  const std::string quoted = jsonString(text);
  CHECK(quoted == "\"/data/a \\\"b\\\"\\\\c\\u000a\\u0009d\\u0001/\xc3\xa9t\xc3\xa9\"");
  CHECK(JsonValue::parse(quoted, "quoted").asString("quoted") == text);
}
