// recover(): killed writers, complete files, corrupt chunks, garbage tails.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "armstack/log/error.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/mcap_writer.hpp"
#include "armstack/log/recover.hpp"
#include "log_test_util.hpp"

namespace armstack::log {
namespace {

using testing::Bytes;
using testing::Msg;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Message i of the killed writers, a pure function of i so the parent knows
// what the child wrote.
Msg nth_message(std::uint32_t i, std::uint16_t channel_base) {
  Msg m;
  m.channel_id = static_cast<std::uint16_t>(channel_base + i % 2);
  m.sequence = i;
  m.log_time = 1000ull * i + 5;
  m.publish_time = 1000ull * i;
  m.data.resize(20 + i % 37);
  for (std::size_t k = 0; k < m.data.size(); ++k) m.data[k] = static_cast<std::byte>(i + k);
  return m;
}

void write_nth(McapWriter& w, std::uint32_t i, std::uint16_t channel_base) {
  const Msg m = nth_message(i, channel_base);
  w.write_message(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
}

// Runs `child` in a forked process that then SIGKILLs itself (or is killed
// by `parent_wait`), and checks it died of SIGKILL.
template <class Child, class ParentWait>
void run_and_kill(Child child, ParentWait parent_wait) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      child();
    } catch (...) {
      ::_exit(2);
    }
    ::raise(SIGKILL);
    ::_exit(3);
  }
  parent_wait(pid);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
}

TEST(LogMcapRecover, SigkilledWriterLosesOnlyItsOpenChunk) {
  testing::TempDir dir;
  const std::string path = dir.file("killed.mcap");
  run_and_kill(
      [&] {
        McapWriter w;
        WriterOptions o;
        o.chunk_size = 1 << 20;  // chunks end only at flush_chunk()
        w.open(path, o);
        const auto s = w.add_schema("demo::Pose", "omgidl", std::string_view(testing::kIdlA));
        w.add_channel(s, "a", "cdr");
        w.add_channel(s, "b", "cdr");
        std::uint32_t i = 0;
        for (int c = 0; c < 5; ++c) {
          for (int k = 0; k < 50; ++k) write_nth(w, i++, 1);
          w.flush_chunk();
          if (c == 2) w.write_metadata("run", {{"robot", "arm3r"}});
        }
        for (int k = 0; k < 10; ++k) write_nth(w, i++, 1);  // the open chunk, lost
        ::raise(SIGKILL);  // before ~McapWriter could close the file
      },
      [](pid_t) {});

  std::string what;
  ErrorKind kind{};
  try {
    McapReader r(path);
  } catch (const LogError& e) {
    what = e.what();
    kind = e.kind();
  }
  EXPECT_EQ(kind, ErrorKind::truncated) << what;
  EXPECT_TRUE(contains(what, "run recover")) << what;

  const std::string out = dir.file("recovered.mcap");
  const RecoverReport rep = recover(path, out);
  EXPECT_EQ(rep.chunks_kept, 5u) << rep.describe();
  EXPECT_EQ(rep.messages_kept, 250u);
  EXPECT_EQ(rep.metadata_kept, 1u);
  EXPECT_EQ(rep.schemas_kept, 1u);
  EXPECT_EQ(rep.channels_kept, 2u);
  EXPECT_EQ(rep.chunks_dropped, 0u);
  EXPECT_FALSE(rep.input_complete);
  EXPECT_EQ(rep.valid_end_offset, std::filesystem::file_size(path));  // killed between writes
  EXPECT_EQ(rep.tail_bytes_dropped, 0u);
  EXPECT_EQ(rep.output_size, std::filesystem::file_size(out));

  McapReader r(out);
  EXPECT_TRUE(r.has_summary());
  const VerifyResult v = r.verify();
  EXPECT_EQ(v.statistics.message_count, 250u);
  EXPECT_EQ(r.statistics().chunk_count, 5u);
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].metadata.at("robot"), "arm3r");
  const auto got = testing::read_all(r);
  ASSERT_EQ(got.size(), 250u);
  for (std::uint32_t i = 0; i < 250; ++i) EXPECT_EQ(got[i], nth_message(i, 1)) << i;
}

