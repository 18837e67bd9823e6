#include "tools/eval/metrics_report.h"

#include "tools/eval/json_value.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace balins::eval {
namespace {

std::string jsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// No error at all (count 0) is written as null, never as a zero error.
std::string jsonStatistics(const ErrorStatistics& s) {
  if (s.count == 0) {
    return "{\"count\": 0, \"rmse\": null, \"mean\": null, \"median\": null, \"std\": null, \"min\": null, "
           "\"max\": null}";
  }
  std::ostringstream out;
  out << "{\"count\": " << s.count << ", \"rmse\": " << jsonNumber(s.rmse)
      << ", \"mean\": " << jsonNumber(s.mean) << ", \"median\": " << jsonNumber(s.median)
      << ", \"std\": " << jsonNumber(s.std) << ", \"min\": " << jsonNumber(s.min)
      << ", \"max\": " << jsonNumber(s.max) << "}";
  return out.str();
}

std::string format(const char* fmt, double a) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), fmt, a);
  return buffer;
}

std::string statisticsRow(const char* name, const ErrorStatistics& s) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "  %-12s %10.4f %10.4f %10.4f %10.4f %10.4f %10.4f\n", name,
                s.rmse, s.mean, s.median, s.std, s.min, s.max);
  return buffer;
}

}  // namespace

std::string formatEvaluationTable(const EvaluationResult& r) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line),
                "poses: %zu ground truth, %zu estimated, %zu matched (max |dt| %.4f s, allowed %.4f s)\n",
                r.gt_poses, r.est_poses, r.matched_poses, r.max_matched_dt, r.options.max_dt);
  out << line;
  std::snprintf(line, sizeof(line), "matched span: %.2f s, ground-truth path %.2f m\n",
                r.matched_duration, r.gt_path_length);
  out << line;
  std::snprintf(line, sizeof(line),
                "alignment %s: rotation %.4f deg, translation [%.4f %.4f %.4f] m, scale %.6f%s\n",
                alignmentModeName(r.options.alignment), r.alignment_rotation_deg, r.alignment.t.x(), r.alignment.t.y(),
                r.alignment.t.z(), r.alignment.scale,
                r.alignment.degenerate ? " (DEGENERATE: collinear positions, attitude alignment arbitrary)"
                                       : "");
  out << line << "\n";
  out << "  metric             rmse       mean     median        std        min        max\n";
  out << statisticsRow("ATE (m)", r.ate_m);
  out << statisticsRow("ARE (deg)", r.are_deg);
  out << statisticsRow("ARE unaligned", r.are_unaligned_deg);
  out << "\n  RPE (KITTI-style)  segments  trans mean (%)  rot mean (deg/100m)\n";
  for (const auto& s : r.rpe) {
    std::snprintf(line, sizeof(line), "  %8.0f m %15zu  %14s  %19s\n", s.segment_length,
                  s.translation_pct.count,
                  s.translation_pct.count ? format("%.4f", s.translation_pct.mean).c_str() : "-",
                  s.rotation_deg_per_100m.count ? format("%.4f", s.rotation_deg_per_100m.mean).c_str()
                                                : "-");
    out << line;
  }
  std::snprintf(line, sizeof(line), "  %10s %15zu  %14s  %19s\n", "all", r.rpe_translation_pct.count,
                r.rpe_translation_pct.count ? format("%.4f", r.rpe_translation_pct.mean).c_str() : "-",
                r.rpe_rotation_deg_per_100m.count
                    ? format("%.4f", r.rpe_rotation_deg_per_100m.mean).c_str()
                    : "-");
  out << line << "\n";
  std::snprintf(line, sizeof(line),
                "end-to-end error |p_end - p_start|: estimate %.4f m (ground truth %.4f m)\n"
                "end drift from the first pose (estimate moved onto the ground truth's first pose): %.4f m\n",
                r.end_to_end_m, r.gt_end_to_end_m, r.end_drift_first_pose_m);
  out << line;
  return out.str();
}

std::string formatSummaryTable(const TrajectorySummary& s) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "poses: %zu, duration %.2f s, path length %.2f m\n"
                "end-to-end error |p_end - p_start|: %.4f m\n",
                s.poses, s.duration, s.path_length, s.end_to_end_m);
  return line;
}

