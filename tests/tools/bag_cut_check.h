// Test helper: cutting bags like a recording that ended without closing,
// and checking what the reader returns (tests/tools/test_bag_cut*.cpp). The
// expected messages come from a walk of the intact file written here,
// independent of the reader: for uncompressed bags every message and its
// record's end; for lz4 every message and the compressed length its decoding
// needs (the frame's sequences walked here); for bz2 the chunks' extents and
// the reader's own messages of the intact bag (a bz2 block is not byte
// aligned and decodes only whole, so the walk gives bounds there).
#pragma once

#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tests/tools/test_bag_files.h"
#include "tools/bag/bag_reader.h"
#include "tools/bag/chunk_decompress.h"

namespace balins::bag::test {


inline const std::string kCutTmp = std::string(BALINS_TEST_TMP_DIR) + "/cut_";

std::uint32_t u32At(const std::vector<std::uint8_t>& b, std::uint64_t at) {
  std::uint32_t v;
  std::memcpy(&v, &b[at], 4);
  return v;
}

// A record of the file or of an uncompressed chunk: [begin, end), its
// header fields and its data.
struct Record {
  std::uint64_t begin = 0, end = 0, data_at = 0;
  std::uint32_t data_length = 0;
  std::map<std::string, std::string> fields;
  std::uint8_t op() const { return static_cast<std::uint8_t>(fields.at("op")[0]); }
};

Record recordAt(const std::vector<std::uint8_t>& b, std::uint64_t at) {
  Record r;
  r.begin = at;
  const std::uint32_t header_length = u32At(b, at);
  for (std::uint64_t p = at + 4; p < at + 4 + header_length;) {
    const std::uint32_t n = u32At(b, p);
    const std::string field(b.begin() + static_cast<std::ptrdiff_t>(p + 4), b.begin() + static_cast<std::ptrdiff_t>(p + 4 + n));
    const std::size_t eq = field.find('=');
    r.fields[field.substr(0, eq)] = field.substr(eq + 1);
    p += 4 + n;
  }
  r.data_length = u32At(b, at + 4 + header_length);
  r.data_at = at + 8 + header_length;
  r.end = r.data_at + r.data_length;
  return r;
}

std::uint32_t fieldU32(const Record& r, const char* name) {
  std::uint32_t v;
  std::memcpy(&v, r.fields.at(name).data(), 4);
  return v;
}

struct Message {
  std::string topic;
  std::uint64_t time_ns = 0;
  std::vector<std::uint8_t> data;
  std::uint64_t end = 0;  // file offset where its record ends (uncompressed bags)
  bool operator==(const Message& o) const { return topic == o.topic && time_ns == o.time_ns && data == o.data; }
};

// ---- lz4 chunks: which file length a decoded byte needs
// The pieces of an LZ4 frame (lz4_Frame_format.md, lz4_Block_format.md),
// walked over the intact frame: a literal run gives one output byte per
// input byte present; a match (its offset and length bytes) gives all its
// output once whole. A stored block is one literal run.
struct Lz4Piece {
  std::uint64_t in_begin = 0, in_end = 0;  // frame offsets of its bytes (literals: the bytes copied)
  std::uint64_t out_begin = 0, out_size = 0;
  bool literal = false;
};

inline std::uint64_t lz4Length(const std::uint8_t* d, std::uint64_t* at, std::uint64_t base) {
  std::uint64_t n = base;
  if (base == 15) {
    for (std::uint8_t b = 255; b == 255; n += b) b = d[(*at)++];
  }
  return n;
}

inline std::vector<Lz4Piece> lz4Pieces(const std::uint8_t* d, std::uint64_t size) {
  std::vector<Lz4Piece> pieces;
  const std::uint8_t flg = d[4];
  std::uint64_t at = 7 + ((flg & 0x08) ? 8 : 0) + ((flg & 0x01) ? 4 : 0), out = 0;
  for (;;) {
    REQUIRE(at + 4 <= size);
    std::uint32_t word;
    std::memcpy(&word, d + at, 4);
    if (word == 0) break;
    const std::uint64_t block_end = at + 4 + (word & 0x7fffffffu);
    at += 4;
    if (word & 0x80000000u) {
      pieces.push_back({at, block_end, out, block_end - at, true});
      out += block_end - at;
    }
    while (at < block_end && !(word & 0x80000000u)) {
      const std::uint8_t token = d[at++];
      const std::uint64_t literals = lz4Length(d, &at, token >> 4);
      pieces.push_back({at, at + literals, out, literals, true});
      at += literals;
      out += literals;
      if (at == block_end) break;  // the last sequence has no match
      const std::uint64_t match_begin = at;
      at += 2;
      const std::uint64_t match = lz4Length(d, &at, token & 15) + 4;
      pieces.push_back({match_begin, at, out, match, false});
      out += match;
    }
    at = block_end + ((flg & 0x10) ? 4 : 0);
  }
  return pieces;
}

// The frame length whose decoding holds the first n output bytes.
inline std::uint64_t lz4InputFor(const std::vector<Lz4Piece>& pieces, std::uint64_t n) {
  for (const Lz4Piece& p : pieces) {
    if (p.out_size == 0 || p.out_begin + p.out_size < n) continue;
    return p.literal ? p.in_begin + (n - p.out_begin) : p.in_end;
  }
  FAIL("output offset " << n << " beyond the frame");
  return 0;
}

// Record boundaries and messages of a bag, walked independently of the
// reader (lz4 chunks decoded whole with the reader's decompressChunk, which
// the intact-bag tests check).
struct Layout {
  std::vector<std::uint64_t> boundaries;  // every record end, file offsets (inside uncompressed chunks too)
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunks;  // [begin, end) of each chunk record
  // Uncompressed and lz4 chunks, file order; end: the file length from
  // which the reader can have the message (its record's end, or in an lz4
  // chunk the compressed bytes its decoding needs).
  std::vector<Message> messages;
};

// The records of a chunk's decoded data; end_of(offset in the data) is the
// file length a record ending there needs.
template <class EndOf>
void walkChunkRecords(const std::vector<std::uint8_t>& data, std::map<std::uint32_t, std::string>& topics,
                      EndOf end_of, Layout& l) {
  for (std::uint64_t p = 0; p < data.size();) {
    const Record inner = recordAt(data, p);
    if (inner.op() == 0x07) topics[fieldU32(inner, "conn")] = inner.fields.at("topic");
    if (inner.op() == 0x02) {
      Message m;
      m.topic = topics.at(fieldU32(inner, "conn"));
      std::uint32_t t[2];
      std::memcpy(t, inner.fields.at("time").data(), 8);
      m.time_ns = t[0] * 1000000000ull + t[1];
      m.data.assign(data.begin() + static_cast<std::ptrdiff_t>(inner.data_at), data.begin() + static_cast<std::ptrdiff_t>(inner.end));
      m.end = end_of(inner.end);
      l.messages.push_back(m);
    }
    p = inner.end;
  }
}

Layout walk(const std::vector<std::uint8_t>& b) {
  Layout l;
  std::map<std::uint32_t, std::string> topics;
  for (std::uint64_t at = 13; at < b.size();) {
    const Record r = recordAt(b, at);
    if (r.op() == 0x05) {
      l.chunks.emplace_back(r.begin, r.end);
      const std::string compression = r.fields.at("compression");
      if (compression == "none") {
        const std::vector<std::uint8_t> data(b.begin() + static_cast<std::ptrdiff_t>(r.data_at), b.begin() + static_cast<std::ptrdiff_t>(r.end));
        walkChunkRecords(data, topics, [&](std::uint64_t e) {
          l.boundaries.push_back(r.data_at + e);
          return r.data_at + e;
        }, l);
      } else if (compression == "lz4") {
        ByteBuffer decoded;
        const std::size_t size = fieldU32(r, "size");
        decompressChunk(ChunkCompression::kLz4, &b[r.data_at], r.data_length, decoded, size, "test");
        const std::vector<Lz4Piece> pieces = lz4Pieces(&b[r.data_at], r.data_length);
        walkChunkRecords(std::vector<std::uint8_t>(decoded.data.get(), decoded.data.get() + size), topics,
                         [&](std::uint64_t e) { return r.data_at + lz4InputFor(pieces, e); }, l);
      }
    }
    l.boundaries.push_back(r.end);
    at = r.end;
  }
  std::sort(l.boundaries.begin(), l.boundaries.end());
  return l;
}

// What the reader returns; empty when it refuses the file (then it must
// be a BagError naming the file).
std::vector<Message> readMessages(const std::string& path) {
  std::vector<Message> out;
  try {
    BagReader bag(path);
    auto stream = bag.messages();
    BagMessage m;
    while (stream.next(m)) {
      out.push_back({m.connection->topic, m.time.toNsec(), std::vector<std::uint8_t>(m.data, m.data + m.size), 0});
    }
  } catch (const BagError& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
    out.clear();
  }
  return out;
}

// The messages whose records end at or before `cut`, in the reader's order
// (time; ties in file order).
std::vector<const Message*> expectedBefore(const Layout& l, std::uint64_t cut) {
  std::vector<const Message*> kept;
  for (const Message& m : l.messages) {
    if (m.end <= cut) kept.push_back(&m);
  }
  std::stable_sort(kept.begin(), kept.end(), [](const Message* a, const Message* b) { return a->time_ns < b->time_ns; });
  return kept;
}

// The reader returns exactly `expected` from path (a refusal, a BagError
// naming the file, counts as no message).
void checkReads(const std::string& path, const std::vector<const Message*>& expected) {
  std::size_t i = 0;
  try {
    BagReader bag(path);
    auto stream = bag.messages();
    BagMessage m;
    while (stream.next(m)) {  // plain comparisons: millions of messages over all cuts
      if (i == expected.size()) FAIL("more messages than the " << expected.size() << " expected");
      const Message& e = *expected[i];
      if (m.connection->topic != e.topic || m.time.toNsec() != e.time_ns || m.size != e.data.size() ||
          !std::equal(e.data.begin(), e.data.end(), m.data)) {
        FAIL("message " << i << " differs: " << m.connection->topic << " at " << m.time.toNsec() << " ns, "
                        << m.size << " bytes; expected " << e.topic << " at " << e.time_ns << " ns, "
                        << e.data.size() << " bytes");
      }
      ++i;
    }
  } catch (const BagError& error) {
    REQUIRE(std::string(error.what()).find(path) != std::string::npos);
  }
  REQUIRE(i == expected.size());
}

void writeCut(const std::vector<std::uint8_t>& b, std::uint64_t cut, const std::string& path) {
  writeFileBytes(path, std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(cut)));
}

