// Test helper: `balins run` end to end on mutations of a small bag and of a small dataset
// folder (byte flips, truncations, corrupted length fields, inserted and
// deleted bytes): every run must end by itself (never a crash, an abort or
// a sanitizer report, which ends the process by a signal or a non-0/1
// status), with exit status 0, or 1 and a one-line error on stderr.
// BALINS_RUN_FUZZ_RUNS sets the number of mutations per input (the issue's
// 2000+ on request; the default keeps CI short, and the sanitizer pass runs
// the bag part).
#pragma once

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/child_process.h"
#include "tests/tools/run_result_files.h"
#include "tests/tools/test_bag_files.h"

namespace balins::test {


inline const std::string kFuzzTmp = std::string(BALINS_TEST_TMP_DIR) + "/run_fuzz";

inline std::size_t runsOr(std::size_t default_runs) {
  const char* v = std::getenv("BALINS_RUN_FUZZ_RUNS");
  return v ? static_cast<std::size_t>(std::strtoul(v, nullptr, 10)) : default_runs;
}

// One mutation of bytes, described for the failure message.
inline std::string mutate(std::vector<std::uint8_t>& b, std::mt19937_64& rng) {
  const auto uniform = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const std::size_t at = uniform(b.size());
  switch (uniform(5)) {
    case 0:
      b[at] ^= static_cast<std::uint8_t>(1u << uniform(8));
      return "bit flip at " + std::to_string(at);
    case 1:
      b.resize(at);
      return "truncated to " + std::to_string(at);
    case 2: {  // a length field: 4 bytes, little endian, made huge, zero or off by a little
      const std::uint32_t values[3] = {0xffffffffu, 0u, static_cast<std::uint32_t>(uniform(1u << 20))};
      const std::uint32_t v = values[uniform(3)];
      for (std::size_t k = 0; k < 4 && at + k < b.size(); ++k) b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
      return "4 bytes at " + std::to_string(at) + " set to " + std::to_string(v);
    }
    case 3: {
      const std::size_t n = 1 + uniform(16);
      std::vector<std::uint8_t> junk(n);
      for (auto& j : junk) j = static_cast<std::uint8_t>(uniform(256));
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), junk.begin(), junk.end());
      return std::to_string(n) + " bytes inserted at " + std::to_string(at);
    }
    default: {
      const std::size_t n = std::min<std::size_t>(1 + uniform(16), b.size() - at);
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
      return std::to_string(n) + " bytes deleted at " + std::to_string(at);
    }
  }
}

// Runs balins with args; the run must exit 0, or 1 with an error line.
// The stderr file is named by this process: the bag and the dataset fuzz
// executables share kFuzzTmp and run side by side under `ctest -j`.
inline void checkEndsCleanly(const std::vector<std::string>& args, const std::string& what) {
  const std::string err = kFuzzTmp + "/stderr_" + std::to_string(::getpid()) + ".txt";
  const int status = waitStatus(startChild(args, err));
  const std::string text = readText(err);
  INFO(what << "\nexit " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ", signal "
            << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << "\nstderr:\n" << text.substr(0, 2000));
  REQUIRE(WIFEXITED(status));
  REQUIRE((WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 1));
  if (WEXITSTATUS(status) == 1) REQUIRE(text.find("balins run: error: ") != std::string::npos);
}

}  // namespace balins::test
