#include "tools/bag/bag_recovery.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>

#include "tools/bag/bag_error.h"
#include "tools/bag/connection_record.h"
#include "tools/bag/record_fields.h"

namespace balins::bag {
namespace {

std::uint32_t load32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// One record's framing inside a byte range [0, size): the header must be
// complete; data_length may pass the end (the caller decides what a cut
// record means). False when not even the header and data length are there.
struct Framing {
  std::uint64_t header_at = 0;
  std::uint32_t header_length = 0;
  std::uint64_t data_at = 0;
  std::uint32_t data_length = 0;
};

bool frame(const std::uint8_t* bytes, std::uint64_t size, std::uint64_t at, Framing* f) {
  if (size - at < 4) return false;
  f->header_length = load32(bytes + at);
  f->header_at = at + 4;
  if (f->header_length > size - f->header_at || size - f->header_at - f->header_length < 4) return false;
  f->data_length = load32(bytes + f->header_at + f->header_length);
  f->data_at = f->header_at + f->header_length + 4;
  return true;
}

class ChunkWalk {
 public:
  ChunkWalk(BagIndex& index, const std::string& reason) : index_(index) {
    index_.recovery = IndexRecovery{};
    index_.recovery.used = true;
    index_.recovery.reason = reason;
  }

  void run(std::uint64_t position) {
    const std::uint64_t size = index_.file.size();
    std::vector<std::uint8_t> head;
    while (position < size) {
      // The record's framing and header are read from the file (at most the
      // header's length, which must lie inside the file).
      const std::uint64_t remaining = size - position;
      std::uint8_t length_bytes[4];
      if (remaining < 4) return end(position, "the file ends inside a record's length");
      index_.file.read(position, length_bytes, 4, "record header length");
      const std::uint32_t header_length = load32(length_bytes);
      if (header_length > remaining - 4 || remaining - 4 - header_length < 4) {
        return end(position, "the file ends inside a record's header");
      }
      head.resize(header_length + 4);
      index_.file.read(position + 4, head.data(), head.size(), "record header");
      const std::uint32_t data_length = load32(head.data() + header_length);
      const std::uint64_t data_at = position + 8 + header_length;
      std::uint8_t op = 0;
      try {
        const RecordFields fields(head.data(), header_length, position + 4, position, where());
        op = fields.op();
        if (op == kOpChunk) {
          const bool open = data_length > size - data_at || (data_length == 0 && fields.u32("size") == 0);
          index_.recovery.readable_end = size;
          readChunk(position, fields, data_at, open ? size - data_at : data_length, open);
          if (open) return;  // the rest of the file was this chunk
        } else if (op == kOpConnection) {
          if (data_length > size - data_at) return end(position, "the file ends inside a connection record");
          std::vector<std::uint8_t> data(data_length);
          index_.file.read(data_at, data.data(), data.size(), "connection header");
          addConnection(connectionFromRecord(fields, data.data(), data.size(), data_at, position, where()));
        } else if (op != kOpIndexData && op != kOpChunkInfo) {
          return end(position, std::string("a ") + opName(op) + " record where a chunk was expected");
        }
      } catch (const BagError& e) {
        return end(position, std::string("unreadable record: ") + e.what());
      }
      if (data_length > size - data_at) return end(position, "the file ends inside a record's data");
      position = data_at + data_length;
    }
    index_.recovery.readable_end = position;
  }

 private:
  std::string where() const { return "file " + index_.file.path(); }

  void end(std::uint64_t position, const std::string& why) {
    index_.recovery.readable_end = position;
    index_.recovery.reason += "; readable data ends at byte " + std::to_string(position) + " (" + why + ")";
  }

  void addConnection(Connection c) {
    if (index_.connection_by_id.count(c.id)) return;  // rosbag writes each again in the index section
    index_.connection_by_id.emplace(c.id, static_cast<std::uint32_t>(index_.connections.size()));
    index_.connections.push_back(std::move(c));
  }

