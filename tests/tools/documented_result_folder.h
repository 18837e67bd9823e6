// Test helper: a `balins run` result folder checked against its reference,
// docs/result_folder.md, read at test time. The headers, column tables, file
// list, run.json keys and event kinds are taken from the page itself, so a
// column added to a file and not to the page (or the reverse) fails; each
// file is read with plain string parsing, not with balins' writers or its
// TUM and CSV readers.
//
// Unit checks, where a column's unit can be told from its values on a short
// simulated run (the bounds say what a wrong unit would give):
//   s       the column `t` within the ground truth's time span;
//           `time_delay` within 50 ms (the simulated t_d is 5 ms: 5 in ms)
//   s (wall) in [0, 10) s for one keyframe step (a step takes tens of ms:
//           tens in ms), and the stages' sum at most `total_s`
//   m       the extrinsic position below 1 m (the LiDAR sits 0.29 m from the
//           IMU: 29 in cm); TUM positions within 1 m of the truth
//   0/1, 0..7, token: the values the page allows
//   quaternions: unit norm, and in x y z w order: the attitude within 10 deg
//           of the truth's (w first would turn a near-identity attitude by
//           180 deg)
#pragma once

#include <catch2/catch.hpp>

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "tests/tools/run_result_files.h"
#include "tools/eval/json_value.h"

namespace balins::test {

inline std::string documentText() {
  const std::string text = readText(std::string(BALINS_SOURCE_DIR) + "/docs/result_folder.md");
  REQUIRE(!text.empty());
  return text;
}

// The text under the heading line `heading` up to the next heading.
inline std::string documentSection(const std::string& doc, const std::string& heading) {
  const std::size_t start = doc.find("\n" + heading + "\n");
  INFO("heading '" << heading << "' in docs/result_folder.md");
  REQUIRE(start != std::string::npos);
  const std::size_t body = start + heading.size() + 2;
  const std::size_t end = doc.find("\n#", body);
  return doc.substr(body, end == std::string::npos ? std::string::npos : end - body);
}

// The header a section gives: "header `a,b,c`" or "a `# a b c` header".
inline std::string documentedHeader(const std::string& section) {
  std::smatch m;
  if (std::regex_search(section, m, std::regex("header\\s+`([^`]+)`"))) return m[1];
  REQUIRE(std::regex_search(section, m, std::regex("`(# [^`]+)` header")));
  return m[1];
}

// Every `token` in text, in order.
inline std::vector<std::string> backticked(const std::string& text) {
  std::vector<std::string> tokens;
  const std::regex code("`([^`]+)`");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), code); it != std::sregex_iterator(); ++it) {
    tokens.push_back((*it)[1]);
  }
  return tokens;
}

// column -> unit from a section's `| column | unit | meaning |` table. A
// row names its columns as `a`, `a,b,c`, `a`, `b` or `a` ... `b` (the
// header's columns from a to b).
inline std::map<std::string, std::string> documentedUnits(const std::string& section,
                                                          const std::vector<std::string>& header) {
  std::map<std::string, std::string> units;
  std::istringstream lines(section);
  std::string line;
  while (std::getline(lines, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, std::regex("\\| (`[^|]+) \\|\\s*([^|]*?)\\s*\\|.*"))) continue;
    const std::string names = m[1], unit = m[2];
    std::vector<std::string> columns;
    for (const std::string& token : backticked(names)) {
      for (const std::string& c : csvFields(token)) columns.push_back(c);
    }
    if (names.find("...") != std::string::npos) {
      REQUIRE(columns.size() == 2);
      std::size_t from = 0, to = 0;
      for (std::size_t i = 0; i < header.size(); ++i) {
        if (header[i] == columns[0]) from = i;
        if (header[i] == columns[1]) to = i;
      }
      REQUIRE(from < to);
      columns.assign(header.begin() + static_cast<long>(from), header.begin() + static_cast<long>(to) + 1);
    }
    for (const std::string& c : columns) units[c] = unit;
  }
  return units;
}

