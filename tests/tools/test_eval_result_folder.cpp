// Result folders: discovery of ground truth (by name, or recorded in run.json)
// and estimates by name, labels, metrics files, and the errors for a missing
// folder, missing estimates or a recorded ground truth that has gone.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "tools/eval/json_value.h"
#include "tools/eval/metrics_report.h"
#include "tools/eval/result_folder.h"

using namespace balins::eval;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

Trajectory line(double offset_y, int n) {
  Trajectory t;
  for (int k = 0; k < n; ++k) {
    StampedPose p;
    p.t = 0.1 * k;
    p.p_w_b = Eigen::Vector3d(k, 0.01 * k * k + ((k % 2) ? offset_y : 0.0), 0.0);
    t.push_back(p);
  }
  return t;
}

std::string freshFolder(const std::string& name) {
  const std::string dir = std::string(BALINS_TEST_TMP_DIR) + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("A result folder with ground truth: both estimates evaluated and labelled", "[eval][folder]") {
  const std::string dir = freshFolder("run_gt");
  writeTumTrajectory(dir + "/groundtruth.tum", line(0.0, 50));
  writeTumTrajectory(dir + "/trajectory_realtime.tum", line(0.02, 50));
  writeTumTrajectory(dir + "/trajectory_keyframes.tum", line(0.0, 50));
  const ResultFolderEvaluation r = evaluateResultFolder(dir);
  REQUIRE(r.estimates.size() == 2);
  CHECK(r.estimates[0].label == "realtime");
  CHECK(r.estimates[1].label == "keyframes");
  REQUIRE(r.estimates[0].result.has_value());
  CHECK(r.estimates[0].result->ate_m.rmse > 0.0);
  // The keyframe estimate equals the ground truth: zero error up to rounding.
  CHECK(r.estimates[1].result->ate_m.rmse < 1e-9);
  const auto files = writeResultFolderMetrics(r);
  REQUIRE(files.size() == 2);
  CHECK(files[0] == dir + "/metrics_realtime.json");
  CHECK(readEvaluationMetrics(files[0]).ate_rmse_m == r.estimates[0].result->ate_m.rmse);
  CHECK(plotCurves(r)[0].errors.size() == 50);
}

TEST_CASE("A result folder without ground truth gives summaries only", "[eval][folder]") {
  const std::string dir = freshFolder("run_nogt");
  writeTumTrajectory(dir + "/trajectory_realtime.tum", line(0.0, 10));
  const ResultFolderEvaluation r = evaluateResultFolder(dir);
  REQUIRE(r.estimates.size() == 1);
  CHECK_FALSE(r.estimates[0].result.has_value());
  // End-to-end from (0, 0, 0) to (9, 0.81, 0): sqrt(81 + 0.6561) = 9.03638.
  CHECK(r.estimates[0].summary.end_to_end_m == Approx(9.036376485).margin(1e-8));
  const auto files = writeResultFolderMetrics(r);
  CHECK_FALSE(readEvaluationMetrics(files[0]).has_ground_truth);
}

TEST_CASE("Result folder names are options; errors name what is missing", "[eval][folder]") {
  const std::string dir = freshFolder("run_named");
  writeTumTrajectory(dir + "/gt.txt", line(0.0, 20));
  writeTumTrajectory(dir + "/ba_lins.tum", line(0.05, 20));
  ResultFolderOptions options;
  options.gt_names = {"gt.txt"};
  options.estimate_names = {"ba_lins.tum"};
  const ResultFolderEvaluation r = evaluateResultFolder(dir, options);
  REQUIRE(r.estimates.size() == 1);
  CHECK(r.estimates[0].label == "ba_lins");
  CHECK(r.estimates[0].result.has_value());

  CHECK_THROWS_WITH(evaluateResultFolder(dir), Contains("no estimate found") &&
                                                   Contains("trajectory_realtime.tum trajectory_keyframes.tum"));
  CHECK_THROWS_WITH(evaluateResultFolder(dir + "/missing"), Contains("missing: not a folder"));
}

TEST_CASE("A result folder's run.json names its ground truth; explicit and in-folder ground truth win",
          "[eval][folder]") {
  const std::string dir = freshFolder("run_recorded_gt");
  const std::string truth_dir = freshFolder("run_recorded_gt_truth");
  const std::string truth = truth_dir + "/groundtruth.txt";
  writeTumTrajectory(truth, line(0.0, 30));
  writeTumTrajectory(dir + "/trajectory_realtime.txt", line(0.03, 30));
  writeTextFile(dir + "/run.json", "{\"format\": \"balins-run/1\", \"groundtruth\": " + jsonString(truth) + "}\n");
  CHECK(recordedGroundTruth(dir) == truth);
  const ResultFolderEvaluation recorded = evaluateResultFolder(dir);
  CHECK(recorded.gt_path == truth);
  REQUIRE(recorded.estimates.at(0).result.has_value());
  CHECK(recorded.estimates[0].result->ate_m.rmse > 0.0);

  // A ground truth given, or one put into the folder, is taken over the record.
  const std::string other = truth_dir + "/other.tum";
  writeTumTrajectory(other, line(0.03, 30));
  ResultFolderOptions given;
  given.gt_path = other;
  CHECK(evaluateResultFolder(dir, given).estimates[0].result->ate_m.rmse < 1e-9);
  writeTumTrajectory(dir + "/groundtruth.tum", line(0.03, 30));
  CHECK(evaluateResultFolder(dir).gt_path == dir + "/groundtruth.tum");
  fs::remove(dir + "/groundtruth.tum");

  // Moved away: the error names run.json and the recorded path; a given one still works.
  fs::rename(truth, truth_dir + "/moved.txt");
  CHECK_THROWS_WITH(recordedGroundTruth(dir), Contains(dir + "/run.json") && Contains(truth) &&
                                                  Contains("no longer exists") && Contains("--gt"));
  CHECK_THROWS_WITH(evaluateResultFolder(dir), Contains(truth) && Contains("no longer exists"));
  CHECK(evaluateResultFolder(dir, given).gt_path == other);
}

TEST_CASE("A run.json without ground truth (null, or no key) gives none", "[eval][folder]") {
  const std::string dir = freshFolder("run_recorded_null");
  writeTumTrajectory(dir + "/trajectory_realtime.txt", line(0.0, 10));
  writeTextFile(dir + "/run.json", "{\"format\": \"balins-run/1\", \"groundtruth\": null}\n");
  CHECK(recordedGroundTruth(dir).empty());
  CHECK_FALSE(evaluateResultFolder(dir).estimates[0].result.has_value());
  writeTextFile(dir + "/run.json", "{\"format\": \"balins-run/1\"}\n");
  CHECK(recordedGroundTruth(dir).empty());
  writeTextFile(dir + "/run.json", "{\"format\": \"balins-run/1\", \"groundtruth\": 3}\n");
  CHECK_THROWS_WITH(recordedGroundTruth(dir), Contains("run.json: groundtruth"));
}
