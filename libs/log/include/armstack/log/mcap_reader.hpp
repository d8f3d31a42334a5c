#pragma once
// McapReader: opens an MCAP file, exposes its summary (schemas, channels,
// statistics, metadata, chunk indexes) and iterates its messages.
//
// open() checks the magic and Header. When the file ends with a Footer that
// points at a summary section, the summary is read from there (its CRC is
// checked); otherwise the data section is scanned once and the same
// information is computed from it. A file without Footer (the writer was
// killed) is rejected with ErrorKind::truncated and the offset where it ends:
// run recover() (recover.hpp) on it.
//
// Bad input never crashes the reader and never makes it allocate more than
// the file could hold: every length is checked against what remains of the
// file or the record before anything is allocated, and a zstd chunk's
// uncompressed size is checked against the compressed size (zstd expands at
// most ~32768x) and ReaderOptions::max_chunk_size. Unknown opcodes are
// skipped, as the specification requires. Errors: LogError (error.hpp) whose
// text and offset() name the byte offset and what was expected there.
//
// A reader is not thread-safe; use one per thread.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "armstack/log/records.hpp"

namespace armstack::log {

struct ReaderOptions {
  // Largest uncompressed chunk accepted; a bigger one is an error, not an
  // allocation.
  std::uint64_t max_chunk_size = std::uint64_t{1} << 32;
  // Check each chunk's uncompressed_crc when decoding it.
  bool check_crcs = true;
};

using MessageCallback = std::function<void(const MessageView&)>;

// What verify() found in the data section.
struct VerifyResult {
  Statistics statistics;  // recomputed from the data section
  std::uint64_t data_section_crc = 0;
  bool has_summary = false;
};

class McapReader {
 public:
  McapReader();
  explicit McapReader(const std::string& path, const ReaderOptions& options = {});
  ~McapReader();
  McapReader(McapReader&&) noexcept;
  McapReader& operator=(McapReader&&) noexcept;
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  void open(const std::string& path, const ReaderOptions& options = {});
  // Reads a copy of `bytes` (tests, fuzzing); `name` is used in error texts.
  void open_memory(std::vector<std::byte> bytes, const ReaderOptions& options = {},
                   const std::string& name = "<memory>");
  bool is_open() const noexcept;

  const std::string& path() const;
  std::uint64_t file_size() const;
  const Header& header() const;
  // True when the information below came from a summary section, false when
  // it was computed by scanning the data section.
  bool has_summary() const;
  const std::map<std::uint16_t, Schema>& schemas() const;
  const std::map<std::uint16_t, Channel>& channels() const;
  const Schema* schema(std::uint16_t id) const;    // nullptr if unknown
  const Channel* channel(std::uint16_t id) const;  // nullptr if unknown
  const Statistics& statistics() const;
  const std::vector<Metadata>& metadata() const;
  const std::vector<MetadataIndex>& metadata_indexes() const;
  const std::vector<ChunkIndex>& chunk_indexes() const;  // in file order

  // Every message in file order (chunks decoded in turn, messages in the
  // order they were written).
  void for_each_message(const MessageCallback& callback) const;
  // Every message ordered by log_time (ties in file order). Holds only the
  // chunks whose time ranges overlap in memory at once.
  void for_each_message_in_log_time_order(const MessageCallback& callback) const;

  // Reads the whole file and checks everything the specification lets one
  // check: data section CRC, chunk CRCs, record framing, ids defined before
  // use and never redefined differently, message indexes against the
  // messages, and the summary (statistics, chunk indexes, schemas, channels,
  // metadata indexes) against the data section. Throws LogError on the first
  // problem.
  VerifyResult verify() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armstack::log
