// Fuzzing the reader and the decoders with deterministic truncations and byte
// mutations of real bags (tests/data/rosbag) and of the python3-rosbag
// bags (every decoder type). Run under AddressSanitizer + UBSan by
// tests/run_all.sh: any out-of-bounds read or undefined behaviour aborts the
// test. Every failure must be a BagError whose message names the byte offset
// (reader) or the topic (decoders); any other exception type fails the test.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <random>

#include "tests/tools/test_bag_files.h"
#include "tests/tools/written_bags.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/imu_decoder.h"
#include "tools/bag/lidar_frame_decoder.h"

using namespace balins::bag;
using balins::bag::test::kRealBagDir;


namespace {

struct Tally {
  std::size_t runs = 0;
  std::size_t opened = 0;
  std::size_t reader_errors = 0;
  std::size_t messages = 0;
  std::size_t decoded = 0;
  std::size_t decoder_errors = 0;
};

// Opens, summarizes and reads every message; decodes the types balins knows.
void exercise(const std::string& path, Tally& tally, const std::string& mutation) {
  ++tally.runs;
  try {
    BagReader bag(path);
    ++tally.opened;
    (void)bag.topics();
    (void)bag.startTime();
    (void)bag.endTime();
    auto stream = bag.messages();
    BagMessage m;
    while (stream.next(m)) {
      ++tally.messages;
      try {
        const std::string& type = m.connection->type;
        if (isImuType(type)) {
          (void)decodeImu(m);
        } else if (lidarMessageKind(type) != LidarMessageKind::kNotLidar) {
          (void)decodeLidarFrame(m);
        } else {
          continue;
        }
        ++tally.decoded;
      } catch (const BagError& e) {
        ++tally.decoder_errors;
        const std::string what = e.what();
        if (what.find("topic") == std::string::npos) FAIL(mutation << ": decoder error without topic: " << what);
      }
    }
  } catch (const BagError& e) {
    ++tally.reader_errors;
    const std::string what = e.what();
    if (what.find("byte") == std::string::npos || what.find(path) == std::string::npos) {
      FAIL(mutation << ": reader error without file and byte position: " << what);
    }
  } catch (const std::exception& e) {
    FAIL(mutation << ": exception other than BagError: " << e.what());
  }
}

// A writable copy of a bag, mutated in place and restored after each run,
// so thousands of runs cost no full rewrite of the file.
class MutableCopy {
 public:
  MutableCopy(const std::string& source, const std::string& path)
      : original_(balins::bag::test::readFileBytes(source)), path_(path) {
    balins::bag::test::writeFileBytes(path_, original_);
    fd_ = ::open(path_.c_str(), O_RDWR);
    REQUIRE(fd_ >= 0);
  }
  ~MutableCopy() { ::close(fd_); }
  const std::string& path() const { return path_; }
  std::size_t size() const { return original_.size(); }
  const std::vector<std::uint8_t>& original() const { return original_; }

  void truncate(std::size_t length) { REQUIRE(::ftruncate(fd_, static_cast<off_t>(length)) == 0); }
  void untruncate(std::size_t length) {
    REQUIRE(::pwrite(fd_, original_.data() + length, original_.size() - length, static_cast<off_t>(length)) ==
            static_cast<ssize_t>(original_.size() - length));
  }
  void set(std::size_t at, std::uint8_t value) { REQUIRE(::pwrite(fd_, &value, 1, static_cast<off_t>(at)) == 1); }
  void restore(std::size_t at) { set(at, original_[at]); }

