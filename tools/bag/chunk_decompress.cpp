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

// What liblz4's frame decoder makes of the whole blocks in src[0, src_size):
// the bytes produced (growing out up to max_size); *complete: every byte was
// taken and decoded, with room to spare (the output is the whole blocks').
std::size_t lz4WholeBlocks(const std::uint8_t* src, std::size_t src_size, ByteBuffer& out, std::size_t max_size,
                           bool* complete) {
  *complete = false;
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
      *complete = in_pos == src_size;
      return produced;  // out of input
    }
  }
}

// The LZ4 frame format (lz4_Frame_format.md): magic 0x184D2204, FLG, BD,
// [content size 8], [dictionary id 4], header checksum 1; then blocks, each
// a 4-byte size (high bit: stored uncompressed), its data and [a block
// checksum 4], until a zero size. Where a frame cut at src_size stops
// holding whole blocks, and what it holds of the next one.
struct Lz4FrameCut {
  std::size_t whole_end = 0;   // header and whole blocks: src[0, whole_end)
  std::size_t cut_begin = 0;   // the cut block's data present: src[cut_begin, cut_begin + cut_size)
  std::size_t cut_size = 0;
  bool cut_stored = false;     // the cut block is stored uncompressed
  bool independent = false;    // blocks do not refer to earlier blocks' output
  std::size_t block_max = 0;   // largest decoded block (BD)
};

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

bool lz4FrameCut(const std::uint8_t* src, std::size_t n, Lz4FrameCut* cut) {
  if (n < 7 || le32(src) != 0x184D2204u || (src[4] >> 6) != 1) return false;
  const std::uint8_t flg = src[4];
  const int bd = (src[5] >> 4) & 7;
  if (bd < 4) return false;
  cut->independent = (flg & 0x20) != 0;
  cut->block_max = std::size_t(1) << (8 + 2 * bd);  // 4: 64 KB ... 7: 4 MB
  const std::size_t block_checksum = (flg & 0x10) ? 4 : 0;
  std::size_t at = 6 + ((flg & 0x08) ? 8 : 0) + ((flg & 0x01) ? 4 : 0) + 1;
  for (cut->whole_end = std::min(at, n); at + 4 <= n; cut->whole_end = at) {
    const std::uint32_t word = le32(src + at);
    const std::size_t size = word & 0x7fffffffu;
    if (word == 0) {  // end mark: the frame is whole up to its checksum
      cut->whole_end = n;
      return true;
    }
    if (size > cut->block_max) return true;  // corrupt: stop before it
    if (at + 4 + size + block_checksum > n) {
      cut->cut_begin = at + 4;
      cut->cut_size = std::min(size, n - cut->cut_begin);
      cut->cut_stored = (word & 0x80000000u) != 0;
      return true;
    }
    at += 4 + size + block_checksum;
  }
  return true;
}

// Decodes the LZ4 block sequences (lz4_Block_format.md) whose bytes src[0, n)
// holds, appending to out[produced, capacity): each sequence is a token
// (literal length, match length - 4, 15 meaning that 255-continued bytes
// follow), its literals, a 2-byte little-endian offset back into the output
// and the match. Every byte produced is the block's own: literals are
// copied as far as they are present, a match only when its offset and
// length are whole. `window_begin` is where the output a match may refer to
// starts (the block's start for independent blocks). Stops at the first
// impossible offset (corrupt data). Returns the new end of the output.
std::size_t lz4BlockPrefix(const std::uint8_t* src, std::size_t n, std::uint8_t* out, std::size_t produced,
                           std::size_t capacity, std::size_t window_begin) {
  std::size_t ip = 0, op = produced;
  const auto addLength = [&](std::size_t* length) {
    for (;;) {
      if (ip >= n) return false;
      const std::uint8_t b = src[ip++];
      *length += b;
      if (b != 255) return true;
    }
  };
  while (ip < n && op < capacity) {
    const std::uint8_t token = src[ip++];
    std::size_t literals = token >> 4;
    if (literals == 15 && !addLength(&literals)) return op;
    const std::size_t copied = std::min({literals, n - ip, capacity - op});
    std::memcpy(out + op, src + ip, copied);
    op += copied;
    ip += copied;
    if (copied < literals || ip + 2 > n) return op;
    const std::size_t offset = std::size_t(src[ip]) | std::size_t(src[ip + 1]) << 8;
    ip += 2;
    if (offset == 0 || offset > op - window_begin) return op;
    std::size_t match = token & 15;
    if (match == 15 && !addLength(&match)) return op;
    match = std::min(match + 4, capacity - op);
    for (std::size_t i = 0; i < match; ++i) out[op + i] = out[op + i - offset];  // may overlap itself
    op += match;
  }
  return op;
}

// A cut frame: liblz4 decodes the whole blocks, then the present part of
// the cut one is decoded here (liblz4's frame decoder waits for a whole
// block, and its partial block decoder stops short of, or fails on, a block
// cut inside a sequence). rosbag's chunks (768 KB by default) usually fit one
// block, so without this a cut lz4 chunk would give nothing. The cut
// block's checksum is not there to be verified.
std::size_t lz4Prefix(const std::uint8_t* src, std::size_t src_size, ByteBuffer& out, std::size_t max_size) {
  Lz4FrameCut cut;
  if (!lz4FrameCut(src, src_size, &cut)) return 0;
  bool complete = false;
  std::size_t produced = lz4WholeBlocks(src, cut.whole_end, out, max_size, &complete);
  if (!complete || cut.cut_size == 0) return produced;
  const std::size_t capacity = std::min(max_size, produced + cut.block_max);
  out.reserve(capacity, produced);
  if (cut.cut_stored) {
    const std::size_t n = std::min(cut.cut_size, capacity - produced);
    std::memcpy(out.data.get() + produced, src + cut.cut_begin, n);
    return produced + n;
  }
  return lz4BlockPrefix(src + cut.cut_begin, cut.cut_size, out.data.get(), produced, capacity,
                        cut.independent ? produced : 0);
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
