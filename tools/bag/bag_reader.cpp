#include "tools/bag/bag_reader.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <unordered_map>
#include <utility>

#include "tools/bag/bag_file.h"
#include "tools/bag/bag_index.h"
#include "tools/bag/bag_recovery.h"
#include "tools/bag/byte_reader.h"
#include "tools/bag/chunk_decompress.h"
#include "tools/bag/connection_record.h"
#include "tools/bag/record_fields.h"

namespace balins::bag {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;  // 13
constexpr std::uint32_t kIndexVersion = 1;              // "ver" of index-data and chunk-info records
constexpr std::size_t kIndexEntrySize = 12;             // time (8) + offset (4)
constexpr std::size_t kChunkInfoEntrySize = 8;          // conn (4) + count (4)

std::uint32_t load32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

namespace {

std::string fileWhere(const BagFile& f) { return "file " + f.path(); }

void readMagic(const BagFile& file) {
  char magic[kMagicSize];
  if (file.size() < kMagicSize) {
    throw BagError(fileWhere(file) + ", byte offset 0: not a ROS bag: " + std::to_string(file.size()) +
                   " bytes, shorter than the version line");
  }
  file.read(0, magic, kMagicSize, "version line");
  if (std::memcmp(magic, kMagic, kMagicSize) != 0) {
    if (std::memcmp(magic, "#ROS", 4) == 0) {
      char text[32];
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(sizeof text, file.size()));
      file.read(0, text, n, "version line");
      const char* nl = static_cast<const char*>(std::memchr(text, '\n', n));
      const std::string line(text, nl ? static_cast<std::size_t>(nl - text) : n);
      throw BagError(fileWhere(file) + ", byte offset 0: version line '" + line +
                     "': balins reads bag format 2.0 only (rosbag fix converts older bags)");
    }
    throw BagError(fileWhere(file) + ", byte offset 0: not a ROS bag (no '#ROSBAG V2.0' version line)");
  }
}

Connection readConnection(const BagIndex& index, std::uint64_t position, std::uint64_t& next) {
  std::vector<std::uint8_t> header;
  const RecordSpan span = readRecord(index.file, position, header, "connection record");
  const RecordFields fields(header.data(), header.size(), span.header_position, position, fileWhere(index.file));
  fields.expectOp(kOpConnection, "in the index section");
  std::vector<std::uint8_t> data(span.data_length);
  index.file.read(span.data_position, data.data(), data.size(), "connection header");
  next = span.end();
  return connectionFromRecord(fields, data.data(), data.size(), span.data_position, position, fileWhere(index.file));
}

void readChunkInfo(BagIndex& index, std::uint64_t position, std::uint64_t& next) {
  std::vector<std::uint8_t> header;
  const RecordSpan span = readRecord(index.file, position, header, "chunk info record");
  const RecordFields fields(header.data(), header.size(), span.header_position, position, fileWhere(index.file));
  fields.expectOp(kOpChunkInfo, "after the connection records");
  if (fields.u32("ver") != kIndexVersion) {
    fields.fail("chunk info version " + std::to_string(fields.u32("ver")) + ", balins reads version 1");
  }
  ChunkSummary summary;
  summary.position = fields.u64("chunk_pos");
  summary.start_time = fields.time("start_time");
  summary.end_time = fields.time("end_time");
  const std::uint32_t n = fields.u32("count");
  if (static_cast<std::uint64_t>(n) * kChunkInfoEntrySize != span.data_length) {
    fields.fail("chunk info lists " + std::to_string(n) + " connections (" + std::to_string(n * kChunkInfoEntrySize) +
                " bytes) but its data holds " + std::to_string(span.data_length) + " bytes");
  }
  std::vector<std::uint8_t> data(span.data_length);
  index.file.read(span.data_position, data.data(), data.size(), "chunk info data");
  ChunkEntry entry;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t id = load32(&data[i * kChunkInfoEntrySize]);
    const std::uint32_t count = load32(&data[i * kChunkInfoEntrySize + 4]);
    const auto it = index.connection_by_id.find(id);
    if (it == index.connection_by_id.end()) {
      fields.fail("chunk info refers to connection " + std::to_string(id) + ", which has no connection record");
    }
    entry.counts.emplace_back(it->second, count);
    summary.message_count += count;
  }
  next = span.end();
  index.summaries.push_back(summary);
  index.chunks.push_back(std::move(entry));
}