// The cuts longest first, each made by truncating one copy further (no
// rewrite of the file per cut).
template <class Check>
void forEachCut(const std::vector<std::uint8_t>& b, std::vector<std::uint64_t> cuts, const std::string& path,
                Check check) {
  std::sort(cuts.rbegin(), cuts.rend());
  writeFileBytes(path, b);
  for (const std::uint64_t cut : cuts) {
    REQUIRE(::truncate(path.c_str(), static_cast<off_t>(cut)) == 0);
    INFO("cut to " << cut << " bytes");
    check(cut);
  }
}

// Uncompressed bag: cut at the given lengths, the messages returned are
// exactly those whose records are whole.
void checkUncompressedCuts(const std::string& source, const std::vector<std::uint64_t>& cuts) {
  const std::vector<std::uint8_t> bytes = readFileBytes(source);
  const Layout layout = walk(bytes);
  REQUIRE(!layout.messages.empty());
  // The independent walk sees what the reader sees in the intact bag.
  checkReads(source, expectedBefore(layout, bytes.size()));
  const std::string path = kCutTmp + source.substr(source.find_last_of('/') + 1);
  INFO(source);
  forEachCut(bytes, cuts, path, [&](std::uint64_t cut) { checkReads(path, expectedBefore(layout, cut)); });
}

