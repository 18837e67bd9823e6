// cruise_example.bag cut at every one of its ~8700 record boundaries (slow:
// ~10 s in Release); the faster selection runs in test_bag_cut.cpp.
#include <catch2/catch.hpp>

#include "tests/tools/bag_cut_check.h"

using namespace balins::bag;
using namespace balins::bag::test;

TEST_CASE("Cut bag: cruise_example at every record boundary", "[bag][cut]") {
  const std::string bag = kRealBagDir + "cruise_example.bag";
  checkUncompressedCuts(bag, boundaries(bag, 1));
}

