// Byte-level layout of a file the writer produces, parsed here independently
// field by field following the MCAP specification (record = opcode u8 +
// length u64 LE + content; String = u32 length + bytes; Map = u32 byte length
// + entries; Message data = rest of record; Schema data = u32 length + bytes).
#include <gtest/gtest.h>
#include <zstd.h>

#include "armstack/log/crc32.hpp"
#include "armstack/log/mcap_writer.hpp"
#include "log_test_util.hpp"

namespace armstack::log {
namespace {

using testing::Bytes;
using testing::le16;
using testing::le32;
using testing::le64;

// Sequential reader over a byte vector with test assertions.
struct Walk {
  const Bytes& b;
  std::size_t pos = 0;
  std::uint8_t u8() { return std::to_integer<std::uint8_t>(b.at(pos++)); }
  std::uint16_t u16() {
    const auto v = le16(b, pos);
    pos += 2;
    return v;
  }
  std::uint32_t u32() {
    const auto v = le32(b, pos);
    pos += 4;
    return v;
  }
  std::uint64_t u64() {
    const auto v = le64(b, pos);
    pos += 8;
    return v;
  }
  std::string str() {
    const std::uint32_t n = u32();
    std::string s(reinterpret_cast<const char*>(b.data() + pos), n);
    pos += n;
    return s;
  }
  Bytes take(std::size_t n) {
    Bytes out(b.begin() + static_cast<std::ptrdiff_t>(pos),
              b.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
    return out;
  }
  // Opcode and length; returns the content length and checks the opcode.
  std::uint64_t record(std::uint8_t expected_op) {
    const std::uint8_t op = u8();
    EXPECT_EQ(op, expected_op) << "at offset " << pos - 1;
    return u64();
  }
};

std::span<const std::byte> span_of(const Bytes& b, std::size_t from, std::size_t to) {
  return std::span<const std::byte>(b).subspan(from, to - from);
}

const std::string kIdl = "module demo { struct Pose { double x; }; };";

Bytes write_one(Compression compression) {
  Bytes file;
  McapWriter w;
  WriterOptions o;
  o.compression = compression;
  w.open_memory(file, o);
  const auto s = w.add_schema("demo::Pose", "omgidl", std::string_view(kIdl));
  const auto c = w.add_channel(s, "arm3r/pose", "cdr", {{"k", "v"}});
  w.write_metadata("run", {{"robot", "arm3r"}});
  const std::uint8_t payload[] = {1, 2, 3};
  w.write_message(c, 7, 100, 90, std::span<const std::uint8_t>(payload));
  w.close();
  return file;
}

void check_layout(const Bytes& f, bool zstd) {
  Walk w{f};
  // Leading magic.
  const Bytes magic = {std::byte{0x89}, std::byte{'M'}, std::byte{'C'},  std::byte{'A'},
                       std::byte{'P'},  std::byte{'0'}, std::byte{'\r'}, std::byte{'\n'}};
  EXPECT_EQ(w.take(8), magic);

  // Header: profile "", library "armstack <version>".
  const std::uint64_t hlen = w.record(0x01);
  const std::size_t hstart = w.pos;
  EXPECT_EQ(w.str(), "");
  EXPECT_EQ(w.str(), default_library());
  EXPECT_EQ(w.pos - hstart, hlen);
  EXPECT_EQ(default_library().rfind("armstack ", 0), 0u);
  EXPECT_NE(default_library(), "armstack unknown");  // the project version reached the build

  // Metadata (written at once, before the chunk that is still open).
  const std::size_t metadata_offset = w.pos;
  const std::uint64_t mlen = w.record(0x0C);
  EXPECT_EQ(w.str(), "run");
  EXPECT_EQ(w.u32(), 4u + 5 + 4 + 5);  // map byte length
  EXPECT_EQ(w.str(), "robot");
  EXPECT_EQ(w.str(), "arm3r");
  EXPECT_EQ(w.pos - metadata_offset, 9 + mlen);

  // Chunk.
  const std::size_t chunk_offset = w.pos;
  const std::uint64_t clen = w.record(0x06);
  EXPECT_EQ(w.u64(), 100u);  // message_start_time
  EXPECT_EQ(w.u64(), 100u);  // message_end_time
  const std::uint64_t usize = w.u64();
  const std::uint32_t ucrc = w.u32();
  EXPECT_EQ(w.str(), zstd ? "zstd" : "");
  const std::uint64_t csize = w.u64();
  const Bytes stored = w.take(csize);
  EXPECT_EQ(w.pos - chunk_offset, 9 + clen);
  Bytes records = stored;
  if (zstd) {
    records.resize(usize);
    const std::size_t n = ZSTD_decompress(records.data(), records.size(), stored.data(), csize);
    ASSERT_FALSE(ZSTD_isError(n)) << ZSTD_getErrorName(n);
    ASSERT_EQ(n, usize);
  } else {
    EXPECT_EQ(csize, usize);
  }
  EXPECT_EQ(ucrc, crc32(records));

  // Inside the chunk: Schema, Channel, Message.
  Walk r{records};
  const std::uint64_t slen = r.record(0x03);
  EXPECT_EQ(r.u16(), 1u);
  EXPECT_EQ(r.str(), "demo::Pose");
  EXPECT_EQ(r.str(), "omgidl");
  EXPECT_EQ(r.str(), kIdl);  // uint32 length-prefixed bytes
  EXPECT_EQ(r.pos, 9 + slen);
  const std::size_t channel_at = r.pos;
  const std::uint64_t chlen = r.record(0x04);
  EXPECT_EQ(r.u16(), 1u);  // id
  EXPECT_EQ(r.u16(), 1u);  // schema_id
  EXPECT_EQ(r.str(), "arm3r/pose");
  EXPECT_EQ(r.str(), "cdr");
  EXPECT_EQ(r.u32(), 4u + 1 + 4 + 1);
  EXPECT_EQ(r.str(), "k");
  EXPECT_EQ(r.str(), "v");
  EXPECT_EQ(r.pos, channel_at + 9 + chlen);
  const std::size_t message_at = r.pos;
  EXPECT_EQ(r.record(0x05), 2u + 4 + 8 + 8 + 3);
  EXPECT_EQ(r.u16(), 1u);
  EXPECT_EQ(r.u32(), 7u);
  EXPECT_EQ(r.u64(), 100u);
  EXPECT_EQ(r.u64(), 90u);
  EXPECT_EQ(r.take(3), (Bytes{std::byte{1}, std::byte{2}, std::byte{3}}));
  EXPECT_EQ(r.pos, records.size());

  // MessageIndex for channel 1: (log_time, offset in the uncompressed chunk).
  const std::size_t mi_offset = w.pos;
  const std::uint64_t milen = w.record(0x07);
  EXPECT_EQ(milen, 2u + 4 + 16);
  EXPECT_EQ(w.u16(), 1u);
  EXPECT_EQ(w.u32(), 16u);
  EXPECT_EQ(w.u64(), 100u);
  EXPECT_EQ(w.u64(), message_at);

  // DataEnd: CRC of everything before it, magic included.
  const std::size_t data_end_offset = w.pos;
  EXPECT_EQ(w.record(0x0F), 4u);
  EXPECT_EQ(w.u32(), crc32(span_of(f, 0, data_end_offset)));

  // Summary, grouped by opcode.
  const std::size_t summary_start = w.pos;
  std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
  auto group_begin = [&] { return w.pos; };
  std::size_t g = group_begin();
  w.pos += w.record(0x03);  // Schema copy
  groups.emplace_back(0x03, g, w.pos - g);
  g = group_begin();
  w.pos += w.record(0x04);  // Channel copy
  groups.emplace_back(0x04, g, w.pos - g);
  g = group_begin();
  w.record(0x0B);          // Statistics
  EXPECT_EQ(w.u64(), 1u);  // message_count
  EXPECT_EQ(w.u16(), 1u);  // schema_count
  EXPECT_EQ(w.u32(), 1u);  // channel_count
  EXPECT_EQ(w.u32(), 0u);  // attachment_count
  EXPECT_EQ(w.u32(), 1u);  // metadata_count
  EXPECT_EQ(w.u32(), 1u);  // chunk_count
  EXPECT_EQ(w.u64(), 100u);
  EXPECT_EQ(w.u64(), 100u);
  EXPECT_EQ(w.u32(), 10u);  // channel_message_counts: one u16 -> u64 entry
  EXPECT_EQ(w.u16(), 1u);
  EXPECT_EQ(w.u64(), 1u);
  groups.emplace_back(0x0B, g, w.pos - g);
  g = group_begin();
  w.record(0x0D);  // MetadataIndex
  EXPECT_EQ(w.u64(), metadata_offset);
  EXPECT_EQ(w.u64(), 9 + mlen);
  EXPECT_EQ(w.str(), "run");
  groups.emplace_back(0x0D, g, w.pos - g);
  g = group_begin();
  w.record(0x08);  // ChunkIndex
  EXPECT_EQ(w.u64(), 100u);
  EXPECT_EQ(w.u64(), 100u);
  EXPECT_EQ(w.u64(), chunk_offset);
  EXPECT_EQ(w.u64(), 9 + clen);
  EXPECT_EQ(w.u32(), 10u);
  EXPECT_EQ(w.u16(), 1u);
  EXPECT_EQ(w.u64(), mi_offset);
  EXPECT_EQ(w.u64(), 9 + milen);  // message_index_length
  EXPECT_EQ(w.str(), zstd ? "zstd" : "");
  EXPECT_EQ(w.u64(), csize);
  EXPECT_EQ(w.u64(), usize);
  groups.emplace_back(0x08, g, w.pos - g);

  // SummaryOffset per group.
  const std::size_t summary_offset_start = w.pos;
  for (const auto& [op, start, length] : groups) {
    EXPECT_EQ(w.record(0x0E), 17u);
    EXPECT_EQ(w.u8(), op);
    EXPECT_EQ(w.u64(), start);
    EXPECT_EQ(w.u64(), length);
  }

  // Footer and closing magic.
  const std::size_t footer_offset = w.pos;
  EXPECT_EQ(footer_offset, f.size() - 37);
  EXPECT_EQ(w.record(0x02), 20u);
  EXPECT_EQ(w.u64(), summary_start);
  EXPECT_EQ(w.u64(), summary_offset_start);
  EXPECT_EQ(w.u32(), crc32(span_of(f, summary_start, footer_offset + 9 + 16)));
  EXPECT_EQ(w.take(8), magic);
  EXPECT_EQ(w.pos, f.size());
}

TEST(LogMcapLayout, UncompressedFileMatchesTheSpecificationByteForByte) {
  check_layout(write_one(Compression::none), false);
}

TEST(LogMcapLayout, ZstdChunkIsAStandardZstdFrame) {
  check_layout(write_one(Compression::zstd), true);
}

TEST(LogMcapLayout, ReaderAcceptsAHandMadeFileWithUnknownOpcodesAndNoSummary) {
  using testing::Raw;
  // Top-level Schema/Channel/Message (unchunked), an application record
  // (0x80) at top level and inside a chunk, CRCs 0 (= not available).
  Raw f;
  f.magic();
  Raw h;
  h.str("x-test");
  h.str("hand made");
  f.record(0x01, h);
  Raw s;
  s.u16(5);
  s.str("demo::Pose");
  s.str("omgidl");
  s.str(kIdl);
  f.record(0x03, s);
  Raw c;
  c.u16(9);
  c.u16(5);
  c.str("t");
  c.str("cdr");
  c.u32(0);
  f.record(0x04, c);
  Raw ext;
  ext.u32(0xDEADBEEF);
  f.record(0x80, ext);
  Raw m;
  m.u16(9);
  m.u32(1);
  m.u64(50);
  m.u64(49);
  m.u8(0xAA);
  f.record(0x05, m);
  Raw inner;
  inner.record(0x80, ext);
  Raw m2;
  m2.u16(9);
  m2.u32(2);
  m2.u64(40);
  m2.u64(40);
  inner.record(0x05, m2);
  Raw k;
  k.u64(40);
  k.u64(40);
  k.u64(inner.b.size());
  k.u32(0);
  k.str("");
  k.u64(inner.b.size());
  k.raw(inner.b);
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

  McapReader r;
  r.open_memory(f.b);
  EXPECT_FALSE(r.has_summary());
  EXPECT_EQ(r.header().profile, "x-test");
  ASSERT_NE(r.channel(9), nullptr);
  EXPECT_EQ(r.channel(9)->schema_id, 5);
  ASSERT_NE(r.schema(5), nullptr);
  EXPECT_EQ(r.schema(5)->data_as_text(), kIdl);
  EXPECT_EQ(r.statistics().message_count, 2u);
  EXPECT_EQ(r.statistics().message_start_time, 40u);
  EXPECT_EQ(r.statistics().chunk_count, 1u);
  std::vector<std::uint32_t> file_order;
  r.for_each_message([&](const MessageView& v) { file_order.push_back(v.sequence); });
  EXPECT_EQ(file_order, (std::vector<std::uint32_t>{1, 2}));
  std::vector<std::uint32_t> time_order;
  r.for_each_message_in_log_time_order(
      [&](const MessageView& v) { time_order.push_back(v.sequence); });
  EXPECT_EQ(time_order, (std::vector<std::uint32_t>{2, 1}));
  EXPECT_NO_THROW(r.verify());
}

}  // namespace
}  // namespace armstack::log