std::vector<std::uint64_t> randomInside(const std::vector<std::uint8_t>& bytes, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint64_t> cuts;
  for (std::size_t i = 0; i < n; ++i) cuts.push_back(std::uniform_int_distribution<std::uint64_t>(1, bytes.size() - 1)(rng));
  return cuts;
}

// Every k-th of the boundaries (k = 1: all), and the last one.
std::vector<std::uint64_t> boundaries(const std::string& source, std::size_t stride) {
  const Layout l = walk(readFileBytes(source));
  std::vector<std::uint64_t> cuts;
  for (std::size_t i = 0; i < l.boundaries.size(); i += stride) cuts.push_back(l.boundaries[i]);
  cuts.push_back(l.boundaries.back() - 1);
  return cuts;
}

// Compressed bag: a cut after a chunk's record keeps exactly the messages of
// the chunks before it; a cut inside a chunk keeps those and at most the
// cut chunk's (the part of its data that decodes).
void checkCompressedCuts(const std::string& source, std::size_t random_cuts, std::uint64_t seed) {
  const std::vector<std::uint8_t> bytes = readFileBytes(source);
  const Layout layout = walk(bytes);
  const std::vector<Message> all = readMessages(source);
  REQUIRE(!all.empty());
  BagReader intact(source);
  REQUIRE(intact.chunks().size() == layout.chunks.size());
  const auto countBefore = [&](std::uint64_t cut) {
    std::uint64_t n = 0;
    for (std::size_t k = 0; k < layout.chunks.size(); ++k) n += layout.chunks[k].second <= cut ? intact.chunks()[k].message_count : 0;
    return n;
  };
  const auto countUpTo = [&](std::uint64_t cut) {
    std::uint64_t n = 0;
    for (std::size_t k = 0; k < layout.chunks.size(); ++k) n += layout.chunks[k].first < cut ? intact.chunks()[k].message_count : 0;
    return n;
  };
  const std::string path = kCutTmp + source.substr(source.find_last_of('/') + 1);
  std::vector<std::uint64_t> cuts;
  for (const auto& chunk : layout.chunks) cuts.push_back(chunk.second);
  for (std::uint64_t c : randomInside(bytes, random_cuts, seed)) cuts.push_back(c);
  INFO(source);
  forEachCut(bytes, cuts, path, [&](std::uint64_t cut) {
    const std::vector<Message> got = readMessages(path);
    CHECK(got.size() >= countBefore(cut));
    CHECK(got.size() <= countUpTo(cut));
    // A subsequence of the intact bag's messages, in the same order.
    std::size_t j = 0;
    for (const Message& m : got) {
      while (j < all.size() && !(all[j] == m)) ++j;
      REQUIRE(j < all.size());
      ++j;
    }
  });
}

