// Bags cut like a recording that ended without closing: the reader walks the
// chunks (tools/bag/bag_recovery.h) and returns exactly the messages whose
// records lie whole before the cut, in time order (tests/tools/bag_cut_check.h
// says how the expectation is made). Every record boundary of cruise_example:
// test_bag_cut_all.cpp (slow).
#include <catch2/catch.hpp>

#include "tests/tools/bag_cut_check.h"
#include "tests/tools/written_bags.h"

using namespace balins::bag;
using namespace balins::bag::test;


TEST_CASE("Cut bag: every byte length of the three-chunk bag gives exactly the whole records' messages",
          "[bag][cut]") {
  const std::string bag = kRealBagDir + "cruise_example-unsorted-chunks.bag";
  std::vector<std::uint64_t> cuts;
  for (std::uint64_t n = 0; n < readFileBytes(bag).size(); ++n) cuts.push_back(n);
  checkUncompressedCuts(bag, cuts);
}

TEST_CASE("Cut bag: cruise_example at record boundaries and inside records", "[bag][cut]") {
  const std::string bag = kRealBagDir + "cruise_example.bag";
  checkUncompressedCuts(bag, boundaries(bag, 37));  // ~240 of its ~8700 records; all in the slow test
  checkUncompressedCuts(bag, randomInside(readFileBytes(bag), 100, 11));
}

TEST_CASE("Cut bag: python3-rosbag bags of every decoder type, uncompressed, every record boundary",
          "[bag][cut]") {
  const std::string bag = writtenBagDir() + "/written_none.bag";
  checkUncompressedCuts(bag, boundaries(bag, 1));
  checkUncompressedCuts(bag, randomInside(readFileBytes(bag), 200, 12));
}

TEST_CASE("Cut bag: bz2 chunks keep the chunks before the cut", "[bag][cut]") {
  checkCompressedCuts(writtenBagDir() + "/written_bz2.bag", 50, 14);
}

TEST_CASE("Cut bag: lz4 chunks give exactly the messages whose bytes decode before the cut", "[bag][cut]") {
  checkLz4Cuts(writtenBagDir() + "/written_lz4.bag", 100, 13);
  checkLz4Cuts(kRealBagDir + "cruise_example-lz4.bag", 100, 15);
}

TEST_CASE("Cut bag: bag info names the case; an intact bag reads its index", "[bag][cut]") {
  const std::string source = kRealBagDir + "cruise_example.bag";
  CHECK_FALSE(BagReader(source).recovery().used);
  const std::vector<std::uint8_t> bytes = readFileBytes(source);
  writeCut(bytes, 400000, kCutTmp + "info.bag");
  const BagReader cut(kCutTmp + "info.bag");
  REQUIRE(cut.recovery().used);
  const std::string line = cut.recovery().summary(cut.fileSize());
  CHECK(line.find("no usable index") != std::string::npos);
  CHECK(line.find("index_pos") != std::string::npos);
  CHECK(line.find("chunk at byte 4117 is cut") != std::string::npos);
  CHECK(cut.recovery().readable_end <= 400000);
  CHECK(cut.recovery().readable_end > 390000);
  // rosbag's own unclosed bag: index_pos 0 in the header, every chunk closed.
  std::vector<std::uint8_t> unclosed = bytes;
  const std::size_t at = findText(unclosed, "index_pos=") + 10;
  std::fill(unclosed.begin() + static_cast<std::ptrdiff_t>(at), unclosed.begin() + static_cast<std::ptrdiff_t>(at) + 8, 0);
  writeFileBytes(kCutTmp + "unclosed.bag", unclosed);
  CHECK(readMessages(kCutTmp + "unclosed.bag") == readMessages(source));
  CHECK(BagReader(kCutTmp + "unclosed.bag").recovery().reason.find("index_pos is 0") != std::string::npos);
  // Per-topic time ranges from the walk's entries: those of the index.
  const auto walked = BagReader(kCutTmp + "unclosed.bag").topicTimeRanges();
  const auto indexed = BagReader(source).topicTimeRanges();
  REQUIRE(walked.size() == indexed.size());
  for (const auto& [topic, range] : indexed) {
    INFO(topic);
    REQUIRE(walked.count(topic) == 1);
    CHECK(walked.at(topic).start == range.start);
    CHECK(walked.at(topic).end == range.end);
  }
}
