// `balins run` on mutated bags (tests/tools/run_fuzz.h); also under the
// sanitizers: a bag run is short.
#include <catch2/catch.hpp>

#include "tests/tools/run_fuzz.h"
#include "tests/tools/written_bags.h"

namespace balins::test {

TEST_CASE("run fuzz: balins run on mutated bags ends with a result or a clear error", "[cli][fuzz]") {
  ::mkdir(kFuzzTmp.c_str(), 0755);
  const std::string source = writtenBagDir("python_bags_run_fuzz") + "/written_none.bag";
  const std::vector<std::uint8_t> original = bag::test::readFileBytes(source);
  const std::string bag = kFuzzTmp + "/mutated.bag";
  std::mt19937_64 rng(21);
  const std::size_t runs = runsOr(100);
  for (std::size_t i = 0; i < runs; ++i) {
    std::vector<std::uint8_t> bytes = original;
    const std::string what = mutate(bytes, rng);
    bag::test::writeFileBytes(bag, bytes);
    checkEndsCleanly({BALINS_EXECUTABLE, "run", bag, "--lidar-topic", "/livox", "--imu-topic", "/imu", "--out",
                      kFuzzTmp + "/bag_out", "--quiet"},
                     "written_none.bag, " + what);
  }
}

}  // namespace balins::test
