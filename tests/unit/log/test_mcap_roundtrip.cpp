// Writer -> reader round trips: messages, schemas, channels, metadata,
// statistics and chunk indexes, with zstd and uncompressed chunks.
#include <gtest/gtest.h>

#include <algorithm>

#include "armstack/log/error.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/mcap_writer.hpp"
#include "log_test_util.hpp"

namespace armstack::log {
namespace {

using testing::Bytes;
using testing::Msg;

// Many messages over 4 channels with a 4 KiB chunk size (dozens of chunks),
// payload sizes 0..300 bytes, log times interleaved out of order.
struct Recording {
  std::vector<Msg> messages;
  std::map<std::uint16_t, std::uint64_t> per_channel;
};

Recording write_recording(McapWriter& w, int n) {
  Recording rec;
  const auto pose = w.add_schema("demo::Pose", "omgidl", std::string_view(testing::kIdlA));
  const auto status = w.add_schema("demo::Status", "omgidl", std::string_view(testing::kIdlB));
  const std::uint16_t channels[] = {
      w.add_channel(pose, "arm3r/pose", "cdr", {{"qos", "reliable"}, {"type", "demo::Pose"}}),
      w.add_channel(status, "arm3r/status", "cdr"), w.add_channel(pose, "five_bar/pose", "cdr"),
      w.add_channel(0, "raw/bytes", "x-raw"),  // no schema
  };
  std::mt19937 rng(42);
  for (int i = 0; i < n; ++i) {
    Msg m;
    m.channel_id = channels[i % 4];
    m.sequence = static_cast<std::uint32_t>(i);
    // Per-channel clocks a little out of step, so file order != log_time order.
    m.log_time = 1'000'000ull * static_cast<std::uint64_t>(i) + 300'000ull * (i % 4);
    m.publish_time = m.log_time - 17;
    m.data.resize(rng() % 301);
    for (auto& b : m.data) b = static_cast<std::byte>(rng() % 7);
    w.write_message(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
    ++rec.per_channel[m.channel_id];
    rec.messages.push_back(std::move(m));
  }
  return rec;
}

class LogMcapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(LogMcapRoundTrip, ManyMessagesSeveralChunksReadBackExactly) {
  testing::TempDir dir;
  const std::string path = dir.file("rec.mcap");
  WriterOptions o;
  o.chunk_size = 4096;
  o.compression = GetParam();
  McapWriter w;
  w.open(path, o);
  const Recording rec = write_recording(w, 3000);
  w.write_metadata("session", {{"robot", "arm3r"}, {"git", "abc123"}});
  w.close();
  const WriterStats ws = w.stats();
  EXPECT_EQ(ws.messages, 3000u);
  EXPECT_GT(ws.chunks, 20u);
  EXPECT_EQ(ws.buffered_bytes, 0u);
  EXPECT_EQ(ws.bytes_written, std::filesystem::file_size(path));
  if (GetParam() != Compression::none) {
    EXPECT_LT(ws.compressed_bytes, ws.uncompressed_bytes);
  } else {
    EXPECT_EQ(ws.compressed_bytes, ws.uncompressed_bytes);
  }

  McapReader r(path);
  EXPECT_TRUE(r.has_summary());
  EXPECT_EQ(r.header().library, default_library());
  EXPECT_EQ(r.header().profile, "");
  ASSERT_EQ(r.schemas().size(), 2u);
  EXPECT_EQ(r.schema(1)->name, "demo::Pose");
  EXPECT_EQ(r.schema(1)->encoding, "omgidl");
  EXPECT_EQ(r.schema(1)->data_as_text(), testing::kIdlA);
  EXPECT_EQ(r.schema(2)->data_as_text(), testing::kIdlB);
  ASSERT_EQ(r.channels().size(), 4u);
  EXPECT_EQ(r.channel(1)->topic, "arm3r/pose");
  EXPECT_EQ(r.channel(1)->message_encoding, "cdr");
  EXPECT_EQ(r.channel(1)->metadata.at("type"), "demo::Pose");
  EXPECT_EQ(r.channel(4)->schema_id, 0);
  EXPECT_EQ(r.channel(4)->message_encoding, "x-raw");

  EXPECT_EQ(testing::read_all(r), rec.messages);

  const Statistics& s = r.statistics();
  EXPECT_EQ(s.message_count, 3000u);
  EXPECT_EQ(s.schema_count, 2u);
  EXPECT_EQ(s.channel_count, 4u);
  EXPECT_EQ(s.metadata_count, 1u);
  EXPECT_EQ(s.attachment_count, 0u);
  EXPECT_EQ(s.chunk_count, ws.chunks);
  EXPECT_EQ(s.channel_message_counts, rec.per_channel);
  const auto [lo, hi] =
      std::minmax_element(rec.messages.begin(), rec.messages.end(),
                          [](const Msg& a, const Msg& b) { return a.log_time < b.log_time; });
  EXPECT_EQ(s.message_start_time, lo->log_time);
  EXPECT_EQ(s.message_end_time, hi->log_time);

  ASSERT_EQ(r.chunk_indexes().size(), ws.chunks);
  std::uint64_t compressed = 0;
  std::uint64_t uncompressed = 0;
  for (const ChunkIndex& c : r.chunk_indexes()) {
    EXPECT_EQ(c.compression, GetParam() == Compression::none ? "" : to_string(GetParam()));
    EXPECT_LE(c.message_start_time, c.message_end_time);
    EXPECT_FALSE(c.message_index_offsets.empty());
    compressed += c.compressed_size;
    uncompressed += c.uncompressed_size;
  }
  EXPECT_EQ(compressed, ws.compressed_bytes);
  EXPECT_EQ(uncompressed, ws.uncompressed_bytes);

  const VerifyResult v = r.verify();
  EXPECT_TRUE(v.has_summary);
  EXPECT_EQ(v.statistics, s);
}

TEST_P(LogMcapRoundTrip, LogTimeOrderIsSortedAndComplete) {
  Bytes file;
  WriterOptions o;
  o.chunk_size = 2048;
  o.compression = GetParam();
  McapWriter w;
  w.open_memory(file, o);
  Recording rec = write_recording(w, 1500);
  w.close();
  McapReader r;
  r.open_memory(file);
  std::vector<Msg> got;
  r.for_each_message_in_log_time_order(
      [&](const MessageView& m) { got.push_back(testing::to_msg(m)); });
  std::vector<Msg> expected = rec.messages;
  std::stable_sort(expected.begin(), expected.end(),
                   [](const Msg& a, const Msg& b) { return a.log_time < b.log_time; });
  EXPECT_EQ(got, expected);
}

TEST_P(LogMcapRoundTrip, MetadataRecordsRoundTrip) {
  Bytes file;
  WriterOptions o;
  o.compression = GetParam();
  McapWriter w;
  w.open_memory(file, o);
  const auto ch = w.add_channel(0, "t", "cdr");
  w.write_metadata("robot", {{"name", "arm3r"}, {"dof", "3"}});
  w.write_message(ch, 0, 10, 10, std::span<const std::byte>{});
  w.write_metadata("empty", {});
  w.write_metadata("unicode", {{"note", "bras robotique \xC3\xA9"}, {"", "empty key"}});
  w.close();

  McapReader r;
  r.open_memory(file);
  const std::vector<Metadata> expected = {
      {"robot", {{"name", "arm3r"}, {"dof", "3"}}},
      {"empty", {}},
      {"unicode", {{"note", "bras robotique \xC3\xA9"}, {"", "empty key"}}},
  };
  EXPECT_EQ(r.metadata(), expected);
  ASSERT_EQ(r.metadata_indexes().size(), 3u);
  EXPECT_EQ(r.metadata_indexes()[1].name, "empty");
  EXPECT_EQ(r.statistics().metadata_count, 3u);
  EXPECT_NO_THROW(r.verify());
}

INSTANTIATE_TEST_SUITE_P(Compression, LogMcapRoundTrip,
                         ::testing::Values(Compression::zstd, Compression::lz4, Compression::none),
                         [](const auto& p) { return std::string(to_string(p.param)); });

// A damaged lz4 chunk is refused with the chunk named, never decoded wrong.
TEST(LogMcapReader, DamagedLz4ChunkIsRefused) {
  Bytes file;
  McapWriter w;
  WriterOptions o;
  o.compression = Compression::lz4;
  w.open_memory(file, o);
  write_recording(w, 200);
  w.close();
  const auto verify = [](const Bytes& bytes) {
    McapReader r;
    r.open_memory(bytes);
    return r.verify();
  };
  EXPECT_NO_THROW(verify(file));
  // The lz4 frame's magic number (04 22 4D 18) starts each chunk's records.
  const std::array<std::byte, 4> magic{std::byte{0x04}, std::byte{0x22}, std::byte{0x4D},
                                       std::byte{0x18}};
  const auto at = std::search(file.begin(), file.end(), magic.begin(), magic.end());
  ASSERT_NE(at, file.end());
  for (auto it = at + 16; it != at + 64 && it != file.end(); ++it) *it = ~*it;
  try {
    verify(file);
    ADD_FAILURE() << "a damaged lz4 chunk verified";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("chunk"), std::string::npos) << e.what();
  }
}

TEST(LogMcapWriter, EmptyFileIsValid) {
  Bytes file;
  {
    McapWriter w;
    w.open_memory(file);
  }  // the destructor closes
  McapReader r;
  r.open_memory(file);
  EXPECT_TRUE(r.has_summary());
  EXPECT_EQ(r.statistics(), Statistics{});
  EXPECT_TRUE(r.chunk_indexes().empty());
  EXPECT_TRUE(testing::read_all(r).empty());
  EXPECT_NO_THROW(r.verify());
}

TEST(LogMcapWriter, UnusedSchemasAndChannelsStillReachTheDataSection) {
  Bytes file;
  McapWriter w;
  w.open_memory(file);
  const auto a = w.add_schema("A", "omgidl", std::string_view("struct A { long x; };"));
  w.add_schema("Unused", "omgidl", std::string_view("struct U { long y; };"));
  const auto used = w.add_channel(a, "used", "cdr");
  w.add_channel(a, "idle", "cdr");
  const std::uint8_t one[] = {1};
  w.write_message(used, 0, 5, 5, std::span<const std::uint8_t>(one));
  w.close();
  McapReader r;
  r.open_memory(file);
  EXPECT_EQ(r.channels().size(), 2u);
  EXPECT_EQ(r.schemas().size(), 2u);
  const VerifyResult v = r.verify();  // checks the summary copies against the data section
  EXPECT_EQ(v.statistics.channel_count, 2u);
  EXPECT_EQ(v.statistics.schema_count, 2u);
}

TEST(LogMcapWriter, IdenticalSchemasAndChannelsAreDeduplicated) {
  Bytes file;
  McapWriter w;
  w.open_memory(file);
  const auto a = w.add_schema("A", "omgidl", std::string_view("struct A {};"));
  EXPECT_EQ(w.add_schema("A", "omgidl", std::string_view("struct A {};")), a);
  const auto b = w.add_schema("A", "omgidl", std::string_view("struct A { long x; };"));
  EXPECT_NE(a, b);
  const auto c = w.add_channel(a, "t", "cdr", {{"k", "v"}});
  EXPECT_EQ(w.add_channel(a, "t", "cdr", {{"k", "v"}}), c);
  EXPECT_NE(w.add_channel(a, "t", "cdr", {{"k", "w"}}), c);
  EXPECT_NE(w.add_channel(b, "t", "cdr", {{"k", "v"}}), c);
}

TEST(LogMcapWriter, MessageLargerThanTheChunkSizeGetsItsOwnChunk) {
  Bytes file;
  WriterOptions o;
  o.chunk_size = 1000;
  McapWriter w;
  w.open_memory(file, o);
  const auto ch = w.add_channel(0, "big", "cdr");
  Bytes big(50'000, std::byte{0x5A});
  const Bytes small(10, std::byte{1});
  w.write_message(ch, 0, 1, 1, small);
  w.write_message(ch, 1, 2, 2, big);
  w.write_message(ch, 2, 3, 3, small);
  w.close();
  McapReader r;
  r.open_memory(file);
  EXPECT_EQ(r.chunk_indexes().size(), 2u);  // {small, big} then {small}
  const auto msgs = testing::read_all(r);
  ASSERT_EQ(msgs.size(), 3u);
  EXPECT_EQ(msgs[1].data, big);
  EXPECT_NO_THROW(r.verify());
}

TEST(LogMcapWriter, RepeatSchemasPerChunkMakesEveryChunkSelfContained) {
  const auto write = [](bool repeat) {
    WriterOptions o = testing::uncompressed();
    o.repeat_schemas_per_chunk = repeat;
    return testing::make_sample(o, 4, 6).bytes;
  };
  const Bytes once = write(false);
  const Bytes every = write(true);
  EXPECT_GT(every.size(), once.size());
  for (const Bytes& f : {once, every}) {
    McapReader r;
    r.open_memory(f);
    EXPECT_EQ(r.statistics().message_count, 24u);
    EXPECT_NO_THROW(r.verify());
  }
}

TEST(LogMcapWriter, MisuseIsReportedClearly) {
  Bytes file;
  McapWriter w;
  EXPECT_THROW(w.add_channel(0, "t", "cdr"), LogError);  // not open
  w.open_memory(file);
  try {
    w.write_message(7, 0, 0, 0, std::span<const std::byte>{});
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::usage);
    EXPECT_NE(std::string(e.what()).find("channel id 7"), std::string::npos) << e.what();
  }
  try {
    w.add_channel(3, "t", "cdr");
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::usage);
    EXPECT_NE(std::string(e.what()).find("schema id 3"), std::string::npos) << e.what();
  }
  w.close();
  w.close();  // idempotent
  EXPECT_FALSE(w.is_open());
  EXPECT_THROW(w.write_metadata("x", {}), LogError);
  McapReader r;
  r.open_memory(file);
  EXPECT_NO_THROW(r.verify());
}

TEST(LogMcapWriter, OpenFailureNamesThePath) {
  McapWriter w;
  try {
    w.open("/nonexistent-dir-armstack/x.mcap");
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-armstack/x.mcap"), std::string::npos);
  }
}

TEST(LogMcapWriter, MoveKeepsWriting) {
  testing::TempDir dir;
  const std::string path = dir.file("moved.mcap");
  McapWriter a;
  a.open(path);
  const auto ch = a.add_channel(0, "t", "cdr");
  McapWriter b = std::move(a);
  const Bytes d(3, std::byte{9});
  b.write_message(ch, 1, 2, 3, d);
  b.close();
  McapReader r(path);
  EXPECT_EQ(r.statistics().message_count, 1u);
}

}  // namespace
}  // namespace armstack::log