// Reads the chunk record's header (not its data) at summary.position.
void readChunkHeader(const BagIndex& index, ChunkSummary& summary, ChunkEntry& entry) {
  const std::string where = fileWhere(index.file);
  if (summary.position < kMagicSize || summary.position >= index.file.size()) {
    throw BagError(where + ": chunk info points to byte " + std::to_string(summary.position) +
                   ", outside the file (" + std::to_string(index.file.size()) + " bytes)");
  }
  std::vector<std::uint8_t> header;
  const RecordSpan span = readRecord(index.file, summary.position, header, "chunk record");
  const RecordFields fields(header.data(), header.size(), span.header_position, summary.position, where);
  fields.expectOp(kOpChunk, "where the chunk info points");
  summary.compression = std::string(fields.string("compression"));
  entry.where = where + ", chunk at byte " + std::to_string(summary.position) + " (" + summary.compression + ")";
  entry.compression = parseCompression(summary.compression, entry.where);
  summary.uncompressed_size = fields.u32("size");
  summary.stored_size = span.data_length;
  if (entry.compression == ChunkCompression::kNone && summary.uncompressed_size != span.data_length) {
    fields.fail("uncompressed chunk of " + std::to_string(span.data_length) + " bytes has size field " +
                std::to_string(summary.uncompressed_size));
  }
  entry.data_position = span.data_position;
  entry.index_position = span.end();
}

// The bag's own index: connection and chunk-info records at index_pos, then
// each chunk's record header.
void readIndexSection(BagIndex& index, const RecordFields& bag_header, std::uint64_t header_end) {
  const BagFile& file = index.file;
  const std::uint64_t index_pos = bag_header.u64("index_pos");
  const std::uint32_t conn_count = bag_header.u32("conn_count");
  const std::uint32_t chunk_count = bag_header.u32("chunk_count");
  if (index_pos == 0) bag_header.fail("index_pos is 0: the bag was not closed (recording interrupted?) and has no index");
  if (index_pos < header_end || index_pos > file.size()) {
    bag_header.fail("index_pos " + std::to_string(index_pos) + " lies outside the file's " +
                    std::to_string(file.size()) + " bytes");
  }
  std::uint64_t position = index_pos;
  for (std::uint32_t i = 0; i < conn_count; ++i) {
    const std::uint64_t record = position;
    Connection c = readConnection(index, position, position);
    if (!index.connection_by_id.emplace(c.id, static_cast<std::uint32_t>(index.connections.size())).second) {
      throw BagError(fileWhere(file) + ", connection record at byte offset " + std::to_string(record) +
                     ": connection id " + std::to_string(c.id) + " appears twice in the index");
    }
    index.connections.push_back(std::move(c));
  }
  for (std::uint32_t i = 0; i < chunk_count; ++i) readChunkInfo(index, position, position);
  for (std::size_t i = 0; i < index.chunks.size(); ++i) readChunkHeader(index, index.summaries[i], index.chunks[i]);
}

// The index section when it is usable, otherwise the chunks walked
// (bag_recovery.h); the version line and the bag header must be readable.
std::shared_ptr<BagIndex> openIndex(const std::string& path) {
  auto index = std::make_shared<BagIndex>(path);
  const BagFile& file = index->file;
  readMagic(file);

  std::vector<std::uint8_t> header;
  const RecordSpan span = readRecord(file, kMagicSize, header, "bag header record");
  const RecordFields fields(header.data(), header.size(), span.header_position, kMagicSize, fileWhere(file));
  fields.expectOp(kOpBagHeader, "after the version line");
  try {
    readIndexSection(*index, fields, span.end());
  } catch (const BagError& e) {
    walkChunks(*index, span.end(), e.what());
  }
  return index;
}

// ---- message stream -------------------------------------------------------

// Decompressed chunks, least recently used evicted. Buffers are reused and
// never zero-filled.
class ChunkCache {
 public:
  ChunkCache(const BagIndex& index, const BagReaderOptions& options)
      : index_(index), slots_(std::max<std::size_t>(options.chunk_cache_size, 1)),
        verify_checksums_(options.verify_lz4_checksum) {}

  // Uncompressed bytes of chunk i (size: summaries[i].uncompressed_size).
  const std::uint8_t* get(std::uint32_t chunk) {
    ++clock_;
    Slot* victim = &slots_[0];
    for (Slot& s : slots_) {
      if (s.chunk == chunk) {
        s.last_use = clock_;
        return s.buffer.data.get();
      }
      if (s.last_use < victim->last_use) victim = &s;
    }
    load(chunk, *victim);
    victim->chunk = chunk;
    victim->last_use = clock_;
    return victim->buffer.data.get();
  }

