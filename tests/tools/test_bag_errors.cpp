// Bad input gives a BagError that names the file (or topic), the byte
// offset or record, and what was wrong: one test per kind of damage, made by
// editing known fields of the real bags, plus hand-serialized messages for
// the decoders.
#include <catch2/catch.hpp>

#include <cstring>

#include "tests/tools/test_bag_files.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/imu_decoder.h"
#include "tools/bag/livox_decoder.h"
#include "tools/bag/pointcloud2_decoder.h"

using namespace balins::bag;
using namespace balins::bag::test;
using Catch::Contains;

namespace {

const std::string kTmp = std::string(BALINS_TEST_TMP_DIR) + "/errors_";

// Writes an edited copy of a real bag and returns its path.
template <typename Edit>
std::string editedCopy(const std::string& bag, const std::string& name, Edit edit) {
  std::vector<std::uint8_t> bytes = readFileBytes(kRealBagDir + bag);
  edit(bytes);
  const std::string path = kTmp + name + ".bag";
  writeFileBytes(path, bytes);
  return path;
}

void readEverything(const std::string& path) {
  BagReader bag(path);
  auto s = bag.messages();
  BagMessage m;
  while (s.next(m)) {
  }
}

// Little-endian serializer for hand-made messages.
struct Writer {
  std::vector<std::uint8_t> bytes;
  template <typename T>
  Writer& put(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
    return *this;
  }
  Writer& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
    return *this;
  }
  Writer& header(std::uint32_t sec) { return put<std::uint32_t>(0).put<std::uint32_t>(sec).put<std::uint32_t>(0).str("f"); }
};

BagMessage message(const Connection& c, const std::vector<std::uint8_t>& bytes) {
  BagMessage m;
  m.connection = &c;
  m.time = Time{100, 0};
  m.data = bytes.data();
  m.size = bytes.size();
  return m;
}

Connection connection(const std::string& type, const std::string& md5) {
  Connection c;
  c.topic = "/test";
  c.type = type;
  c.md5sum = md5;
  return c;
}

}  // namespace

TEST_CASE("Missing file and non-bag files", "[bag][errors]") {
  CHECK_THROWS_WITH(BagReader(kTmp + "does_not_exist.bag"), Contains("cannot open bag file") && Contains("does_not_exist"));
  writeFileBytes(kTmp + "text.bag", {'h', 'e', 'l', 'l', 'o', '\n', 'w', 'o', 'r', 'l', 'd', '!', '!', '!'});
  CHECK_THROWS_WITH(BagReader(kTmp + "text.bag"), Contains("not a ROS bag") && Contains("byte offset 0"));
  writeFileBytes(kTmp + "short.bag", {'#', 'R'});
  CHECK_THROWS_WITH(BagReader(kTmp + "short.bag"), Contains("shorter than the version line"));
}

TEST_CASE("Another format version is named", "[bag][errors]") {
  const std::string path = editedCopy("cruise_no-messages.bag", "v12", [](auto& b) {
    const std::string v12 = "#ROSRECORD V1.2\n";
    b.insert(b.begin(), v12.begin(), v12.begin() + 3);  // make room: 16 vs 13 bytes
    std::copy(v12.begin(), v12.end(), b.begin());
  });
  CHECK_THROWS_WITH(BagReader(path), Contains("'#ROSRECORD V1.2'") && Contains("format 2.0 only"));
}

TEST_CASE("An unindexed or truncated bag is read by walking its chunks; the reason names the byte and record",
          "[bag][errors]") {
  // Exact messages of cut bags: test_bag_cut.cpp. Here: what the reader says.
  const std::string path = editedCopy("cruise_example.bag", "unindexed", [](auto& b) {
    const std::size_t at = findText(b, "index_pos=") + 10;
    std::fill(b.begin() + at, b.begin() + at + 8, 0);
  });
  const BagReader unindexed(path);
  CHECK(unindexed.messageCount() == 8647);
  CHECK_THAT(unindexed.recovery().reason, Contains("index_pos is 0") && Contains("record at byte offset 13"));
  const std::vector<std::uint8_t> full = readFileBytes(kRealBagDir + "cruise_example.bag");
  // Cut inside the index section (the last 2 kB: chunk-info record).
  std::vector<std::uint8_t> cut(full.begin(), full.end() - 20);
  writeFileBytes(kTmp + "truncated.bag", cut);
  const BagReader in_index(kTmp + "truncated.bag");
  CHECK(in_index.messageCount() == 8647);
  CHECK_THAT(in_index.recovery().reason, Contains(kTmp + "truncated.bag") && Contains("byte offset") &&
                                             Contains("chunk info") && Contains("readable data ends at byte"));
  // Cut inside the chunk (before the index): the index position is outside.
  cut.assign(full.begin(), full.begin() + 100000);
  writeFileBytes(kTmp + "truncated2.bag", cut);
  const BagReader in_chunk(kTmp + "truncated2.bag");
  CHECK(in_chunk.messageCount() > 0);
  CHECK(in_chunk.messageCount() < 8647);
  CHECK_THAT(in_chunk.recovery().reason, Contains("index_pos") && Contains("outside the file") &&
                                             Contains("chunk at byte 4117 is cut"));
  // Not one readable message: an error that says what was tried.
  cut.assign(full.begin(), full.begin() + 4200);
  writeFileBytes(kTmp + "truncated3.bag", cut);
  CHECK_THROWS_WITH(BagReader(kTmp + "truncated3.bag"),
                    Contains(kTmp + "truncated3.bag") && Contains("no readable message") && Contains("byte"));
}