TEST(LogMcapRecover, WriterKilledAtAnArbitraryMomentKeepsEveryCompleteChunk) {
  testing::TempDir dir;
  const std::string path = dir.file("busy.mcap");
  run_and_kill(
      [&] {
        McapWriter w;
        WriterOptions o;
        o.chunk_size = 2048;
        w.open(path, o);
        w.add_channel(0, "a", "cdr");
        w.add_channel(0, "b", "cdr");
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        for (std::uint32_t i = 0; std::chrono::steady_clock::now() < deadline; ++i) {
          write_nth(w, i, 1);
        }
        ::_exit(4);  // the parent did not kill us in time
      },
      [&](pid_t pid) {
        // Kill while it is writing, once it has written a fair amount.
        for (int k = 0; k < 2000; ++k) {
          std::error_code ec;
          if (std::filesystem::file_size(path, ec) > 200'000 && !ec) break;
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        ::kill(pid, SIGKILL);
      });

  const std::string out = dir.file("busy-recovered.mcap");
  const RecoverReport rep = recover(path, out);
  EXPECT_GT(rep.chunks_kept, 10u) << rep.describe();
  EXPECT_EQ(rep.chunks_dropped, 0u) << rep.describe();
  McapReader r(out);
  r.verify();
  const auto got = testing::read_all(r);
  EXPECT_EQ(got.size(), rep.messages_kept);
  for (std::uint32_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i], nth_message(i, 1)) << "message " << i << " is not what the writer wrote";
  }
}

TEST(LogMcapRecover, CompleteFileIsRewrittenWithTheSameContent) {
  WriterOptions o;
  o.chunk_size = 1024;
  const testing::Sample s = testing::make_sample(o, 6, 20, 100);
  Bytes out;
  const RecoverReport rep = recover_buffer(s.bytes, out);
  EXPECT_TRUE(rep.input_complete);
  EXPECT_EQ(rep.tail_bytes_dropped, 0u);
  EXPECT_EQ(rep.messages_kept, s.messages.size());
  EXPECT_EQ(rep.records_dropped, 0u);
  McapReader a;
  a.open_memory(s.bytes);
  McapReader b;
  b.open_memory(out);
  b.verify();
  EXPECT_EQ(testing::read_all(b), s.messages);
  EXPECT_EQ(b.statistics(), a.statistics());
  EXPECT_EQ(b.schemas(), a.schemas());
  EXPECT_EQ(b.channels(), a.channels());
  EXPECT_EQ(b.chunk_indexes(), a.chunk_indexes());  // same bytes at the same offsets
  EXPECT_EQ(out, s.bytes);                          // indeed byte-identical
}

