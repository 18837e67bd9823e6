#include "tools/bag/chunk_compress.h"

#include <bzlib.h>
#include <lz4frame.h>

#include <climits>

#include "tools/bag/bag_error.h"

namespace balins::bag {

namespace {

std::vector<std::uint8_t> compressBz2(const std::uint8_t* src, std::size_t size, const std::string& where) {
  if (size > UINT_MAX / 2) throw BagError(where + ": chunk of " + std::to_string(size) + " bytes too large for bz2");
  // libbz2's documented bound: 1 % more than the input plus 600 bytes.
  unsigned int n = static_cast<unsigned int>(size + size / 100 + 600);
  std::vector<std::uint8_t> out(n);
  // Block size 900 kB (rosbag's), no verbosity, the default work factor.
  const int rc = BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                          const_cast<char*>(reinterpret_cast<const char*>(src)),
                                          static_cast<unsigned int>(size), 9, 0, 0);
  if (rc != BZ_OK) throw BagError(where + ": bz2 compression failed (libbz2 error " + std::to_string(rc) + ")");
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> compressLz4(const std::uint8_t* src, std::size_t size, const std::string& where) {
  // The frame roslz4 writes: 4 MB independent blocks and a content checksum
  // (which balins' reader verifies by default), no content size.
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.blockSizeID = LZ4F_max4MB;
  prefs.frameInfo.blockMode = LZ4F_blockIndependent;
  prefs.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
  std::vector<std::uint8_t> out(LZ4F_compressFrameBound(size, &prefs));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), src, size, &prefs);
  if (LZ4F_isError(n)) throw BagError(where + ": lz4 compression failed (" + LZ4F_getErrorName(n) + ")");
  out.resize(n);
  return out;
}

}  // namespace

std::vector<std::uint8_t> compressChunk(ChunkCompression compression, const std::uint8_t* src, std::size_t size,
                                        const std::string& where) {
  switch (compression) {
    case ChunkCompression::kBz2:
      return compressBz2(src, size, where);
    case ChunkCompression::kLz4:
      return compressLz4(src, size, where);
    case ChunkCompression::kNone:
      break;
  }
  return std::vector<std::uint8_t>(src, src + size);
}

}  // namespace balins::bag
