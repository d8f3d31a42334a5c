// libFuzzer target for armstack::log: any input must either be rejected with
// a LogError or be read in full; recover() must turn any input that starts
// with the MCAP magic into a file that McapReader::verify() accepts, keeping
// exactly the messages it reports. Anything else (another exception type, a
// crash, a sanitizer report, a broken invariant) is a bug.
//
// Built as an executable only with clang and ARMSTACK_BUILD_FUZZERS=ON
// (tests/fuzz/fuzzers.cmake); test_log also compiles this file and calls the
// entry point over seeded mutations, so the suite always exercises it.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "armstack/log/error.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/recover.hpp"

namespace {

// Keep single allocations well under libFuzzer's default 2 GiB limit.
constexpr std::uint64_t kMaxChunk = std::uint64_t{64} << 20;

[[noreturn]] void invariant_broken(const char* what, const char* detail) {
  std::fprintf(stderr, "fuzz_mcap_reader: invariant broken: %s: %s\n", what, detail);
  std::abort();
}

volatile std::uint64_t g_sink;  // stops the reads being optimized away

void read_everything(const armstack::log::McapReader& reader) {
  std::uint64_t sink = 0;
  sink += reader.schemas().size() + reader.channels().size() + reader.metadata().size();
  sink += reader.chunk_indexes().size() + reader.statistics().message_count;
  reader.for_each_message([&](const armstack::log::MessageView& m) {
    sink += m.data.size() + m.channel_id;
    if (!m.data.empty()) sink += std::to_integer<unsigned>(m.data.front());
  });
  reader.for_each_message_in_log_time_order(
      [&](const armstack::log::MessageView& m) { sink += m.log_time; });
  (void)reader.verify();
  g_sink = sink;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armstack::log;
  const auto* first = reinterpret_cast<const std::byte*>(data);
  std::vector<std::byte> input(first, first + size);

  ReaderOptions options;
  options.max_chunk_size = kMaxChunk;
  try {
    McapReader reader;
    reader.open_memory(input, options, "<fuzz>");
    read_everything(reader);
  } catch (const LogError&) {  // rejecting bad input is fine
  }

  RecoverOptions recover_options;
  recover_options.max_chunk_size = kMaxChunk;
  std::vector<std::byte> recovered;
  RecoverReport report;
  try {
    report = recover_buffer(input, recovered, recover_options);
  } catch (const LogError& e) {
    if (e.kind() != ErrorKind::not_mcap) invariant_broken("recover threw", e.what());
    return 0;
  }
  try {
    McapReader again;
    again.open_memory(recovered, options, "<recovered>");
    const VerifyResult v = again.verify();
    if (v.statistics.message_count != report.messages_kept) {
      invariant_broken("recovered message count", "differs from the report");
    }
    std::uint64_t n = 0;
    again.for_each_message([&](const MessageView&) { ++n; });
    if (n != report.messages_kept) invariant_broken("recovered messages", "count differs");
  } catch (const LogError& e) {
    invariant_broken("recovered file rejected", e.what());
  }
  return 0;
}