// lz4 bag: cut at every chunk's end, at each message's needed length and one
// byte short of it, and at random offsets: exactly the messages whose
// decoding the bytes before the cut hold (Layout::messages' end).
// Every 7th message's end (and the byte before it) is a cut; under
// AddressSanitizer, where each cut's decode costs ~13x, every 49th: the
// sanitizer pass is there for memory errors of the partial decoder, the
// Release pass for the coverage of positions.
#ifdef __SANITIZE_ADDRESS__
constexpr std::size_t kLz4MessageCutStride = 49;
#else
constexpr std::size_t kLz4MessageCutStride = 7;
#endif

void checkLz4Cuts(const std::string& source, std::size_t random_cuts, std::uint64_t seed) {
  const std::vector<std::uint8_t> bytes = readFileBytes(source);
  const Layout layout = walk(bytes);
  REQUIRE(!layout.messages.empty());
  checkReads(source, expectedBefore(layout, bytes.size()));
  std::vector<std::uint64_t> cuts = randomInside(bytes, random_cuts, seed);
  for (const auto& chunk : layout.chunks) cuts.push_back(chunk.second);
  for (std::size_t i = 0; i < layout.messages.size(); i += kLz4MessageCutStride) {
    cuts.push_back(layout.messages[i].end);
    cuts.push_back(layout.messages[i].end - 1);
  }
  const std::string path = kCutTmp + source.substr(source.find_last_of('/') + 1);
  INFO(source);
  forEachCut(bytes, cuts, path, [&](std::uint64_t cut) { checkReads(path, expectedBefore(layout, cut)); });
}

}  // namespace balins::bag::test