  void readChunk(std::uint64_t position, const RecordFields& fields, std::uint64_t data_at, std::uint64_t stored,
                 bool open) {
    ChunkSummary summary;
    ChunkEntry entry;
    summary.position = position;
    summary.compression = std::string(fields.string("compression"));
    entry.where = where() + ", chunk at byte " + std::to_string(position) + " (" + summary.compression + ")";
    entry.compression = parseCompression(summary.compression, entry.where);
    const std::uint32_t announced = fields.u32("size");
    stored = std::min<std::uint64_t>(stored, kMaxWalkedChunkBytes);
    std::vector<std::uint8_t> compressed(static_cast<std::size_t>(stored));
    index_.file.read(data_at, compressed.data(), compressed.size(), "chunk data");
    ByteBuffer bytes;
    const std::size_t limit = announced > 0 && !open ? announced : kMaxWalkedChunkBytes;
    const std::size_t decoded = decompressChunkPrefix(entry.compression, compressed.data(), compressed.size(), bytes, limit);
    const std::uint32_t chunk = static_cast<std::uint32_t>(index_.chunks.size());
    const std::uint64_t complete = walkRecords(bytes.data.get(), decoded, chunk, entry);
    if (entry.walked_entries.empty()) return;
    // An uncompressed chunk is read straight from the file: only its complete records.
    summary.stored_size = static_cast<std::uint32_t>(entry.compression == ChunkCompression::kNone ? complete : stored);
    summary.uncompressed_size = static_cast<std::uint32_t>(complete);
    entry.data_position = data_at;
    entry.walked = true;
    // A frame cut only in its end mark or checksum decodes whole, yet fails
    // the whole-frame decoder: open chunks are always read as prefixes.
    entry.cut = entry.compression != ChunkCompression::kNone && (open || complete != announced);
    summarize(entry, summary);
    if (open) {
      index_.recovery.reason += "; the chunk at byte " + std::to_string(position) + " is cut: its messages are read"
                                " up to its last complete record (" + std::to_string(complete) + " uncompressed bytes)";
      index_.recovery.readable_end = entry.compression == ChunkCompression::kNone ? data_at + complete : data_at + stored;
    }
    index_.summaries.push_back(summary);
    index_.chunks.push_back(std::move(entry));
  }

  // The connection and message records in a chunk's uncompressed bytes, up
  // to the first incomplete or malformed one; returns where that one starts.
  std::uint64_t walkRecords(const std::uint8_t* bytes, std::uint64_t size, std::uint32_t chunk, ChunkEntry& entry) {
    std::uint64_t at = 0;
    Framing f;
    const std::string where = entry.where + ", uncompressed";
    while (frame(bytes, size, at, &f) && f.data_length <= size - f.data_at) {
      try {
        const RecordFields fields(bytes + f.header_at, f.header_length, f.header_at, at, where);
        if (fields.op() == kOpConnection) {
          addConnection(connectionFromRecord(fields, bytes + f.data_at, f.data_length, f.data_at, at, entry.where));
        } else if (fields.op() == kOpMessageData) {
          const auto it = index_.connection_by_id.find(fields.u32("conn"));
          if (it == index_.connection_by_id.end()) break;  // its connection record was lost
          entry.walked_entries.push_back({fields.time("time").toNsec(), chunk, static_cast<std::uint32_t>(at), it->second});
        } else {
          break;
        }
      } catch (const BagError&) {
        break;
      }
      at = f.data_at + f.data_length;
    }
    return at;
  }

  static void summarize(ChunkEntry& entry, ChunkSummary& summary) {
    std::map<std::uint32_t, std::uint32_t> counts;
    std::uint64_t first = UINT64_MAX, last = 0;
    for (const IndexEntry& e : entry.walked_entries) {
      ++counts[e.connection];
      first = std::min(first, e.time_ns);
      last = std::max(last, e.time_ns);
    }
    entry.counts.assign(counts.begin(), counts.end());
    summary.message_count = entry.walked_entries.size();
    summary.start_time = Time{static_cast<std::uint32_t>(first / 1000000000ull), static_cast<std::uint32_t>(first % 1000000000ull)};
    summary.end_time = Time{static_cast<std::uint32_t>(last / 1000000000ull), static_cast<std::uint32_t>(last % 1000000000ull)};
  }

  BagIndex& index_;
};

}  // namespace

void walkChunks(BagIndex& index, std::uint64_t first_record, const std::string& reason) {
  index.connections.clear();
  index.summaries.clear();
  index.chunks.clear();
  index.connection_by_id.clear();
  ChunkWalk(index, reason).run(first_record);
  if (index.chunks.empty()) {
    throw BagError("no usable index (" + index.recovery.reason + "), and walking the chunks from byte " +
                   std::to_string(first_record) + " found no readable message");
  }
}

std::string IndexRecovery::summary(std::uint64_t file_size) const {
  if (!used) return "index read from the bag's index section";
  return "no usable index (" + reason + "); messages found by walking the chunks, readable data up to byte " +
         std::to_string(readable_end) + " of " + std::to_string(file_size);
}

}  // namespace balins::bag