 private:
  struct Slot {
    std::uint32_t chunk = UINT32_MAX;
    std::uint64_t last_use = 0;
    ByteBuffer buffer;
  };

  void load(std::uint32_t chunk, Slot& slot) {
    slot.chunk = UINT32_MAX;  // invalid until fully loaded (a throw leaves it empty)
    const ChunkSummary& summary = index_.summaries[chunk];
    const ChunkEntry& entry = index_.chunks[chunk];
    if (entry.compression == ChunkCompression::kNone) {
      // stored_size == uncompressed_size (checked at open), inside the file.
      slot.buffer.reserve(summary.stored_size);
      index_.file.read(entry.data_position, slot.buffer.data.get(), summary.stored_size, "chunk data");
      return;
    }
    scratch_.reserve(summary.stored_size);
    index_.file.read(entry.data_position, scratch_.data.get(), summary.stored_size, "chunk data");
    if (entry.cut) {
      // The walk decoded this prefix from the same bytes.
      const std::size_t n = decompressChunkPrefix(entry.compression, scratch_.data.get(), summary.stored_size,
                                                  slot.buffer, summary.uncompressed_size);
      if (n < summary.uncompressed_size) {
        throw BagError(entry.where + ": the cut chunk now decodes to " + std::to_string(n) + " bytes, " +
                       std::to_string(summary.uncompressed_size) + " when the bag was opened (file changed?)");
      }
      return;
    }
    decompressChunk(entry.compression, scratch_.data.get(), summary.stored_size, slot.buffer,
                    summary.uncompressed_size, entry.where, verify_checksums_);
  }

  const BagIndex& index_;
  std::vector<Slot> slots_;
  std::uint64_t clock_ = 0;
  ByteBuffer scratch_;
  bool verify_checksums_;
};

// Appends the index entries of the selected connections of one chunk.
void readChunkIndex(const BagIndex& index, std::uint32_t chunk, const std::vector<char>& selected,
                    std::vector<IndexEntry>& out) {
  const ChunkEntry& entry = index.chunks[chunk];
  if (entry.walked) {
    for (const IndexEntry& e : entry.walked_entries) {
      if (selected[e.connection]) out.push_back(e);
    }
    return;
  }
  const ChunkSummary& summary = index.summaries[chunk];
  std::uint64_t position = entry.index_position;
  std::vector<std::uint8_t> header;
  std::vector<std::uint8_t> data;
  // One index-data record per connection in the chunk follows the chunk.
  for (std::size_t k = 0; k < entry.counts.size(); ++k) {
    const RecordSpan span = readRecord(index.file, position, header, "index data record");
    const RecordFields fields(header.data(), header.size(), span.header_position, position, entry.where);
    fields.expectOp(kOpIndexData, "after the chunk");
    if (fields.u32("ver") != kIndexVersion) {
      fields.fail("index data version " + std::to_string(fields.u32("ver")) + ", balins reads version 1");
    }
    const std::uint32_t id = fields.u32("conn");
    const std::uint32_t count = fields.u32("count");
    if (static_cast<std::uint64_t>(count) * kIndexEntrySize != span.data_length) {
      fields.fail("index data lists " + std::to_string(count) + " messages but holds " +
                  std::to_string(span.data_length) + " bytes (12 per message)");
    }
    const auto it = index.connection_by_id.find(id);
    if (it == index.connection_by_id.end()) {
      fields.fail("index data for connection " + std::to_string(id) + ", which has no connection record");
    }
    const std::uint32_t connection = it->second;
    position = span.end();
    if (!selected[connection]) continue;
    const auto listed = std::find_if(entry.counts.begin(), entry.counts.end(),
                                     [&](const auto& c) { return c.first == connection; });
    if (listed == entry.counts.end() || listed->second != count) {
      fields.fail("index data lists " + std::to_string(count) + " messages of connection " + std::to_string(id) +
                  ", the chunk info " + (listed == entry.counts.end() ? std::string("none") : std::to_string(listed->second)));
    }
    data.resize(span.data_length);
    index.file.read(span.data_position, data.data(), data.size(), "index data");
    for (std::uint32_t m = 0; m < count; ++m) {
      const std::uint8_t* e = &data[m * kIndexEntrySize];
      Time t{load32(e), load32(e + 4)};
      const std::uint32_t offset = load32(e + 8);
      if (offset >= summary.uncompressed_size) {
        fields.fail("index entry " + std::to_string(m) + " points to offset " + std::to_string(offset) +
                    ", past the chunk's " + std::to_string(summary.uncompressed_size) + " uncompressed bytes");
      }
      out.push_back({t.toNsec(), chunk, offset, connection});
    }
  }
}

}  // namespace