inline bool parseNumber(const std::string& text, double* value) {
  std::istringstream in(text);
  return static_cast<bool>(in >> *value) && in.peek() == std::char_traits<char>::eof();
}

// The simulated ground truth, `t tx ty tz qx qy qz qw` lines.
struct TruthPoses {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Quaterniond> q;
  // The index of the pose nearest to time, or -1 beyond 5 ms (evo's association).
  long nearest(double time) const {
    const auto it = std::lower_bound(t.begin(), t.end(), time);
    long best = -1;
    double gap = 0.005;
    for (auto c : {it, it == t.begin() ? it : it - 1}) {
      if (c != t.end() && std::abs(*c - time) <= gap) {
        gap = std::abs(*c - time);
        best = c - t.begin();
      }
    }
    return best;
  }
};

// One TUM line, split: 8 numbers or a failure naming the line.
inline std::vector<double> tumNumbers(const std::string& line, const std::string& where) {
  std::istringstream in(line);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  INFO(where << ": " << line);
  REQUIRE((in.eof() && v.size() == 8));
  return v;
}

inline TruthPoses readTruth(const std::string& path) {
  TruthPoses truth;
  const std::vector<std::string> lines = readLines(path);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty() || lines[i][0] == '#') continue;
    const std::vector<double> v = tumNumbers(lines[i], path + ":" + std::to_string(i + 1));
    truth.t.push_back(v[0]);
    truth.p.emplace_back(v[1], v[2], v[3]);
    truth.q.emplace_back(v[7], v[4], v[5], v[6]);
  }
  REQUIRE(truth.t.size() > 1);
  return truth;
}

// A trajectory file: the documented header, then TUM poses in time order
// on the IMU clock, metres, x y z w unit quaternions matching the truth.
inline void checkTrajectoryFile(const std::string& path, const std::string& header, const TruthPoses& truth) {
  const std::vector<std::string> lines = readLines(path);
  REQUIRE(lines.size() > 1);
  CHECK(lines[0] == header);
  double previous = -1e300;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string where = path + ":" + std::to_string(i + 1);
    const std::vector<double> v = tumNumbers(lines[i], where);
    INFO(where << ": " << lines[i]);
    CHECK(v[0] > previous);
    previous = v[0];
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    CHECK(std::abs(q.norm() - 1.0) < 1e-6);
    const long k = truth.nearest(v[0]);
    REQUIRE(k >= 0);  // a time on the truth's (IMU) clock, in s
    CHECK((Eigen::Vector3d(v[1], v[2], v[3]) - truth.p[k]).norm() < 1.0);
    CHECK(q.angularDistance(truth.q[k]) * 180.0 / M_PI < 10.0);
  }
}

// One CSV value against its documented unit (see the header comment).
inline void checkCsvValue(const std::string& column, const std::string& unit, const std::string& text,
                          const TruthPoses& truth) {
  INFO("column " << column << " (unit '" << unit << "'): " << text);
  if (unit == "token") {
    CHECK(std::regex_match(text, std::regex("[a-z_]+")));
    return;
  }
  double v = 0.0;
  REQUIRE(parseNumber(text, &v));
  CHECK(std::isfinite(v));
  if (unit == "0/1") CHECK((v == 0.0 || v == 1.0));
  if (unit == "0..7") CHECK((v == std::floor(v) && v >= 0.0 && v <= 7.0));
  if (unit == "s (wall)") CHECK((v >= 0.0 && v < 10.0));
  if (unit == "s" && column == "t") CHECK((v >= truth.t.front() && v <= truth.t.back()));
  if (unit == "s" && column == "time_delay") CHECK(std::abs(v) < 0.05);
  if (unit.empty() && column[0] != 'q') CHECK((v == std::floor(v) && v >= 0.0));  // counts
}

