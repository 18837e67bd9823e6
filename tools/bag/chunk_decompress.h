// Decompression of bag chunks: bz2 (libbz2) and lz4 in the LZ4 frame format
// (liblz4's lz4frame.h), which is what rosbag's roslz4 writes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace balins::bag {

enum class ChunkCompression { kNone, kBz2, kLz4 };

// Parses the chunk header's `compression` value; throws BagError (naming
// `where`) for anything else.
ChunkCompression parseCompression(const std::string& name, const std::string& where);
const char* compressionName(ChunkCompression c);

// A reusable byte buffer that is never zero-filled.
struct ByteBuffer {
  std::unique_ptr<std::uint8_t[]> data;
  std::size_t capacity = 0;
  // Grows to at least n bytes, keeping the first `keep` bytes.
  void reserve(std::size_t n, std::size_t keep = 0);
};

// Decompresses src[0, src_size) into out, which then holds exactly
// `expected_size` bytes (the chunk header's `size`). The output grows with
// what the stream really produces, so a corrupt size field cannot make the
// reader allocate gigabytes. Throws BagError naming `where` when the stream
// is corrupt or does not produce exactly expected_size bytes.
// verify_checksums: check the lz4 frame's content/block checksums when it
// has them (rosbag's lz4 frames carry a content checksum); bz2 always
// checks its block CRCs.
void decompressChunk(ChunkCompression compression, const std::uint8_t* src, std::size_t src_size, ByteBuffer& out,
                     std::size_t expected_size, const std::string& where, bool verify_checksums = true);

// Decodes as much of a compressed chunk as its bytes give, for a chunk cut
// by the end of a recording: stops, without an error, where the data ends or
// stops decoding, or at max_size bytes of output. Returns the bytes
// produced into out. bz2 emits whole blocks only, so the part of a cut
// bz2 block is lost; of a cut lz4 block the sequences present are decoded
// (chunk_decompress.cpp, lz4BlockPrefix), so the output ends at most a
// match short of the cut.
std::size_t decompressChunkPrefix(ChunkCompression compression, const std::uint8_t* src, std::size_t src_size,
                                  ByteBuffer& out, std::size_t max_size);

}  // namespace balins::bag