// ---- MessageStream ----------------------------------------------------------

struct MessageStream::State {
  State(std::shared_ptr<const BagIndex> i, const BagReaderOptions& options)
      : index(std::move(i)), cache(*index, options) {}
  std::shared_ptr<const BagIndex> index;
  ChunkCache cache;
  std::vector<IndexEntry> entries;
  std::size_t next = 0;
};

MessageStream::MessageStream(std::unique_ptr<State> state) : state_(std::move(state)) {}
MessageStream::MessageStream(MessageStream&&) noexcept = default;
MessageStream& MessageStream::operator=(MessageStream&&) noexcept = default;
MessageStream::~MessageStream() = default;

std::size_t MessageStream::size() const { return state_->entries.size(); }
std::size_t MessageStream::position() const { return state_->next; }

namespace {

[[noreturn]] void messageFail(const ChunkEntry& chunk, std::uint64_t offset, const std::string& message) {
  throw BagError(chunk.where + ", uncompressed byte offset " + std::to_string(offset) + ": message data record: " +
                 message);
}

}  // namespace

bool MessageStream::next(BagMessage& out) {
  State& s = *state_;
  if (s.next >= s.entries.size()) return false;
  const IndexEntry& e = s.entries[s.next];
  const BagIndex& index = *s.index;
  const ChunkEntry& chunk = index.chunks[e.chunk];
  const std::uint64_t size = index.summaries[e.chunk].uncompressed_size;
  const std::uint8_t* base = s.cache.get(e.chunk);

  // Framing of the record at e.offset, every length checked against the
  // chunk's remaining bytes. No allocation on this path.
  std::uint64_t p = e.offset;
  if (size - p < 4) messageFail(chunk, p, "truncated header length");
  const std::uint32_t header_len = load32(base + p);
  p += 4;
  if (header_len > size - p) {
    messageFail(chunk, e.offset, "header length " + std::to_string(header_len) + " passes the chunk end");
  }
  const std::uint8_t* h = base + p;
  const std::uint8_t* h_end = h + header_len;
  int op = -1;
  std::uint32_t conn = 0;
  bool has_conn = false;
  Time time;
  bool has_time = false;
  while (h < h_end) {
    if (h_end - h < 4) messageFail(chunk, e.offset, "truncated header field length");
    const std::uint32_t len = load32(h);
    h += 4;
    if (len > static_cast<std::uint64_t>(h_end - h)) messageFail(chunk, e.offset, "header field passes the header end");
    const auto* eq = static_cast<const std::uint8_t*>(std::memchr(h, '=', len));
    if (!eq) messageFail(chunk, e.offset, "header field without '='");
    const std::string_view name(reinterpret_cast<const char*>(h), static_cast<std::size_t>(eq - h));
    const std::uint8_t* value = eq + 1;
    const std::size_t value_len = len - name.size() - 1;
    if (name == "op" && value_len == 1) {
      op = value[0];
    } else if (name == "conn" && value_len == 4) {
      conn = load32(value);
      has_conn = true;
    } else if (name == "time" && value_len == 8) {
      time = Time{load32(value), load32(value + 4)};
      has_time = true;
    }
    h += len;
  }
  if (op != kOpMessageData) {
    messageFail(chunk, e.offset, "the index points to a record with op " + std::to_string(op) + ", not 2");
  }
  const Connection& connection = index.connections[e.connection];
  if (!has_conn || conn != connection.id) {
    messageFail(chunk, e.offset, "the index says connection " + std::to_string(connection.id) + ", the record " +
                                     (has_conn ? std::to_string(conn) : std::string("has no 4-byte conn field")));
  }
  if (!has_time || time.toNsec() != e.time_ns) {
    messageFail(chunk, e.offset, "record time differs from the index time " + std::to_string(e.time_ns) + " ns");
  }
  p += header_len;
  if (size - p < 4) messageFail(chunk, e.offset, "truncated data length");
  const std::uint32_t data_len = load32(base + p);
  p += 4;
  if (data_len > size - p) {
    messageFail(chunk, e.offset, "data length " + std::to_string(data_len) + " passes the chunk end (" +
                                     std::to_string(size - p) + " bytes remain)");
  }
  out.connection = &connection;
  out.time = time;
  out.data = base + p;
  out.size = data_len;
  ++s.next;
  return true;
}

// ---- BagReader --------------------------------------------------------------

BagReader::BagReader(const std::string& path, BagReaderOptions options)
    : index_(openIndex(path)), options_(options) {}