// A CSV file of a section: the documented header, every column in the
// section's table, every value of its unit; returns the rows by column.
inline std::vector<std::map<std::string, double>> checkCsvFile(const std::string& path, const std::string& section,
                                                               const TruthPoses& truth) {
  const std::string header = documentedHeader(section);
  const std::vector<std::string> columns = csvFields(header);
  const std::map<std::string, std::string> units = documentedUnits(section, columns);
  for (const std::string& c : columns) {
    INFO(path << ": column " << c << " has no row in the page's table");
    CHECK(units.count(c) == 1);
  }
  CHECK(units.size() == columns.size());
  const std::vector<std::string> lines = readLines(path);
  REQUIRE(lines.size() > 1);
  CHECK(lines[0] == header);
  std::vector<std::map<std::string, double>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    INFO(path << ":" << i + 1 << ": " << lines[i]);
    const std::vector<std::string> fields = csvFields(lines[i]);
    REQUIRE(fields.size() == columns.size());
    std::map<std::string, double> row;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      checkCsvValue(columns[c], units.count(columns[c]) ? units.at(columns[c]) : "", fields[c], truth);
      double v = 0.0;
      if (parseNumber(fields[c], &v)) row[columns[c]] = v;
    }
    rows.push_back(row);
  }
  return rows;
}

inline void checkCalibration(const std::vector<std::map<std::string, double>>& rows) {
  for (const auto& r : rows) {
    const Eigen::Vector3d p(r.at("px"), r.at("py"), r.at("pz"));
    CHECK((p.norm() > 0.0 && p.norm() < 1.0));
    const Eigen::Quaterniond q(r.at("qw"), r.at("qx"), r.at("qy"), r.at("qz"));
    CHECK(std::abs(q.norm() - 1.0) < 1e-6);
  }
}

inline void checkTimings(const std::vector<std::map<std::string, double>>& rows) {
  const std::vector<std::string> stages = {"map_update_s",     "association_s",  "first_solve_s",
                                           "outlier_culling_s", "second_solve_s", "marginalization_s"};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    CHECK(rows[k].at("keyframe") == static_cast<double>(k));
    double sum = 0.0;
    for (const std::string& s : stages) sum += rows[k].at(s);
    CHECK(sum <= rows[k].at("total_s") + 1e-6);  // written with 6 significant digits at least
  }
}

// states_keyframes.csv: the keyframe trajectory's lines, with a velocity
// that is the truth's (its central difference over one IMU interval; bound
// 0.3 m/s: far above a working estimate's cm/s, below what a velocity in b
// instead of w shows once the heading has turned by 15 deg at 1.2 m/s) and
// biases within the IMU presets' turn-on ranges (0.1 rad/s, 1 m/s^2).
inline void checkStates(const std::vector<std::map<std::string, double>>& rows, const std::string& keyframes_path,
                        const TruthPoses& truth) {
  const std::vector<std::string> lines = readLines(keyframes_path);
  REQUIRE(rows.size() + 1 == lines.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::map<std::string, double>& r = rows[k];
    const std::vector<double> tum = tumNumbers(lines[k + 1], keyframes_path);
    INFO("states_keyframes.csv row " << k + 1 << " against " << lines[k + 1]);
    const char* pose_columns[] = {"t", "px", "py", "pz", "qx", "qy", "qz", "qw"};
    for (int c = 0; c < 8; ++c) CHECK(r.at(pose_columns[c]) == tum[static_cast<std::size_t>(c)]);
    const long i = truth.nearest(r.at("t"));
    REQUIRE((i > 0 && i + 1 < static_cast<long>(truth.t.size())));
    const Eigen::Vector3d v_true = (truth.p[i + 1] - truth.p[i - 1]) / (truth.t[i + 1] - truth.t[i - 1]);
    CHECK((Eigen::Vector3d(r.at("vx"), r.at("vy"), r.at("vz")) - v_true).norm() < 0.3);
    CHECK(Eigen::Vector3d(r.at("bgx"), r.at("bgy"), r.at("bgz")).norm() < 0.1);
    CHECK(Eigen::Vector3d(r.at("bax"), r.at("bay"), r.at("baz")).norm() < 1.0);
  }
}

