#include "tools/bag/bag_writer.h"

#include <cerrno>
#include <cstring>

#include "tools/bag/bag_error.h"
#include "tools/bag/chunk_compress.h"
#include "tools/bag/record_fields.h"

namespace balins::bag {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
// rosbag pads the bag-header record to 4096 bytes so that it can be
// rewritten in place at close, whatever the digits of its fields.
constexpr std::size_t kBagHeaderRecordSize = 4096;
constexpr std::uint32_t kIndexVersion = 1;

// <uint32 header_len><header><uint32 data_len><data>
void appendRecord(ByteWriter& out, const ByteWriter& header, const void* data, std::size_t n) {
  out.u32(static_cast<std::uint32_t>(header.size()));
  out.raw(header.bytes().data(), header.size());
  out.u32(static_cast<std::uint32_t>(n));
  out.raw(data, n);
}

bool before(Time a, Time b) { return a.toNsec() < b.toNsec(); }

}  // namespace

BagWriter::BagWriter(const std::string& path, BagWriterOptions options) : path_(path), options_(options) {
  if (options_.chunk_size == 0) throw BagError("file " + path + ": BagWriterOptions::chunk_size must be > 0");
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) fail(std::string("cannot create it (") + std::strerror(errno) + ")");
  put(kMagic, kMagicSize);
  writeBagHeader(0);  // index_pos 0 until close(): an unclosed bag reads as a cut recording
}

BagWriter::~BagWriter() {
  if (file_) std::fclose(file_);
}

void BagWriter::fail(const std::string& what) const { throw BagError("file " + path_ + ": " + what); }

void BagWriter::put(const void* data, std::size_t n) {
  if (n > 0 && std::fwrite(data, 1, n, file_) != n) {
    fail("write failed at byte " + std::to_string(position_) + " (" + std::strerror(errno) + ")");
  }
  position_ += n;
}

void BagWriter::writeBagHeader(std::uint64_t index_pos) {
  ByteWriter header;
  header.fieldU8("op", kOpBagHeader);
  header.fieldU64("index_pos", index_pos);
  header.fieldU32("conn_count", static_cast<std::uint32_t>(connections_.size()));
  header.fieldU32("chunk_count", static_cast<std::uint32_t>(chunks_.size()));
  const std::vector<std::uint8_t> padding(kBagHeaderRecordSize - 8 - header.size(), ' ');
  ByteWriter record;
  appendRecord(record, header, padding.data(), padding.size());
  put(record.bytes().data(), record.size());
}

std::uint32_t BagWriter::addConnection(const std::string& topic, const MessageType& type, const std::string& callerid) {
  if (closed_) fail("addConnection after close()");
  if (topic.empty() || type.type.empty() || type.md5sum.size() != 32 || type.definition.empty()) {
    fail("connection on topic '" + topic + "': a topic, a type, a 32-digit md5sum and a definition are required");
  }
  connections_.push_back({topic, type, callerid, false});
  return static_cast<std::uint32_t>(connections_.size() - 1);
}

void BagWriter::connectionRecord(ByteWriter& out, std::uint32_t id) const {
  const ConnectionEntry& c = connections_[id];
  ByteWriter header, data;
  header.fieldU8("op", kOpConnection);
  header.fieldU32("conn", id);
  header.field("topic", c.topic);
  // The data is the publisher's connection header.
  data.field("topic", c.topic);
  data.field("type", c.type.type);
  data.field("md5sum", c.type.md5sum);
  data.field("message_definition", c.type.definition);
  if (!c.callerid.empty()) data.field("callerid", c.callerid);
  appendRecord(out, header, data.bytes().data(), data.size());
}

