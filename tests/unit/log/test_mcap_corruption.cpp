// Bad input: not MCAP, truncated at every offset, bit flips, bad lengths,
// unknown compression. Every case must end in a LogError that names a byte
// offset and says what was expected, never in a crash or a huge allocation.
#include <gtest/gtest.h>

#include "armstack/log/error.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/recover.hpp"
#include "log_test_util.hpp"

namespace armstack::log {
namespace {

using testing::Bytes;

std::string what_of(const std::function<void()>& f, ErrorKind* kind = nullptr,
                    std::uint64_t* offset = nullptr) {
  try {
    f();
  } catch (const LogError& e) {
    if (kind != nullptr) *kind = e.kind();
    if (offset != nullptr) *offset = e.offset();
    return e.what();
  }
  return {};
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// open + read everything + verify; returns the error text ("" if all passed).
std::string open_and_verify(const Bytes& b, ErrorKind* kind = nullptr,
                            std::uint64_t* offset = nullptr) {
  return what_of(
      [&] {
        McapReader r;
        r.open_memory(b);
        testing::read_all(r);
        r.for_each_message_in_log_time_order([](const MessageView&) {});
        r.verify();
      },
      kind, offset);
}

TEST(LogMcapCorruption, NotAnMcapFileIsNamedAsSuch) {
  testing::TempDir dir;
  const std::string path = dir.file("notes.txt");
  testing::write_file(path, Bytes(100, std::byte{'x'}));
  ErrorKind kind{};
  const std::string what = what_of([&] { McapReader r(path); }, &kind);
  EXPECT_EQ(kind, ErrorKind::not_mcap);
  EXPECT_TRUE(contains(what, path)) << what;
  EXPECT_TRUE(contains(what, "offset 0")) << what;
  EXPECT_TRUE(contains(what, "magic")) << what;

  EXPECT_TRUE(contains(open_and_verify({}, &kind), "shorter than the 8-byte MCAP magic"));
  EXPECT_EQ(kind, ErrorKind::not_mcap);

  // A future major version is "unsupported", not "not MCAP".
  Bytes v1 = testing::make_sample({}, 1, 3).bytes;
  v1[5] = std::byte{'1'};
  EXPECT_TRUE(contains(open_and_verify(v1, &kind), "version")) << open_and_verify(v1);
  EXPECT_EQ(kind, ErrorKind::unsupported);

  EXPECT_EQ(what_of([&] { McapReader r(dir.file("missing.mcap")); }, &kind).empty(), false);
  EXPECT_EQ(kind, ErrorKind::io);
}

// Expected messages kept by recover from a prefix of `n` bytes: those of
// every chunk that lies completely inside the prefix.
std::size_t messages_in_complete_chunks(const testing::Sample& s, const McapReader& full,
                                        std::uint64_t n) {
  std::size_t kept = 0;
  const auto& chunks = full.chunk_indexes();
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    if (chunks[i].chunk_start_offset + chunks[i].chunk_length <= n) {
      kept += s.chunk_message_counts[i];
    }
  }
  return kept;
}

void check_truncations(const testing::Sample& s, const std::vector<std::uint64_t>& cuts) {
  McapReader full;
  full.open_memory(s.bytes);
  for (const std::uint64_t n : cuts) {
    SCOPED_TRACE("truncated to " + std::to_string(n) + " of " + std::to_string(s.bytes.size()));
    const Bytes prefix(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(n));
    ErrorKind kind{};
    std::uint64_t offset = 0;
    const std::string what = open_and_verify(prefix, &kind, &offset);
    ASSERT_FALSE(what.empty()) << "a truncated file was accepted";
    if (n < 8) {
      EXPECT_EQ(kind, ErrorKind::not_mcap) << what;
    } else {
      EXPECT_TRUE(kind == ErrorKind::truncated || kind == ErrorKind::malformed) << what;
      EXPECT_TRUE(contains(what, "offset ")) << what;
      EXPECT_LE(offset, n) << what;
    }

    Bytes out;
    if (n < 8) {
      EXPECT_EQ(what_of([&] { recover_buffer(prefix, out); }, &kind).empty(), false);
      EXPECT_EQ(kind, ErrorKind::not_mcap);
      continue;
    }
    const RecoverReport rep = recover_buffer(prefix, out);
    EXPECT_EQ(rep.messages_kept, messages_in_complete_chunks(s, full, n)) << rep.describe();
    McapReader r;
    r.open_memory(out);
    const VerifyResult v = r.verify();
    EXPECT_EQ(v.statistics.message_count, rep.messages_kept);
    const auto got = testing::read_all(r);
    ASSERT_LE(got.size(), s.messages.size());
    EXPECT_TRUE(std::equal(got.begin(), got.end(), s.messages.begin()));
  }
}

TEST(LogMcapCorruption, SmallFileTruncatedAtEveryByte) {
  for (const WriterOptions& o : {WriterOptions{}, testing::uncompressed()}) {
    const testing::Sample s = testing::make_sample(o, 3, 4, 16);
    ASSERT_LT(s.bytes.size(), 4000u);
    std::vector<std::uint64_t> cuts;
    for (std::uint64_t n = 0; n < s.bytes.size(); ++n) cuts.push_back(n);
    check_truncations(s, cuts);
  }
}

TEST(LogMcapCorruption, LargerFileTruncatedAtManyOffsets) {
  WriterOptions o;
  o.chunk_size = 4096;
  const testing::Sample s = testing::make_sample(o, 12, 80, 120);
  ASSERT_GT(s.bytes.size(), 30'000u);
  McapReader full;
  full.open_memory(s.bytes);
  std::vector<std::uint64_t> cuts;
  // Around every chunk boundary, plus pseudo-random offsets.
  for (const ChunkIndex& c : full.chunk_indexes()) {
    for (std::int64_t d : {-1, 0, 1, 9}) {
      cuts.push_back(
          static_cast<std::uint64_t>(static_cast<std::int64_t>(c.chunk_start_offset) + d));
      cuts.push_back(static_cast<std::uint64_t>(
          static_cast<std::int64_t>(c.chunk_start_offset + c.chunk_length) + d));
    }
  }
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100; ++i) cuts.push_back(rng() % s.bytes.size());
  for (std::uint64_t k = 1; k <= 64; ++k) cuts.push_back(s.bytes.size() - k);  // inside the summary
  check_truncations(s, cuts);
}

TEST(LogMcapCorruption, EveryBitFlipIsDetectedAndCrcErrorsNameTheOffset) {
  const testing::Sample s = testing::make_sample(testing::uncompressed(), 2, 3, 8);
  McapReader full;
  full.open_memory(s.bytes);
  const auto& chunks = full.chunk_indexes();
  // Where the summary begins: the Footer's summary_start.
  const std::uint64_t summary_start = testing::le64(s.bytes, s.bytes.size() - 37 + 9);
  const std::uint64_t data_end_offset = summary_start - 13;
  std::size_t crc_errors = 0;
  for (std::size_t at = 0; at < s.bytes.size(); ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes b = s.bytes;
      b[at] ^= static_cast<std::byte>(1u << bit);
      ErrorKind kind{};
      std::uint64_t offset = 0;
      const std::string what = open_and_verify(b, &kind, &offset);
      ASSERT_FALSE(what.empty()) << "bit " << bit << " of byte " << at << " flipped undetected";
      ASSERT_TRUE(contains(what, "offset ")) << what;
      // Bytes inside a chunk's records: the chunk CRC, at the chunk's offset.
      for (const ChunkIndex& c : chunks) {
        const std::uint64_t records_start =
            c.chunk_start_offset + c.chunk_length - c.compressed_size;
        if (at >= records_start && at < c.chunk_start_offset + c.chunk_length) {
          EXPECT_EQ(kind, ErrorKind::crc_mismatch) << what;
          EXPECT_EQ(offset, c.chunk_start_offset) << what;
          EXPECT_TRUE(contains(what, "chunk CRC mismatch")) << what;
        }
      }
      // The Header's strings: only the data section CRC can tell.
      if (at >= 8 + 9 + 4 && at < 8 + 9 + 4 + 4) continue;  // library length: framing
      if (at >= 8 + 9 + 8 && at < 8 + 9 + 8 + default_library().size()) {
        EXPECT_EQ(kind, ErrorKind::crc_mismatch) << what;
        EXPECT_EQ(offset, data_end_offset) << what;
        EXPECT_TRUE(contains(what, "data section CRC mismatch")) << what;
      }
      // Summary records: the summary CRC.
      if (at >= summary_start && at < s.bytes.size() - 37) {
        EXPECT_EQ(kind, ErrorKind::crc_mismatch) << what;
        EXPECT_EQ(offset, summary_start) << what;
      }
      crc_errors += kind == ErrorKind::crc_mismatch ? 1 : 0;
    }
  }
  EXPECT_GT(crc_errors, s.bytes.size() * 4);
}

TEST(LogMcapCorruption, BitFlipsInZstdChunksNeverYieldWrongMessages) {
  const testing::Sample s = testing::make_sample({}, 2, 5, 40);
  McapReader full;
  full.open_memory(s.bytes);
  for (const ChunkIndex& c : full.chunk_indexes()) {
    const std::uint64_t records_start = c.chunk_start_offset + c.chunk_length - c.compressed_size;
    for (std::uint64_t at = records_start; at < c.chunk_start_offset + c.chunk_length; ++at) {
      Bytes b = s.bytes;
      b[at] ^= std::byte{0x10};
      // Reading alone (chunk CRC): an error at the chunk, or, when the flip
      // hits zstd framing that does not change the output (e.g. the window
      // size), exactly the original messages.
      std::vector<testing::Msg> got;
      std::uint64_t offset = 0;
      ErrorKind kind{};
      const std::string what = what_of(
          [&] {
            McapReader r;
            r.open_memory(b);
            got = testing::read_all(r);
          },
          &kind, &offset);
      if (what.empty()) {
        EXPECT_EQ(got, s.messages) << "flip at " << at << " changed messages silently";
      } else {
        EXPECT_EQ(offset, c.chunk_start_offset) << what;
        EXPECT_TRUE(kind == ErrorKind::crc_mismatch || kind == ErrorKind::malformed) << what;
      }
      // verify() also checks the data section CRC: always detected.
      EXPECT_FALSE(open_and_verify(b).empty()) << "flip at " << at << " undetected";
    }
  }
}

TEST(LogMcapCorruption, HugeRecordLengthIsRejectedWithoutAllocating) {
  testing::Sample s = testing::make_sample({}, 2, 3);
  McapReader full;
  full.open_memory(s.bytes);
  const std::uint64_t chunk = full.chunk_indexes()[1].chunk_start_offset;
  // Chunk length 99999999 (the file is a few KB).
  Bytes b = s.bytes;
  for (int i = 0; i < 8; ++i) b[chunk + 1 + i] = static_cast<std::byte>(99'999'999ull >> (8 * i));
  ErrorKind kind{};
  std::uint64_t offset = 0;
  std::string what = open_and_verify(b, &kind, &offset);
  EXPECT_EQ(offset, chunk) << what;
  EXPECT_TRUE(contains(what, "Chunk record length 99999999 exceeds")) << what;

  // The same without the summary (writer killed): "file truncated?".
  Bytes cut(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(chunk + 200));
  what = open_and_verify(cut, &kind, &offset);
  EXPECT_EQ(kind, ErrorKind::truncated) << what;
  EXPECT_EQ(offset, chunk) << what;
  EXPECT_TRUE(contains(what, "file truncated?")) << what;
  EXPECT_TRUE(contains(what, "recover")) << what;

  // All-ones u64 lengths everywhere a length can be: never a crash.
  for (std::size_t at = 8; at + 8 <= s.bytes.size(); at += 3) {
    Bytes x = s.bytes;
    for (int i = 0; i < 8; ++i) x[at + static_cast<std::size_t>(i)] = std::byte{0xFF};
    EXPECT_FALSE(open_and_verify(x).empty()) << "at " << at;
  }
}

TEST(LogMcapCorruption, ImpossibleUncompressedSizeIsRejectedBeforeAllocating) {
  testing::Sample s = testing::make_sample({}, 1, 3);
  McapReader full;
  full.open_memory(s.bytes);
  const std::uint64_t chunk = full.chunk_indexes()[0].chunk_start_offset;
  Bytes b = s.bytes;
  const std::uint64_t huge = std::uint64_t{1} << 40;  // 1 TiB from a few hundred bytes
  for (int i = 0; i < 8; ++i) b[chunk + 9 + 16 + i] = static_cast<std::byte>(huge >> (8 * i));
  ErrorKind kind{};
  std::uint64_t offset = 0;
  const std::string what = what_of(
      [&] {
        McapReader r;
        r.open_memory(b);
        testing::read_all(r);
      },
      &kind, &offset);
  EXPECT_EQ(offset, chunk) << what;
  EXPECT_TRUE(contains(what, "uncompressed_size")) << what;
}

TEST(LogMcapCorruption, UnknownCompressionIsUnsupportedNotACrash) {
  using testing::Raw;
  Raw f;
  f.magic();
  Raw h;
  h.str("");
  h.str("hand");
  f.record(0x01, h);
  const std::uint64_t chunk_offset = f.b.size();
  Raw k;
  k.u64(0);
  k.u64(0);
  k.u64(10);
  k.u32(0);
  k.str("bz2");  // a compression MCAP names that this reader does not decode
  k.u64(4);
  k.u32(0x12345678);
  f.record(0x06, k);
  Raw de;
  de.u32(0);
  f.record(0x0F, de);
  Raw ft;
  ft.u64(0);
  ft.u64(0);
  ft.u32(0);
  f.record(0x02, ft);
  f.magic();
  ErrorKind kind{};
  std::uint64_t offset = 0;
  const std::string what = open_and_verify(f.b, &kind, &offset);
  EXPECT_EQ(kind, ErrorKind::unsupported) << what;
  EXPECT_EQ(offset, chunk_offset) << what;
  EXPECT_TRUE(contains(what, "'bz2'")) << what;

  Bytes out;
  const RecoverReport rep = recover_buffer(f.b, out);
  EXPECT_EQ(rep.chunks_dropped, 1u);
  ASSERT_FALSE(rep.notes.empty());
  EXPECT_TRUE(contains(rep.notes[0], "offset " + std::to_string(chunk_offset))) << rep.notes[0];
}

TEST(LogMcapCorruption, ZeroFilledTailIsNamed) {
  testing::Sample s = testing::make_sample({}, 2, 3);
  McapReader full;
  full.open_memory(s.bytes);
  const ChunkIndex& last = full.chunk_indexes().back();
  const std::uint64_t end = last.chunk_start_offset + last.chunk_length + last.message_index_length;
  Bytes b(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(end));
  b.resize(b.size() + 4096);  // as a file system may leave after a crash
  ErrorKind kind{};
  std::uint64_t offset = 0;
  const std::string what = open_and_verify(b, &kind, &offset);
  EXPECT_EQ(offset, end) << what;
  EXPECT_TRUE(contains(what, "opcode 0x00")) << what;
}

}  // namespace
}  // namespace armstack::log