 private:
  std::vector<std::uint8_t> original_;
  std::string path_;
  int fd_ = -1;
};

struct FuzzPlan {
  std::size_t truncations;  // random lengths (ignored with all_lengths)
  std::size_t mutations;
  bool all_lengths = false;             // every truncation length (small files)
  std::size_t decoder_errors_unmodified = 0;  // expected in the intact bag
};

void fuzz(const std::string& source, const FuzzPlan& plan, std::uint64_t seed) {
  const std::string name = source.substr(source.find_last_of('/') + 1);
  MutableCopy copy(source, std::string(BALINS_TEST_TMP_DIR) + "/fuzz_" + name);
  Tally tally;
  exercise(copy.path(), tally, name + " unmodified");
  REQUIRE(tally.reader_errors == 0);
  REQUIRE(tally.decoder_errors == plan.decoder_errors_unmodified);

  std::mt19937_64 rng(seed);
  const std::size_t n = copy.size();
  auto uniform = [&](std::size_t lo, std::size_t hi) {  // [lo, hi)
    return std::uniform_int_distribution<std::size_t>(lo, hi - 1)(rng);
  };

  const std::size_t truncations = plan.all_lengths ? n : plan.truncations;
  for (std::size_t i = 0; i < truncations; ++i) {
    const std::size_t length = plan.all_lengths ? i : uniform(0, n);
    copy.truncate(length);
    exercise(copy.path(), tally, name + " truncated to " + std::to_string(length) + " bytes");
    copy.untruncate(length);
  }

  // Byte mutations: a third anywhere, a third in the bag header and first
  // chunk/record headers, a third in the tail (the index section: connection
  // and chunk-info records, index data of the last chunk).
  const std::size_t head = std::min<std::size_t>(n, 4096 + 13 + 512);
  const std::size_t tail = n - std::min<std::size_t>(n, std::max<std::size_t>(n / 8, 1024));
  for (std::size_t i = 0; i < plan.mutations; ++i) {
    const std::size_t k = 1 + uniform(0, 4);
    std::vector<std::size_t> positions;
    std::string what = name + " mutated at";
    for (std::size_t j = 0; j < k; ++j) {
      std::size_t at;
      switch (uniform(0, 3)) {
        case 0: at = uniform(0, n); break;
        case 1: at = uniform(0, head); break;
        default: at = uniform(tail, n); break;
      }
      std::uint8_t v;
      switch (uniform(0, 4)) {
        case 0: v = static_cast<std::uint8_t>(copy.original()[at] ^ (1u << uniform(0, 8))); break;
        case 1: v = static_cast<std::uint8_t>(uniform(0, 256)); break;
        case 2: v = 0xff; break;
        default: v = 0x00; break;
      }
      copy.set(at, v);
      positions.push_back(at);
      what += " " + std::to_string(at) + "=" + std::to_string(v);
    }
    exercise(copy.path(), tally, what);
    for (std::size_t at : positions) copy.restore(at);
  }
  // Some mutations must have been detected, some must leave readable bags:
  // otherwise the fuzzing did not reach both the error paths and the decoders.
  CHECK(tally.reader_errors > 0);
  CHECK(tally.opened > 0);
  WARN(name << ": " << tally.runs << " runs, " << tally.opened << " opened, " << tally.reader_errors
            << " reader errors, " << tally.messages << " messages, " << tally.decoded << " decoded, "
            << tally.decoder_errors << " decoder errors");
}

}  // namespace

TEST_CASE("Fuzz: small real bags, every truncation length and random byte mutations", "[bag][fuzz]") {
  fuzz(kRealBagDir + "cruise_example-unsorted-chunks.bag", {0, 2000, true}, 1);
  fuzz(kRealBagDir + "cruise_no-messages.bag", {0, 500, true}, 2);
}

TEST_CASE("Fuzz: cruise_example in none, lz4 and bz2 chunks", "[bag][fuzz]") {
  // Each run reads all 8647 messages; bz2 costs ~20 ms per full read.
  fuzz(kRealBagDir + "cruise_example.bag", {60, 200}, 3);
  fuzz(kRealBagDir + "cruise_example-lz4.bag", {40, 120}, 4);
  fuzz(kRealBagDir + "cruise_example-bz2.bag", {10, 20}, 5);
}

TEST_CASE("Fuzz: rl_test1.bag (bz2: ten chunks, three connections)", "[bag][fuzz]") {
  // A full read decompresses ~4 MB of bz2 (~0.15 s): a few runs only. bz2's
  // CRC rejects mutated chunk data, so the decoders are fuzzed on the
  // uncompressed python3-rosbag bag below.
  fuzz(kRealBagDir + "rl_test1.bag", {2, 4}, 6);
}

TEST_CASE("Fuzz: python3-rosbag bags, every decoder (Imu, PointCloud2, Livox)", "[bag][fuzz]") {
  // One decoder error in the intact bags: /bad_imu's md5 differs on purpose.
  fuzz(writtenBagDir() + "/written_none.bag", {300, 1500, false, 1}, 7);
  fuzz(writtenBagDir() + "/written_lz4.bag", {100, 400, false, 1}, 8);
}