void BagWriter::write(std::uint32_t connection, Time time, const std::vector<std::uint8_t>& message) {
  if (closed_) fail("write after close()");
  if (connection >= connections_.size()) fail("write on connection " + std::to_string(connection) + ", never added");
  if (time.nsec >= 1000000000u) fail("message time with nsec " + std::to_string(time.nsec) + " >= 1e9");
  ConnectionEntry& c = connections_[connection];
  if (!c.written) {  // as rosbag: a connection's record precedes its first message, in that chunk
    connectionRecord(chunk_, connection);
    c.written = true;
  }
  if (chunk_index_.empty() || before(time, current_.start)) current_.start = time;
  if (chunk_index_.empty() || before(current_.end, time)) current_.end = time;
  chunk_index_[connection].push_back({time, static_cast<std::uint32_t>(chunk_.size())});
  ++current_.counts[connection];
  ByteWriter header;
  header.fieldU8("op", kOpMessageData);
  header.fieldU32("conn", connection);
  header.fieldTime("time", time);
  appendRecord(chunk_, header, message.data(), message.size());
  ++message_count_;
  if (chunk_.size() >= options_.chunk_size) flushChunk();
}

void BagWriter::flushChunk() {
  if (chunk_.size() == 0) return;
  if (chunk_.size() > 0xffffffffu) fail("a chunk of more than 4 GiB");
  current_.position = position_;
  const std::string where = "chunk at byte " + std::to_string(position_);
  const std::vector<std::uint8_t> stored =
      compressChunk(options_.compression, chunk_.bytes().data(), chunk_.size(), "file " + path_ + ", " + where);
  ByteWriter out;
  ByteWriter header;
  header.fieldU8("op", kOpChunk);
  header.field("compression", compressionName(options_.compression));
  header.fieldU32("size", static_cast<std::uint32_t>(chunk_.size()));
  appendRecord(out, header, stored.data(), stored.size());
  // One index-data record per connection of the chunk: time and offset of
  // each message record in the uncompressed chunk.
  for (const auto& [connection, entries] : chunk_index_) {
    ByteWriter index_header, index_data;
    index_header.fieldU8("op", kOpIndexData);
    index_header.fieldU32("ver", kIndexVersion);
    index_header.fieldU32("conn", connection);
    index_header.fieldU32("count", static_cast<std::uint32_t>(entries.size()));
    for (const IndexEntry& e : entries) {
      index_data.time(e.time);
      index_data.u32(e.offset);
    }
    appendRecord(out, index_header, index_data.bytes().data(), index_data.size());
  }
  put(out.bytes().data(), out.size());
  chunks_.push_back(current_);
  current_ = ChunkInfo{};
  chunk_index_.clear();
  chunk_.clear();
}

void BagWriter::close() {
  if (closed_) return;
  flushChunk();
  const std::uint64_t index_pos = position_;
  ByteWriter out;
  for (std::uint32_t id = 0; id < connections_.size(); ++id) connectionRecord(out, id);
  for (const ChunkInfo& c : chunks_) {
    ByteWriter header, data;
    header.fieldU8("op", kOpChunkInfo);
    header.fieldU32("ver", kIndexVersion);
    header.fieldU64("chunk_pos", c.position);
    header.fieldTime("start_time", c.start);
    header.fieldTime("end_time", c.end);
    header.fieldU32("count", static_cast<std::uint32_t>(c.counts.size()));
    for (const auto& [connection, count] : c.counts) {
      data.u32(connection);
      data.u32(count);
    }
    appendRecord(out, header, data.bytes().data(), data.size());
  }
  put(out.bytes().data(), out.size());
  // The final bag header, in place of the provisional one.
  if (std::fseek(file_, static_cast<long>(kMagicSize), SEEK_SET) != 0) fail("cannot seek to the bag header");
  const std::uint64_t end = position_;
  position_ = kMagicSize;
  writeBagHeader(index_pos);
  position_ = end;
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    fail(std::string("closing failed (") + std::strerror(errno) + ")");
  }
  file_ = nullptr;
  closed_ = true;
}

}  // namespace balins::bag
