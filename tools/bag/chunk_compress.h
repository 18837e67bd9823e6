// Compression of bag chunks as the bag writer stores them: bz2 (libbz2) and
// lz4 in the LZ4 frame format that rosbag's roslz4 writes and reads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/bag/chunk_decompress.h"

namespace balins::bag {

// The compressed bytes of src[0, size); kNone returns a copy. Throws
// BagError naming `where` when the library fails.
std::vector<std::uint8_t> compressChunk(ChunkCompression compression, const std::uint8_t* src, std::size_t size,
                                        const std::string& where);

}  // namespace balins::bag