TEST_CASE("An unknown chunk compression is named", "[bag][errors]") {
  const std::string path = editedCopy("cruise_example.bag", "zstd", [](auto& b) {
    const std::size_t at = findText(b, "compression=none") + 12;
    std::memcpy(&b[at], "zstd", 4);
  });
  CHECK_THROWS_WITH(BagReader(path), Contains("unsupported chunk compression 'zstd'") && Contains("chunk at byte 4117"));
}

TEST_CASE("Corrupt compressed chunk data: error names the chunk and the format", "[bag][errors]") {
  const std::string lz4 = editedCopy("cruise_example-lz4.bag", "lz4_corrupt", [](auto& b) {
    for (std::size_t i = 0; i < 64; ++i) b[50000 + i] ^= 0x5a;  // inside the single chunk's data
  });
  CHECK_THROWS_WITH(readEverything(lz4), Contains("chunk at byte 4117 (lz4)"));
  const std::string bz2 = editedCopy("cruise_example-bz2.bag", "bz2_corrupt", [](auto& b) {
    for (std::size_t i = 0; i < 64; ++i) b[50000 + i] ^= 0x5a;
  });
  CHECK_THROWS_WITH(readEverything(bz2), Contains("chunk at byte 4117 (bz2): bz2 data"));
}

TEST_CASE("A chunk size field that disagrees with the data", "[bag][errors]") {
  for (const char* bag : {"cruise_example-bz2.bag", "cruise_example-lz4.bag"}) {
    std::uint32_t size = 0;
    const std::string path = editedCopy(bag, "size", [&](auto& b) {
      const std::size_t at = findText(b, "size=", 4117) + 5;
      std::memcpy(&size, &b[at], 4);
      const std::uint32_t announced = size + 100;  // 100 bytes more than the chunk holds
      std::memcpy(&b[at], &announced, 4);
    });
    INFO(bag);
    CHECK_THROWS_WITH(readEverything(path), Contains("decompresses to " + std::to_string(size) +
                                                     " bytes, the chunk header says " + std::to_string(size + 100)));
  }
}

TEST_CASE("Imu decoder: truncated data and extra bytes", "[bag][errors]") {
  const Connection c = connection("sensor_msgs/Imu", kImuMd5);
  Writer w;
  w.header(100);
  for (int i = 0; i < 4 + 9 + 3 + 9 + 3 + 9; ++i) w.put<double>(i);
  std::vector<std::uint8_t> bytes = w.bytes;
  CHECK_NOTHROW(decodeImu(message(c, bytes)));
  bytes.pop_back();
  CHECK_THROWS_WITH(decodeImu(message(c, bytes)),
                    Contains("topic /test") && Contains("truncated linear_acceleration_covariance") && Contains("byte offset"));
  bytes = w.bytes;
  bytes.push_back(0);
  CHECK_THROWS_WITH(decodeImu(message(c, bytes)), Contains("1 bytes left after the last field"));
  std::vector<std::uint8_t> nan = w.bytes;
  const double bad = std::nan("");
  std::memcpy(&nan[17 + 4 * 8 + 9 * 8], &bad, 8);  // angular_velocity.x (header 17 bytes)
  CHECK_THROWS_WITH(decodeImu(message(c, nan)), Contains("non-finite"));
}

namespace {

// A PointCloud2 with the given fields ("name:offset:datatype") and raw data.
std::vector<std::uint8_t> cloud(const std::vector<std::tuple<std::string, std::uint32_t, std::uint8_t>>& fields,
                                std::uint32_t width, std::uint32_t point_step, std::uint32_t row_step,
                                const std::vector<std::uint8_t>& data) {
  Writer w;
  w.header(100).put<std::uint32_t>(1).put<std::uint32_t>(width).put<std::uint32_t>(static_cast<std::uint32_t>(fields.size()));
  for (const auto& [name, offset, datatype] : fields) w.str(name).put<std::uint32_t>(offset).put<std::uint8_t>(datatype).put<std::uint32_t>(1);
  w.put<std::uint8_t>(0).put<std::uint32_t>(point_step).put<std::uint32_t>(row_step);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  w.bytes.insert(w.bytes.end(), data.begin(), data.end());
  w.put<std::uint8_t>(1);
  return w.bytes;
}

}  // namespace

