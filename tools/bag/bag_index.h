// The opened bag as the reader and its message streams share it: the file,
// the connections and, per chunk, where it lies and what it holds. Filled
// from the bag's index section (bag_reader.cpp) or, for a bag without a
// usable index, by walking its chunks (bag_recovery.h). Internal to
// tools/bag.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tools/bag/bag_file.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/chunk_decompress.h"

namespace balins::bag {

// One message of a chunk: where its record starts in the chunk's
// uncompressed bytes.
struct IndexEntry {
  std::uint64_t time_ns;
  std::uint32_t chunk;
  std::uint32_t offset;  // in the chunk's uncompressed bytes
  std::uint32_t connection;
};

struct ChunkEntry {
  ChunkCompression compression = ChunkCompression::kNone;
  std::uint64_t data_position = 0;
  std::uint64_t index_position = 0;  // first index-data record after the chunk
  std::vector<std::pair<std::uint32_t, std::uint32_t>> counts;  // (connection index, messages)
  std::string where;                                            // "file x, chunk at byte N (lz4)"
  // A walked chunk (no index): its messages found by the walk, in file
  // order, instead of the index-data records.
  bool walked = false;
  std::vector<IndexEntry> walked_entries;
  // Compressed data that ends before its stream does (a cut recording): the
  // first summary.uncompressed_size bytes are decoded from what is there.
  bool cut = false;
};

struct BagIndex {
  explicit BagIndex(const std::string& path) : file(path) {}
  BagFile file;
  std::vector<Connection> connections;
  std::vector<ChunkSummary> summaries;
  std::vector<ChunkEntry> chunks;  // parallel to summaries
  std::unordered_map<std::uint32_t, std::uint32_t> connection_by_id;
  IndexRecovery recovery;
};

}  // namespace balins::bag
