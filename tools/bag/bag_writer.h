// ROS1 bag (format 2.0) writer, written for balins from the format
// specification, producing what rosbag writes and reads back: the version
// line, a bag-header record padded to 4096 bytes (rewritten at close with
// the index position), chunk records (uncompressed, bz2 or lz4) each holding
// the connection record of every connection first used in it and the
// message-data records, one index-data record per connection after each
// chunk, and at the end the index section: every connection record and one
// chunk-info record per chunk.
//
//   balins::bag::BagWriter bag("out.bag.tmp", {balins::bag::ChunkCompression::kLz4});
//   const auto imu = bag.addConnection("/imu/data", balins::bag::imuMessageType());
//   bag.write(imu, stamp, bytes);   // serialized message (message_writers.h)
//   bag.close();                    // index section; without close() the bag has no index
//
// Messages may be written in any time order (the index orders them), but
// chunks hold a contiguous stretch of the recording when they come in time
// order, as a recorder writes them.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "tools/bag/bag_types.h"
#include "tools/bag/byte_writer.h"
#include "tools/bag/chunk_decompress.h"

namespace balins::bag {

// A ROS message type as a connection record carries it.
struct MessageType {
  std::string type;        // "sensor_msgs/Imu"
  std::string md5sum;      // 32 hex digits
  std::string definition;  // full text, nested types after "=====" separator lines
};

struct BagWriterOptions {
  ChunkCompression compression = ChunkCompression::kNone;
  // Uncompressed bytes after which a chunk is closed (rosbag's default
  // 768 KiB); a message larger than this is a chunk of its own.
  std::size_t chunk_size = 768 * 1024;
};

class BagWriter {
 public:
  // Creates (truncates) the file; throws BagError when it cannot.
  explicit BagWriter(const std::string& path, BagWriterOptions options = {});
  ~BagWriter();  // closes the file; without close() it has no index section
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // A new connection (publisher) on `topic`; returns its id for write().
  std::uint32_t addConnection(const std::string& topic, const MessageType& type, const std::string& callerid = "");
  // One message: its serialized bytes, recorded at `time` (the receive time
  // that orders a bag; stamps are inside the message).
  void write(std::uint32_t connection, Time time, const std::vector<std::uint8_t>& message);
  // Writes the last chunk, the index section and the final bag header.
  // Throws BagError on a write error.
  void close();

  const std::string& path() const { return path_; }
  std::uint64_t messageCount() const { return message_count_; }

 private:
  struct ConnectionEntry {
    std::string topic;
    MessageType type;
    std::string callerid;
    bool written = false;  // its record is in a chunk already
  };
  struct IndexEntry {
    Time time;
    std::uint32_t offset;
  };
  struct ChunkInfo {
    std::uint64_t position = 0;
    Time start, end;
    std::map<std::uint32_t, std::uint32_t> counts;  // connection -> messages
  };

  void connectionRecord(ByteWriter& out, std::uint32_t id) const;
  void flushChunk();
  void writeBagHeader(std::uint64_t index_pos);
  void put(const void* data, std::size_t n);
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  BagWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  bool closed_ = false;
  std::vector<ConnectionEntry> connections_;
  ByteWriter chunk_;
  ChunkInfo current_;
  std::map<std::uint32_t, std::vector<IndexEntry>> chunk_index_;  // of the open chunk
  std::vector<ChunkInfo> chunks_;
  std::uint64_t message_count_ = 0;
};

}  // namespace balins::bag