TEST_CASE("PointCloud2 decoder: inconsistent layouts are errors naming the field", "[bag][errors]") {
  const Connection c = connection("sensor_msgs/PointCloud2", kPointCloud2Md5);
  const std::vector<std::tuple<std::string, std::uint32_t, std::uint8_t>> xyz_t = {
      {"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"time", 12, 7}};
  std::vector<std::uint8_t> data(16 * 4, 0);
  CHECK(decodePointCloud2(message(c, cloud(xyz_t, 4, 16, 64, data))).points.size() == 4);
  CHECK_THROWS_WITH(decodePointCloud2(message(c, cloud(xyz_t, 4, 16, 64, std::vector<std::uint8_t>(63)))),
                    Contains("exceeds the 63 data bytes"));
  CHECK_THROWS_WITH(decodePointCloud2(message(c, cloud(xyz_t, 4, 16, 60, data))), Contains("row_step 60 is smaller"));
  CHECK_THROWS_WITH(decodePointCloud2(message(c, cloud(xyz_t, 4, 14, 64, data))),
                    Contains("field 'time'") && Contains("does not fit in point_step 14"));
  CHECK_THROWS_WITH(decodePointCloud2(message(c, cloud({{"x", 0, 7}, {"y", 4, 7}, {"time", 8, 7}}, 4, 16, 64, data))),
                    Contains("no field 'z'") && Contains("x, y, time"));
  CHECK_THROWS_WITH(decodePointCloud2(message(c, cloud({{"x", 0, 7}, {"y", 4, 9}, {"z", 8, 7}, {"time", 12, 7}}, 4, 16,
                                                       64, data))),
                    Contains("field 'y' has unknown datatype 9"));
  const auto no_time = cloud({{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}}, 4, 16, 64, data);
  PointCloud2Stats no_time_stats;
  CHECK(decodePointCloud2(message(c, no_time), {}, &no_time_stats).points.size() == 4);  // no time-like field
  CHECK(no_time_stats.time_field.empty());
  PointCloud2Options none;
  none.time_format = PointTimeFormat::kNone;
  const balins::LidarFrame frame = decodePointCloud2(message(c, no_time), none);
  CHECK(frame.points.size() == 4);
  CHECK(frame.timestamp == 100.0);
  // A ring value outside 0..255 (uint16 300).
  std::vector<std::uint8_t> ring_data(16, 0);
  const std::uint16_t ring = 300;
  std::memcpy(&ring_data[12], &ring, 2);
  CHECK_THROWS_WITH(decodePointCloud2(message(c, cloud({{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"ring", 12, 4}}, 1, 16,
                                                       16, ring_data)),
                                      none),
                    Contains("field 'ring'") && Contains("outside 0..255"));
  // Claimed 2^30 fields in a short message: rejected before any allocation.
  Writer huge;
  huge.header(100).put<std::uint32_t>(1).put<std::uint32_t>(1).put<std::uint32_t>(1u << 30);
  CHECK_THROWS_WITH(decodePointCloud2(message(c, huge.bytes)), Contains("fields: array of 1073741824 elements"));
}

TEST_CASE("Livox decoder: point_num disagreeing with the points array", "[bag][errors]") {
  const Connection c = connection("livox_ros_driver/CustomMsg", kLivoxCustomMsgMd5);
  Writer w;
  w.header(100).put<std::uint64_t>(100000000000ull).put<std::uint32_t>(2).put<std::uint8_t>(0);
  w.put<std::uint8_t>(0).put<std::uint8_t>(0).put<std::uint8_t>(0).put<std::uint32_t>(1);
  w.put<std::uint32_t>(5).put<float>(1).put<float>(2).put<float>(3).put<std::uint8_t>(4).put<std::uint8_t>(0).put<std::uint8_t>(1);
  CHECK_THROWS_WITH(decodeLivoxCustomMsg(message(c, w.bytes)), Contains("point_num 2 but the points array holds 1"));
  const Connection wrong = connection("livox_ros_driver/CustomMsg", "0123456789abcdef0123456789abcdef");
  CHECK_THROWS_WITH(decodeLivoxCustomMsg(message(wrong, w.bytes)),
                    Contains("md5 0123456789abcdef0123456789abcdef") && Contains(kLivoxCustomMsgMd5));
}
