// Test helper: reading the streamed files of a `balins run` result folder
// back, line by line, and checking the shape docs/design.md gives them.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace balins::test {

// The whole file ("" when it cannot be read: the checks on it then fail).
inline std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every line of a file; a last line without '\n' is reported as a failure
// (the writer never leaves one).
inline std::vector<std::string> readLines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  INFO(path);
  CHECK((text.empty() || text.back() == '\n'));
  std::vector<std::string> lines;
  std::istringstream lines_in(text);
  std::string line;
  while (std::getline(lines_in, line)) lines.push_back(line);
  return lines;
}

// Comma-separated fields of a CSV line.
inline std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) fields.push_back(f);
  return fields;
}

// events.txt: after the header, "t kind message" with t a number, kind a
// token, the times non-decreasing. Returns the kinds in file order.
inline std::vector<std::string> checkEventsFile(const std::string& path) {
  const std::vector<std::string> lines = readLines(path);
  REQUIRE(!lines.empty());
  CHECK(lines.front() == "# t kind message");
  std::vector<std::string> kinds;
  double previous = -1e300;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    INFO(path << ":" << i + 1 << ": " << lines[i]);
    std::istringstream in(lines[i]);
    double t = 0.0;
    std::string kind;
    REQUIRE(static_cast<bool>(in >> t >> kind));
    CHECK(t >= previous);
    previous = t;
    kinds.push_back(kind);
  }
  return kinds;
}

}  // namespace balins::test