// events.txt: header, time order, kinds from the page, t with 6 decimals.
inline void checkEvents(const std::string& path, const std::string& doc) {
  const std::string section = documentSection(doc, "### events.txt");
  const std::vector<std::string> lines = readLines(path);
  REQUIRE(!lines.empty());
  CHECK(lines[0] == documentedHeader(section));
  const std::size_t from = section.find("`kind`: one token"), to = section.find("(`EventKind`");
  REQUIRE((from != std::string::npos && to != std::string::npos));
  const std::vector<std::string> documented = backticked(section.substr(from + 6, to - from - 6));
  const std::set<std::string> kinds(documented.begin(), documented.end());
  REQUIRE(kinds.size() > 5);
  for (const std::string& kind : checkEventsFile(path)) CHECK(kinds.count(kind) == 1);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    INFO(path << ":" << i + 1 << ": " << lines[i]);
    CHECK(std::regex_match(lines[i], std::regex("-?[0-9]+\\.[0-9]{6} [a-z_]+ .*")));
  }
}

// run.json: exactly the keys the page lists, the documented format.
inline void checkRunJson(const std::string& path, const std::string& doc) {
  std::smatch m;
  REQUIRE(std::regex_search(doc, m, std::regex("`\\{\"format\": \"(balins-run/[0-9]+)\", ([^`]*)\\}`")));
  std::set<std::string> documented = {"format"};
  std::istringstream names(m[2].str());
  for (std::string key; std::getline(names, key, ',');) documented.insert(key.substr(key.find_first_not_of(' ')));
  const eval::JsonValue json = eval::JsonValue::parseFile(path);
  const std::vector<std::string> keys = json.keys();
  CHECK(std::set<std::string>(keys.begin(), keys.end()) == documented);
  CHECK(json.at("format", path).asString(path) == m[1].str());
}

// Every file of the folder is on the page and every file the page lists is
// there, but for `absent` (files the run does not write).
inline void checkFileList(const std::string& dir, const std::string& doc, const std::set<std::string>& absent) {
  std::set<std::string> documented;
  for (const std::string& name : backticked(documentSection(doc, "## When files are written"))) {
    if (std::regex_match(name, std::regex("[a-z_]+\\.(txt|csv|json|yaml)"))) documented.insert(name);
  }
  std::set<std::string> present;
  DIR* d = ::opendir(dir.c_str());
  REQUIRE(d != nullptr);
  for (dirent* e; (e = ::readdir(d)) != nullptr;) {
    if (e->d_name[0] != '.') present.insert(e->d_name);
  }
  ::closedir(d);
  for (const std::string& name : absent) documented.erase(name);
  CHECK(present == documented);
}

// The whole folder of a run; truth_path: the ground truth of its input
// (a bag run writes no metrics, but its times and poses are checked alike).
inline void checkDocumentedResultFolder(const std::string& dir, const std::string& truth_path,
                                        const std::set<std::string>& absent) {
  const std::string doc = documentText();
  checkFileList(dir, doc, absent);
  const TruthPoses truth = readTruth(truth_path);
  const std::string tum_header = documentedHeader(documentSection(doc, "### trajectory_realtime.txt, trajectory_keyframes.txt"));
  CHECK(tum_header == "# t tx ty tz qx qy qz qw");
  checkTrajectoryFile(dir + "/trajectory_realtime.txt", tum_header, truth);
  checkTrajectoryFile(dir + "/trajectory_keyframes.txt", tum_header, truth);
  checkStates(checkCsvFile(dir + "/states_keyframes.csv", documentSection(doc, "### states_keyframes.csv"), truth),
              dir + "/trajectory_keyframes.txt", truth);
  checkCalibration(checkCsvFile(dir + "/calibration.csv", documentSection(doc, "### calibration.csv"), truth));
  checkTimings(checkCsvFile(dir + "/timings.csv", documentSection(doc, "### timings.csv"), truth));
  checkEvents(dir + "/events.txt", doc);
  checkRunJson(dir + "/run.json", doc);
  for (const char* name : {"metrics.json", "metrics_keyframes.json"}) {
    if (absent.count(name)) continue;
    const std::string path = dir + "/" + name;
    CHECK(eval::JsonValue::parseFile(path).at("format", path).asString(path) == "balins-eval/1");
  }
}

}  // namespace balins::test
