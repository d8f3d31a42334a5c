#pragma once
// McapWriter: writes an MCAP file with zstd, lz4 (or uncompressed) chunks, a
// message index after every chunk and a full summary section (schemas,
// channels, statistics, metadata index, chunk indexes, summary offsets).
//
// Layout written:
//   magic, Header
//   per chunk: Chunk{ [Schema] [Channel] Message... }, MessageIndex per channel
//   Metadata records (top level, written when write_metadata is called)
//   at close: Schema/Channel records never used by a message (top level),
//             DataEnd, summary, SummaryOffsets, Footer, magic
// A Schema and its Channel go into the chunk that holds the channel's first
// message (every chunk with repeat_schemas_per_chunk), before that message.
//
// Crash behaviour: the header, every finished chunk with its message indexes,
// and every metadata record is handed to the kernel with one write() and
// never buffered in user space, so a SIGKILLed process leaves all complete
// chunks on disk and loses only the open chunk; `recover` (recover.hpp) then
// rebuilds the summary. With sync_chunks each chunk is also fdatasync'ed,
// which extends the guarantee to power loss at the cost of a disk flush.
//
// Not thread-safe: serialize calls from several threads yourself.
// Errors: LogError (error.hpp). After an I/O error the writer is failed: every
// later call throws, and close() only closes the descriptor (the file keeps
// what reached the disk and can be recovered).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "armstack/log/records.hpp"

namespace armstack::log {

// Chunk compression: MCAP's standard "zstd", "lz4" (the LZ4 frame format)
// or none. LZ4 costs far less CPU per byte and compresses less.
enum class Compression { none, zstd, lz4 };
// "none", "zstd", "lz4" (as a command line spells them; the file says "" for none).
std::string_view to_string(Compression compression);
// The compression a name spells, or nullopt.
std::optional<Compression> compression_named(std::string_view name);

// "armstack <project version>", the default Header.library.
std::string default_library();

struct WriterOptions {
  // A chunk is finished once its uncompressed records reach this size. A
  // message larger than this gets a chunk of its own.
  std::uint64_t chunk_size = std::uint64_t{1} << 20;  // 1 MiB
  // lz4 by measurement (bench_record, README "bench/record"): at 16 KiB
  // samples the recorder keeps up with a raw reader far better with lz4
  // than with zstd; at 64 B and 1 KiB the three are within noise.
  Compression compression = Compression::lz4;
  int zstd_level = 1;   // 1 (fast) .. 19; negative levels are zstd's "fast" modes
  std::string profile;  // Header.profile; "" = no well-known profile
  std::string library = default_library();
  bool sync_chunks = false;  // fdatasync after every chunk and at close
  // Repeat the Schema and Channel records in every chunk that uses them, so
  // each chunk decodes on its own even when an earlier chunk is lost.
  bool repeat_schemas_per_chunk = false;
};

struct WriterStats {
  std::uint64_t messages = 0;            // write_message calls accepted
  std::uint64_t chunks = 0;              // chunks written to the file
  std::uint64_t bytes_written = 0;       // bytes handed to the file so far
  std::uint64_t uncompressed_bytes = 0;  // records in written chunks, before compression
  std::uint64_t compressed_bytes = 0;    // the same after compression
  std::uint64_t buffered_bytes = 0;      // records in the open chunk (lost on a crash)
};

class McapWriter {
 public:
  McapWriter();
  // Closes (see close()); errors in the destructor are swallowed, so call
  // close() yourself to see them.
  ~McapWriter();
  McapWriter(McapWriter&&) noexcept;
  McapWriter& operator=(McapWriter&&) noexcept;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates (truncates) `path` and writes the magic and Header.
  void open(const std::string& path, const WriterOptions& options = {});
  // Writes into `out` instead of a file (tests, fuzzing); `out` must outlive
  // the writer and is cleared first.
  void open_memory(std::vector<std::byte>& out, const WriterOptions& options = {});
  bool is_open() const noexcept;

  // Registers a schema; returns its id (1, 2, ...). An identical schema
  // (name, encoding, data) registered before returns the earlier id.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::byte> data);
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);

  // Registers a channel on `schema_id` (0 = no schema); returns its id (1, 2,
  // ...). An identical channel registered before returns the earlier id.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, const StringMap& metadata = {});

  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, std::span<const std::byte> data);
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, std::span<const std::uint8_t> data);

  // Writes a Metadata record at once (top level, outside any chunk).
  void write_metadata(std::string_view name, const StringMap& metadata);

  // Finishes the open chunk now (no-op when it is empty), e.g. on a timer so
  // a quiet recording does not keep data in memory for long.
  void flush_chunk();

  // Writes the last chunk, DataEnd, summary, Footer and magic, and closes the
  // file. Idempotent; a no-op when not open.
  void close();

  WriterStats stats() const;
  const std::string& path() const noexcept;  // "" when not open; "<memory>" for open_memory

 private:
  struct Impl;
  Impl& impl();  // throws LogError(usage) on a moved-from writer
  std::unique_ptr<Impl> impl_;
};

}  // namespace armstack::log