std::string evaluationToJson(const EvaluationResult& r) {
  std::ostringstream out;
  out << "{\n  \"format\": \"balins-eval/1\",\n";
  out << "  \"gt_poses\": " << r.gt_poses << ",\n  \"est_poses\": " << r.est_poses
      << ",\n  \"matched_poses\": " << r.matched_poses << ",\n";
  out << "  \"max_dt_s\": " << jsonNumber(r.options.max_dt)
      << ",\n  \"max_matched_dt_s\": " << jsonNumber(r.max_matched_dt)
      << ",\n  \"matched_duration_s\": " << jsonNumber(r.matched_duration)
      << ",\n  \"gt_path_length_m\": " << jsonNumber(r.gt_path_length) << ",\n";
  out << "  \"alignment\": \"" << alignmentModeName(r.options.alignment) << "\",\n";
  out << "  \"alignment_transform\": {\"R\": [";
  for (int i = 0; i < 9; ++i) out << (i ? ", " : "") << jsonNumber(r.alignment.R(i / 3, i % 3));
  out << "], \"t\": [" << jsonNumber(r.alignment.t.x()) << ", " << jsonNumber(r.alignment.t.y())
      << ", " << jsonNumber(r.alignment.t.z()) << "], \"scale\": " << jsonNumber(r.alignment.scale)
      << ", \"degenerate\": " << (r.alignment.degenerate ? "true" : "false") << "},\n";
  out << "  \"alignment_rotation_deg\": " << jsonNumber(r.alignment_rotation_deg) << ",\n";
  out << "  \"ate_m\": " << jsonStatistics(r.ate_m) << ",\n";
  out << "  \"are_deg\": " << jsonStatistics(r.are_deg) << ",\n";
  out << "  \"are_unaligned_deg\": " << jsonStatistics(r.are_unaligned_deg) << ",\n";
  out << "  \"end_drift_first_pose_m\": " << jsonNumber(r.end_drift_first_pose_m) << ",\n";
  out << "  \"rpe\": [";
  for (std::size_t i = 0; i < r.rpe.size(); ++i) {
    out << (i ? ",\n" : "\n") << "    {\"segment_length_m\": " << jsonNumber(r.rpe[i].segment_length)
        << ", \"translation_pct\": " << jsonStatistics(r.rpe[i].translation_pct)
        << ", \"rotation_deg_per_100m\": " << jsonStatistics(r.rpe[i].rotation_deg_per_100m) << "}";
  }
  out << (r.rpe.empty() ? "],\n" : "\n  ],\n");
  out << "  \"rpe_translation_pct\": " << jsonStatistics(r.rpe_translation_pct) << ",\n";
  out << "  \"rpe_rotation_deg_per_100m\": " << jsonStatistics(r.rpe_rotation_deg_per_100m) << ",\n";
  out << "  \"end_to_end_m\": " << jsonNumber(r.end_to_end_m)
      << ",\n  \"gt_end_to_end_m\": " << jsonNumber(r.gt_end_to_end_m) << "\n}\n";
  return out.str();
}

std::string summaryToJson(const TrajectorySummary& s) {
  std::ostringstream out;
  out << "{\n  \"format\": \"balins-eval/1\",\n  \"poses\": " << s.poses
      << ",\n  \"duration_s\": " << jsonNumber(s.duration)
      << ",\n  \"path_length_m\": " << jsonNumber(s.path_length)
      << ",\n  \"end_to_end_m\": " << jsonNumber(s.end_to_end_m) << "\n}\n";
  return out.str();
}

void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << text;
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

EvaluationMetrics metricsOf(const EvaluationResult& r) {
  EvaluationMetrics m;
  m.has_ground_truth = true;
  m.matched_poses = r.matched_poses;
  m.alignment = alignmentModeName(r.options.alignment);
  m.ate_rmse_m = r.ate_m.rmse;
  m.are_rmse_deg = r.are_deg.rmse;
  m.are_unaligned_rmse_deg = r.are_unaligned_deg.rmse;
  m.alignment_rotation_deg = r.alignment_rotation_deg;
  if (r.rpe_translation_pct.count) {
    m.rpe_translation_pct = r.rpe_translation_pct.mean;
    m.rpe_rotation_deg_per_100m = r.rpe_rotation_deg_per_100m.mean;
  }
  m.end_to_end_m = r.end_to_end_m;
  m.path_length_m = r.gt_path_length;
  m.duration_s = r.matched_duration;
  return m;
}

EvaluationMetrics metricsOf(const TrajectorySummary& s) {
  EvaluationMetrics m;
  m.end_to_end_m = s.end_to_end_m;
  m.path_length_m = s.path_length;
  m.duration_s = s.duration;
  return m;
}

EvaluationMetrics readEvaluationMetrics(const std::string& json_path) {
  const JsonValue doc = JsonValue::parseFile(json_path);
  const std::string& format = doc.at("format", json_path).asString(json_path + ": format");
  if (format != "balins-eval/1") {
    throw std::runtime_error(json_path + ": format '" + format + "', expected 'balins-eval/1'");
  }
  // object: "" for the top level, else the member name ("ate_m"), for messages
  // such as "m.json: ate_m: missing key \"rmse\"" or "m.json: ate_m.rmse: expected a number".
  auto number = [&](const JsonValue& parent, const std::string& key, const std::string& object) {
    const std::string where = object.empty() ? json_path : json_path + ": " + object;
    const std::string name = json_path + ": " + (object.empty() ? key : object + "." + key);
    return parent.at(key, where).asNumber(name);
  };
  EvaluationMetrics m;
  m.end_to_end_m = number(doc, "end_to_end_m", "");
  if (!doc.has("ate_m")) {  // summaryToJson: no ground truth
    m.path_length_m = number(doc, "path_length_m", "");
    m.duration_s = number(doc, "duration_s", "");
    return m;
  }
  m.has_ground_truth = true;
  m.matched_poses = std::size_t(number(doc, "matched_poses", ""));
  m.alignment = doc.at("alignment", json_path).asString(json_path + ": alignment");
  m.ate_rmse_m = number(doc.at("ate_m", json_path), "rmse", "ate_m");
  m.are_rmse_deg = number(doc.at("are_deg", json_path), "rmse", "are_deg");
  if (doc.has("are_unaligned_deg")) {
    m.are_unaligned_rmse_deg = number(doc.at("are_unaligned_deg", json_path), "rmse", "are_unaligned_deg");
    m.alignment_rotation_deg = number(doc, "alignment_rotation_deg", "");
  }
  const JsonValue& rpe_t = doc.at("rpe_translation_pct", json_path);
  if (number(rpe_t, "count", "rpe_translation_pct") > 0) {
    m.rpe_translation_pct = number(rpe_t, "mean", "rpe_translation_pct");
    m.rpe_rotation_deg_per_100m =
        number(doc.at("rpe_rotation_deg_per_100m", json_path), "mean", "rpe_rotation_deg_per_100m");
  }
  m.path_length_m = number(doc, "gt_path_length_m", "");
  m.duration_s = number(doc, "matched_duration_s", "");
  return m;
}

}  // namespace balins::eval
