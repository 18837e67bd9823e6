// `balins run` on a dataset folder with one mutated file
// (tests/tools/run_fuzz.h); slow: each run simulates and estimates 10 s.
#include <catch2/catch.hpp>

#include "tests/tools/run_fuzz.h"

namespace balins::test {

TEST_CASE("run fuzz: balins run on a dataset folder with one mutated file ends with a result or a clear error",
          "[cli][fuzz]") {
  ::mkdir(kFuzzTmp.c_str(), 0755);
  const std::string seq = kFuzzTmp + "/dataset";
  REQUIRE(runChild({BALINS_EXECUTABLE, "simulate", "--config",
                          std::string(BALINS_SOURCE_DIR) + "/configs/sim/quick_campus.yaml", "--seed", "3",
                          "--duration", "10", "--out", seq}) == 0);
  const std::vector<std::string> files = {"sensors.yaml", "imu.csv", "lidar/index.csv", "lidar/000040.ply",
                                          "groundtruth.txt", "truth.yaml"};
  std::mt19937_64 rng(22);
  const std::size_t runs = runsOr(48);
  for (std::size_t i = 0; i < runs; ++i) {
    const std::string file = files[i % files.size()];
    const std::string path = seq + "/" + file;
    const std::vector<std::uint8_t> original = bag::test::readFileBytes(path);
    std::vector<std::uint8_t> bytes = original;
    const std::string what = mutate(bytes, rng);
    bag::test::writeFileBytes(path, bytes);
    checkEndsCleanly({BALINS_EXECUTABLE, "run", seq, "--out", kFuzzTmp + "/dataset_out", "--quiet"}, file + ", " + what);
    bag::test::writeFileBytes(path, original);
  }
}

}  // namespace balins::test
