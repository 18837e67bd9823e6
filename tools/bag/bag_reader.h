// ROS1 bag (format 2.0) reader, written for balins from the format
// specification; no ROS code is used.
//
// A bag is "#ROSBAG V2.0\n", a bag-header record (index_pos, conn_count,
// chunk_count), then chunk records, each followed by one index-data record
// per connection it holds (time + offset of each message inside the
// uncompressed chunk), and at index_pos the connection records and one
// chunk-info record per chunk (its position, time range and per-connection
// counts). Every record is <uint32 header_len><header><uint32 data_len><data>.
//
// Opening reads only the bag header, the index section and each chunk's
// record header (a bag without a usable index: its chunks, walked once,
// bag_recovery.h). A MessageStream reads the index-data records of the chunks
// that hold the chosen topics, sorts their entries by time (so chunks that
// are out of order still give messages in time order), and decompresses
// chunks on demand into a small LRU cache: memory is a few chunks plus 24
// bytes per selected message, whatever the size of the file.
//
//   balins::bag::BagReader bag("run.bag");
//   for (const auto& t : bag.topics()) std::cout << t.topic << " " << t.type << "\n";
//   auto stream = bag.messages({"/imu", "/livox/lidar"});
//   balins::bag::BagMessage m;
//   while (stream.next(m)) { ... m.connection->topic, m.time, m.data, m.size ... }
//
// Every error is a BagError naming the file, the byte offset and the record.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tools/bag/bag_error.h"
#include "tools/bag/bag_types.h"

namespace balins::bag {

struct BagReaderOptions {
  // Decompressed chunks each MessageStream keeps (least recently used is
  // evicted). rosbag writes 768 KiB chunks by default, so 4 is about 3 MiB;
  // more helps only bags whose chunks overlap in time.
  std::size_t chunk_cache_size = 4;
  // Check the content checksum of lz4 chunks (rosbag writes one). liblz4's
  // checksum costs more than the decompression itself (bench_bag); false
  // trusts the file and reads lz4 bags several times faster. Structural
  // checks (lengths, index, record framing) stay on either way.
  bool verify_lz4_checksum = true;
};

// How the reader found the bag's messages. A bag whose recording was cut
// (no index at the end: index_pos 0, or an index section that is cut or
// corrupt) is read by walking its chunk records from the start, as
// `rosbag reindex` does: connections and messages are collected in file
// order up to the last complete record; a chunk cut in the middle gives the
// messages whose records are complete (for compressed chunks: those in the
// part that decodes).
struct IndexRecovery {
  bool used = false;               // false: the bag's own index was read
  std::string reason;              // why the index was not usable
  std::uint64_t readable_end = 0;  // byte offset where the readable data ends
  // One line for people: what was met and where the data ends.
  std::string summary(std::uint64_t file_size) const;
};

struct BagIndex;  // opened file and parsed index, shared by reader and streams

// Messages of the chosen connections in time order (ties: file order).
class MessageStream {
 public:
  // Fills `out` with the next message and returns true, or returns false
  // at the end. out.data stays valid until the next call.
  bool next(BagMessage& out);
  std::size_t size() const;      // messages selected
  std::size_t position() const;  // messages returned so far

  MessageStream(MessageStream&&) noexcept;
  MessageStream& operator=(MessageStream&&) noexcept;
  ~MessageStream();

 private:
  friend class BagReader;
  struct State;
  explicit MessageStream(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

class BagReader {
 public:
  // Opens the bag and reads its index, or walks its chunks when the index is
  // missing or unusable (recovery()); throws BagError on a missing file,
  // another format version, or a bag in which not one chunk can be read.
  explicit BagReader(const std::string& path, BagReaderOptions options = {});
  ~BagReader();
  BagReader(BagReader&&) noexcept;
  BagReader& operator=(BagReader&&) noexcept;

  const std::string& path() const;
  std::uint64_t fileSize() const;
  const std::vector<Connection>& connections() const;
  const std::vector<ChunkSummary>& chunks() const;
  // Whether the index was rebuilt by walking the chunks, and why.
  const IndexRecovery& recovery() const;
  // One entry per topic, sorted by name; counts from the chunk-info records.
  std::vector<TopicInfo> topics() const;
  // Per topic with messages, by name: the earliest and latest record time,
  // from the index-data records after each chunk (a bag without a usable
  // index: the walk's entries). Unlike topics(), this reads the whole index
  // (12 bytes a message), but still no chunk data.
  std::map<std::string, TimeRange> topicTimeRanges() const;
  bool hasTopic(const std::string& topic) const;
  std::uint64_t messageCount() const;
  // Earliest and latest message time over all chunks; zero without messages.
  Time startTime() const;
  Time endTime() const;

  // Messages on the given topics (all topics when empty), in time order.
  // A topic that is not in the bag is an error that lists the bag's topics.
  MessageStream messages(const std::vector<std::string>& topics = {}) const;

 private:
  std::shared_ptr<const BagIndex> index_;
  BagReaderOptions options_;
};

}  // namespace balins::bag
