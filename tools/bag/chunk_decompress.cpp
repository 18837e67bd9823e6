#include "tools/bag/chunk_decompress.h"

#include <bzlib.h>
#include <lz4frame.h>

#include <algorithm>
#include <climits>
#include <cstring>

#include "tools/bag/bag_error.h"

namespace balins::bag {

ChunkCompression parseCompression(const std::string& name, const std::string& where) {
  if (name == "none") return ChunkCompression::kNone;
  if (name == "bz2") return ChunkCompression::kBz2;
  if (name == "lz4") return ChunkCompression::kLz4;
  throw BagError(where + ": unsupported chunk compression '" + name + "' (balins reads none, bz2 and lz4)");
}

const char* compressionName(ChunkCompression c) {
  switch (c) {
    case ChunkCompression::kNone: return "none";
    case ChunkCompression::kBz2: return "bz2";
    case ChunkCompression::kLz4: return "lz4";
  }
  return "?";
}

void ByteBuffer::reserve(std::size_t n, std::size_t keep) {
  if (data && capacity >= n) return;
  std::unique_ptr<std::uint8_t[]> bigger(new std::uint8_t[std::max<std::size_t>(n, 1)]);  // no zero fill
  if (keep > 0) std::memcpy(bigger.get(), data.get(), keep);
  data = std::move(bigger);
  capacity = std::max<std::size_t>(n, 1);
}

namespace {

// First output allocation: what the stream plausibly produces, at most the
// announced size; later growth doubles, capped at the announced size.
std::size_t initialCapacity(std::size_t src_size, std::size_t expected_size) {
  return std::min(expected_size, 8 * src_size + 65536);
}

// Makes room for more output; false when the announced size is reached.
bool grow(ByteBuffer& out, std::size_t used, std::size_t expected_size) {
  if (out.capacity >= expected_size) return false;
  out.reserve(std::min(expected_size, 2 * out.capacity), used);
  return true;
}

[[noreturn]] void tooLarge(const std::string& where, const char* format, std::size_t expected_size) {
  throw BagError(where + ": " + format + " data decompresses to more than the " + std::to_string(expected_size) +
                 " bytes the chunk header announces");
}

// A libbz2 decompression stream over src, writing into a ByteBuffer.
class Bz2Stream {
 public:
  Bz2Stream(const std::uint8_t* src, std::size_t src_size) {
    ok_ = BZ2_bzDecompressInit(&s_, 0, 0) == BZ_OK;
    // Chunk sizes are uint32 record fields, so they fit unsigned int.
    s_.next_in = const_cast<char*>(reinterpret_cast<const char*>(src));  // libbz2 does not write through it
    s_.avail_in = static_cast<unsigned int>(std::min<std::size_t>(src_size, UINT_MAX));
  }
  ~Bz2Stream() {
    if (ok_) BZ2_bzDecompressEnd(&s_);
  }
  Bz2Stream(const Bz2Stream&) = delete;
  Bz2Stream& operator=(const Bz2Stream&) = delete;
  bool ok() const { return ok_; }
  // Decompresses into out's free capacity after `produced` (advanced);
  // returns libbz2's code.
  int step(ByteBuffer& out, std::size_t& produced) {
    s_.next_out = reinterpret_cast<char*>(out.data.get() + produced);
    s_.avail_out = static_cast<unsigned int>(std::min<std::size_t>(out.capacity - produced, UINT_MAX));
    const unsigned int before = s_.avail_out;
    const int rc = BZ2_bzDecompress(&s_);
    produced += before - s_.avail_out;
    return rc;
  }
  bool outputFull() const { return s_.avail_out == 0; }
  bool inputUsed() const { return s_.avail_in == 0; }
  // With the output full: true if the stream ends without another byte;
  // throws on corrupt data.
  bool endsNow(const std::string& where) {
    char probe;
    s_.next_out = &probe;
    s_.avail_out = 1;
    const int last = BZ2_bzDecompress(&s_);
    if (last != BZ_OK && last != BZ_STREAM_END) {
      throw BagError(where + ": corrupt bz2 data (libbz2 error " + std::to_string(last) + ")");
    }
    return last == BZ_STREAM_END && s_.avail_out == 1;
  }

