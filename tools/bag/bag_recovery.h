// Reading a bag without a usable index (a recording cut by a dead battery or
// a killed recorder: index_pos 0, or an index section cut or corrupt), as
// `rosbag reindex` does: the records are walked from the bag header on.
//
// Top level: chunk records are read (their connection and message records
// inside), connection records outside chunks are taken, index-data and
// chunk-info records skipped. The walk ends at the first record that is
// incomplete or malformed; that byte is IndexRecovery::readable_end. A chunk
// whose data passes the end of the file, or that rosbag left open (data
// length and size 0: the recorder rewrites them when it closes the chunk),
// holds the rest of the file; its messages are used up to the last complete
// record (of the part that decodes: bz2's whole blocks; lz4's whole blocks
// and the sequences present of the cut one, chunk_decompress.h).
// Internal to tools/bag.
#pragma once

#include <cstdint>
#include <string>

#include "tools/bag/bag_index.h"

namespace balins::bag {

// An open chunk is decoded up to this many bytes (rosbag closes chunks at
// 768 KiB by default; this bounds what a corrupt chunk can make us read).
constexpr std::size_t kMaxWalkedChunkBytes = std::size_t{256} << 20;

// Fills index (connections, chunks, recovery) by walking the records that
// start at first_record (the end of the bag header record). `reason`: why
// the index section was not used. Throws BagError naming the file and the
// byte when no message can be read.
void walkChunks(BagIndex& index, std::uint64_t first_record, const std::string& reason);

}  // namespace balins::bag