TEST(LogMcapRecover, InPlaceRecoveryLeavesNoTemporaryFiles) {
  testing::TempDir dir;
  const std::string path = dir.file("inplace.mcap");
  testing::Sample s = testing::make_sample({}, 3, 10);
  McapReader full;
  full.open_memory(s.bytes);
  const ChunkIndex& last = full.chunk_indexes().back();
  // Cut in the middle of the last chunk.
  s.bytes.resize(last.chunk_start_offset + last.chunk_length / 2);
  testing::write_file(path, s.bytes);
  const RecoverReport rep = recover(path, path);
  EXPECT_EQ(rep.chunks_kept, 2u);
  EXPECT_EQ(rep.valid_end_offset, last.chunk_start_offset);
  EXPECT_EQ(rep.tail_bytes_dropped, last.chunk_length / 2);
  ASSERT_FALSE(rep.notes.empty());
  EXPECT_TRUE(contains(rep.notes.back(), "offset " + std::to_string(last.chunk_start_offset)))
      << rep.describe();
  EXPECT_TRUE(contains(rep.describe(), "offset " + std::to_string(last.chunk_start_offset)));
  McapReader r(path);
  EXPECT_EQ(r.verify().statistics.message_count, 20u);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

// A file without summary whose chunk `bad` has a flipped byte in its records.
Bytes killed_with_bad_chunk(const WriterOptions& o, std::size_t bad, std::uint64_t* bad_offset,
                            std::size_t* chunks) {
  const testing::Sample s = testing::make_sample(o, 5, 6);
  McapReader full;
  full.open_memory(s.bytes);
  const auto& ci = full.chunk_indexes();
  *chunks = ci.size();
  *bad_offset = ci[bad].chunk_start_offset;
  Bytes b(s.bytes.begin(),
          s.bytes.begin() +
              static_cast<std::ptrdiff_t>(ci.back().chunk_start_offset + ci.back().chunk_length));
  b[ci[bad].chunk_start_offset + ci[bad].chunk_length - 3] ^= std::byte{0x40};
  return b;
}

TEST(LogMcapRecover, CorruptChunkInTheMiddleIsDroppedAndTheRestKept) {
  std::uint64_t bad = 0;
  std::size_t chunks = 0;
  const Bytes in = killed_with_bad_chunk(testing::uncompressed(), 2, &bad, &chunks);
  Bytes out;
  const RecoverReport rep = recover_buffer(in, out);
  EXPECT_EQ(rep.chunks_dropped, 1u);
  EXPECT_EQ(rep.chunks_kept, chunks - 1);
  EXPECT_EQ(rep.messages_kept, (chunks - 1) * 6);
  ASSERT_EQ(rep.notes.size(), 1u) << rep.describe();
  EXPECT_TRUE(contains(rep.notes[0], "offset " + std::to_string(bad))) << rep.notes[0];
  EXPECT_TRUE(contains(rep.notes[0], "CRC")) << rep.notes[0];
  McapReader r;
  r.open_memory(out);
  EXPECT_EQ(r.verify().statistics.message_count, rep.messages_kept);
}

TEST(LogMcapRecover, LosingTheFirstChunkNeedsRepeatedSchemas) {
  std::uint64_t bad = 0;
  std::size_t chunks = 0;
  // Channels are defined in chunk 0 only: later chunks cannot be decoded.
  Bytes out;
  RecoverReport rep =
      recover_buffer(killed_with_bad_chunk(testing::uncompressed(), 0, &bad, &chunks), out);
  EXPECT_EQ(rep.chunks_kept, 0u) << rep.describe();
  EXPECT_EQ(rep.chunks_dropped, chunks);
  EXPECT_TRUE(contains(rep.notes.back(), "no earlier kept Channel")) << rep.describe();
  McapReader r;
  r.open_memory(out);
  r.verify();

  // With repeat_schemas_per_chunk every other chunk survives.
  WriterOptions o = testing::uncompressed();
  o.repeat_schemas_per_chunk = true;
  rep = recover_buffer(killed_with_bad_chunk(o, 0, &bad, &chunks), out);
  EXPECT_EQ(rep.chunks_kept, chunks - 1) << rep.describe();
  EXPECT_EQ(rep.chunks_dropped, 1u);
  McapReader r2;
  r2.open_memory(out);
  EXPECT_EQ(r2.verify().statistics.message_count, (chunks - 1) * 6);
}

TEST(LogMcapRecover, ZeroFilledTailIsDroppedAndReported) {
  testing::Sample s = testing::make_sample({}, 2, 4);
  McapReader full;
  full.open_memory(s.bytes);
  const ChunkIndex& last = full.chunk_indexes().back();
  const std::uint64_t end = last.chunk_start_offset + last.chunk_length + last.message_index_length;
  Bytes in(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(end));
  in.resize(in.size() + 4096);
  Bytes out;
  const RecoverReport rep = recover_buffer(in, out);
  EXPECT_EQ(rep.chunks_kept, 2u);
  EXPECT_EQ(rep.valid_end_offset, end);
  EXPECT_EQ(rep.tail_bytes_dropped, 4096u);
  ASSERT_FALSE(rep.notes.empty());
  EXPECT_TRUE(contains(rep.notes.back(), "opcode 0x00")) << rep.describe();
}

TEST(LogMcapRecover, NotMcapIsRefusedAndLeavesNothingBehind) {
  testing::TempDir dir;
  const std::string in = dir.file("junk.bin");
  testing::write_file(in, Bytes(1000, std::byte{7}));
  ErrorKind kind{};
  try {
    recover(in, dir.file("out.mcap"));
  } catch (const LogError& e) {
    kind = e.kind();
  }
  EXPECT_EQ(kind, ErrorKind::not_mcap);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(LogMcapRecover, HeaderOnlyFileBecomesAValidEmptyFile) {
  Bytes in;
  {
    McapWriter w;
    w.open_memory(in);
    // copy before close: magic + Header only
    Bytes snapshot = in;
    Bytes out;
    const RecoverReport rep = recover_buffer(snapshot, out);
    EXPECT_EQ(rep.messages_kept, 0u);
    McapReader r;
    r.open_memory(out);
    r.verify();
    EXPECT_EQ(r.header().library, default_library());
  }
}

}  // namespace
}  // namespace armstack::log