 private:
  bz_stream s_{};
  bool ok_ = false;
};

void decompressBz2(const std::uint8_t* src, std::size_t src_size, ByteBuffer& out, std::size_t expected_size,
                   const std::string& where) {
  Bz2Stream s(src, src_size);
  if (!s.ok()) throw BagError(where + ": cannot start bz2 decompression");
  std::size_t produced = 0;
  out.reserve(initialCapacity(src_size, expected_size));
  for (;;) {
    const int rc = s.step(out, produced);
    if (rc == BZ_STREAM_END) break;
    if (rc != BZ_OK) throw BagError(where + ": corrupt bz2 data (libbz2 error " + std::to_string(rc) + ")");
    if (s.outputFull()) {
      if (!grow(out, produced, expected_size)) {
        // Full at the announced size: fine only if the stream ends now.
        if (s.endsNow(where)) break;
        tooLarge(where, "bz2", expected_size);
      }
    } else if (s.inputUsed()) {
      throw BagError(where + ": bz2 data truncated after " + std::to_string(src_size) + " compressed bytes");
    }
  }
  if (produced != expected_size) {
    throw BagError(where + ": bz2 data decompresses to " + std::to_string(produced) + " bytes, the chunk header says " +
                   std::to_string(expected_size));
  }
}

struct Lz4ContextDeleter {
  void operator()(LZ4F_dctx* c) const { LZ4F_freeDecompressionContext(c); }
};

void decompressLz4(const std::uint8_t* src, std::size_t src_size, ByteBuffer& out, std::size_t expected_size,
                   const std::string& where, bool verify_checksums) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) {
    throw BagError(where + ": cannot create an lz4 decompression context");
  }
  std::unique_ptr<LZ4F_dctx, Lz4ContextDeleter> ctx(raw);
  std::size_t in_pos = 0;
  std::size_t produced = 0;
  out.reserve(initialCapacity(src_size, expected_size));
  // When the whole announced size fits from the start the buffer never moves,
  // and liblz4 may use the decoded output itself as the dictionary of linked
  // blocks instead of copying every block into its own buffer (stableDst).
  // With growth (ratio > 8) the buffer may move, so stableDst stays off.
  LZ4F_decompressOptions_t options{};
  options.stableDst = out.capacity >= expected_size ? 1 : 0;
  options.skipChecksums = verify_checksums ? 0 : 1;
  for (;;) {
    std::size_t in_n = src_size - in_pos;
    std::size_t out_n = out.capacity - produced;
    const std::size_t hint =
        LZ4F_decompress(ctx.get(), out.data.get() + produced, &out_n, src + in_pos, &in_n, &options);
    if (LZ4F_isError(hint)) {
      throw BagError(where + ": corrupt lz4 frame at compressed byte " + std::to_string(in_pos) + " (" +
                     LZ4F_getErrorName(hint) + ")");
    }
    in_pos += in_n;
    produced += out_n;
    if (hint == 0) break;  // frame complete
    if (in_n == 0 && out_n == 0) {  // no progress: out of input or out of room
      if (produced < out.capacity) {
        throw BagError(where + ": lz4 frame truncated after " + std::to_string(src_size) + " compressed bytes");
      }
      if (!grow(out, produced, expected_size)) tooLarge(where, "lz4", expected_size);
    } else if (produced == out.capacity && produced < expected_size) {
      grow(out, produced, expected_size);
    }
  }
  if (produced != expected_size) {
    throw BagError(where + ": lz4 data decompresses to " + std::to_string(produced) + " bytes, the chunk header says " +
                   std::to_string(expected_size));
  }
}

std::size_t bz2Prefix(const std::uint8_t* src, std::size_t src_size, ByteBuffer& out, std::size_t max_size) {
  Bz2Stream s(src, src_size);
  if (!s.ok()) return 0;
  std::size_t produced = 0;
  out.reserve(initialCapacity(src_size, max_size));
  for (;;) {
    if (s.step(out, produced) != BZ_OK) return produced;  // stream end or corrupt data
    if (s.outputFull()) {
      if (!grow(out, produced, max_size)) return produced;
    } else if (s.inputUsed()) {
      return produced;
    }
  }
}

std::size_t lz4Prefix(const std::uint8_t* src, std::size_t src_size, ByteBuffer& out, std::size_t max_size) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) return 0;
  std::unique_ptr<LZ4F_dctx, Lz4ContextDeleter> ctx(raw);
  std::size_t in_pos = 0;
  std::size_t produced = 0;
  out.reserve(initialCapacity(src_size, max_size));
  LZ4F_decompressOptions_t options{};  // stableDst off: the buffer may move
  for (;;) {
    std::size_t in_n = src_size - in_pos;
    std::size_t out_n = out.capacity - produced;
    const std::size_t hint =
        LZ4F_decompress(ctx.get(), out.data.get() + produced, &out_n, src + in_pos, &in_n, &options);
    if (LZ4F_isError(hint)) return produced;
    in_pos += in_n;
    produced += out_n;
    if (hint == 0) return produced;  // frame complete
    if (produced == out.capacity) {
      if (!grow(out, produced, max_size)) return produced;
    } else if (in_n == 0 && out_n == 0) {
      return produced;  // out of input
    }
  }
}

}  // namespace

std::size_t decompressChunkPrefix(ChunkCompression compression, const std::uint8_t* src, std::size_t src_size,
                                  ByteBuffer& out, std::size_t max_size) {
  if (max_size == 0) return 0;
  switch (compression) {
    case ChunkCompression::kNone: {
      const std::size_t n = std::min(src_size, max_size);
      out.reserve(n);
      if (n > 0) std::memcpy(out.data.get(), src, n);
      return n;
    }
    case ChunkCompression::kBz2: return bz2Prefix(src, src_size, out, max_size);
    case ChunkCompression::kLz4: return lz4Prefix(src, src_size, out, max_size);
  }
  return 0;
}

void decompressChunk(ChunkCompression compression, const std::uint8_t* src, std::size_t src_size, ByteBuffer& out,
                     std::size_t expected_size, const std::string& where, bool verify_checksums) {
  switch (compression) {
    case ChunkCompression::kNone:
      if (src_size != expected_size) {
        throw BagError(where + ": uncompressed chunk holds " + std::to_string(src_size) + " bytes, its header says " +
                       std::to_string(expected_size));
      }
      out.reserve(src_size);
      if (src_size > 0) std::memcpy(out.data.get(), src, src_size);
      return;
    case ChunkCompression::kBz2:
      decompressBz2(src, src_size, out, expected_size, where);
      return;
    case ChunkCompression::kLz4:
      decompressLz4(src, src_size, out, expected_size, where, verify_checksums);
      return;
  }
}

}  // namespace balins::bag