BagReader::~BagReader() = default;
BagReader::BagReader(BagReader&&) noexcept = default;
BagReader& BagReader::operator=(BagReader&&) noexcept = default;

const std::string& BagReader::path() const { return index_->file.path(); }
std::uint64_t BagReader::fileSize() const { return index_->file.size(); }
const std::vector<Connection>& BagReader::connections() const { return index_->connections; }
const std::vector<ChunkSummary>& BagReader::chunks() const { return index_->summaries; }
const IndexRecovery& BagReader::recovery() const { return index_->recovery; }

std::vector<TopicInfo> BagReader::topics() const {
  std::map<std::string, TopicInfo> by_topic;
  for (const Connection& c : index_->connections) {
    TopicInfo& t = by_topic[c.topic];
    if (t.connection_count++ == 0) {
      t.topic = c.topic;
      t.type = c.type;
      t.md5sum = c.md5sum;
    }
  }
  for (const ChunkEntry& chunk : index_->chunks) {
    for (const auto& [connection, count] : chunk.counts) by_topic[index_->connections[connection].topic].message_count += count;
  }
  std::vector<TopicInfo> out;
  for (auto& [name, info] : by_topic) out.push_back(std::move(info));
  return out;
}

std::map<std::string, TimeRange> BagReader::topicTimeRanges() const {
  const BagIndex& index = *index_;
  const std::vector<char> all(index.connections.size(), 1);
  std::map<std::string, TimeRange> out;
  std::vector<IndexEntry> entries;
  for (std::uint32_t chunk = 0; chunk < index.chunks.size(); ++chunk) {
    entries.clear();
    readChunkIndex(index, chunk, all, entries);
    for (const IndexEntry& e : entries) {
      const Time t{static_cast<std::uint32_t>(e.time_ns / 1000000000ull),
                   static_cast<std::uint32_t>(e.time_ns % 1000000000ull)};
      const auto [it, inserted] = out.try_emplace(index.connections[e.connection].topic, TimeRange{t, t});
      if (inserted) continue;
      if (t < it->second.start) it->second.start = t;
      if (it->second.end < t) it->second.end = t;
    }
  }
  return out;
}

bool BagReader::hasTopic(const std::string& topic) const {
  return std::any_of(index_->connections.begin(), index_->connections.end(),
                     [&](const Connection& c) { return c.topic == topic; });
}

std::uint64_t BagReader::messageCount() const {
  std::uint64_t n = 0;
  for (const ChunkSummary& s : index_->summaries) n += s.message_count;
  return n;
}

Time BagReader::startTime() const {
  Time t;
  bool any = false;
  for (const ChunkSummary& s : index_->summaries) {
    if (s.message_count == 0) continue;
    if (!any || s.start_time < t) t = s.start_time;
    any = true;
  }
  return t;
}

Time BagReader::endTime() const {
  Time t;
  for (const ChunkSummary& s : index_->summaries) {
    if (s.message_count > 0 && t < s.end_time) t = s.end_time;
  }
  return t;
}

MessageStream BagReader::messages(const std::vector<std::string>& topics) const {
  const BagIndex& index = *index_;
  std::vector<char> selected(index.connections.size(), topics.empty() ? 1 : 0);
  for (const std::string& topic : topics) {
    bool found = false;
    for (std::size_t i = 0; i < index.connections.size(); ++i) {
      if (index.connections[i].topic == topic) selected[i] = found = true;
    }
    if (!found) {
      std::string list;
      for (const TopicInfo& t : this->topics()) list += (list.empty() ? "" : ", ") + t.topic;
      throw BagError("file " + path() + ": no topic '" + topic + "' (topics: " + (list.empty() ? "none" : list) + ")");
    }
  }
  auto state = std::make_unique<MessageStream::State>(index_, options_);
  for (std::uint32_t chunk = 0; chunk < index.chunks.size(); ++chunk) {
    const auto& counts = index.chunks[chunk].counts;
    const bool wanted = std::any_of(counts.begin(), counts.end(),
                                    [&](const auto& c) { return selected[c.first] && c.second > 0; });
    if (wanted) readChunkIndex(index, chunk, selected, state->entries);
  }
  // Time order across chunks; ties keep file order (chunk, then offset).
  std::sort(state->entries.begin(), state->entries.end(), [](const IndexEntry& a, const IndexEntry& b) {
    if (a.time_ns != b.time_ns) return a.time_ns < b.time_ns;
    if (a.chunk != b.chunk) return a.chunk < b.chunk;
    return a.offset < b.offset;
  });
  return MessageStream(std::move(state));
}

}  // namespace balins::bag
