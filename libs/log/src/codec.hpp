#pragma once
// Serialization and parsing of every MCAP record this library handles. The
// field order follows the specification table of each record. Parsers take a
// Cursor over the record content (after opcode and length), read the fields
// the specification defines and ignore any bytes after them (records may be
// extended); they throw ParseFailure. Internal to armstack::log.

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "armstack/log/records.hpp"
#include "wire.hpp"

namespace armstack::log::detail {

inline constexpr std::uint64_t kRecordHeaderSize = 9;  // opcode u8 + length u64
inline constexpr std::uint64_t kFooterContentSize = 20;
inline constexpr std::uint64_t kFooterRecordSize = kRecordHeaderSize + kFooterContentSize;
// A Message record's fixed part: channel_id, sequence, log_time, publish_time.
inline constexpr std::uint64_t kMessageFixedSize = 2 + 4 + 8 + 8;

struct MessageRecord {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::span<const std::byte> data;
};

struct ChunkRecord {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const std::byte> records;  // compressed as `compression` says
};

struct Footer {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

using IndexEntries = std::vector<std::pair<std::uint64_t, std::uint64_t>>;  // (log_time, offset)

struct MessageIndexRecord {
  std::uint16_t channel_id = 0;
  IndexEntries entries;
};

struct SummaryOffsetRecord {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

// ---- serialization (each appends one complete record) ---------------------
void append_header(Bytes& b, const Header& h);
void append_schema(Bytes& b, const Schema& s);
void append_channel(Bytes& b, const Channel& c);
void append_message(Bytes& b, std::uint16_t channel_id, std::uint32_t sequence,
                    std::uint64_t log_time, std::uint64_t publish_time,
                    std::span<const std::byte> data);
// The Chunk record up to its records, with the length counting them: the
// caller writes c.records right after (they are most of the bytes; no copy).
void append_chunk_head(Bytes& b, const ChunkRecord& c);
void append_message_index(Bytes& b, std::uint16_t channel_id, const IndexEntries& entries);
void append_chunk_index(Bytes& b, const ChunkIndex& c);
void append_statistics(Bytes& b, const Statistics& s);
void append_metadata(Bytes& b, const Metadata& m);
void append_metadata_index(Bytes& b, const MetadataIndex& m);
void append_summary_offset(Bytes& b, const SummaryOffsetRecord& s);
void append_data_end(Bytes& b, std::uint32_t data_section_crc);
// Footer content without the trailing magic; the caller computes summary_crc.
void append_footer(Bytes& b, const Footer& f);

// ---- parsing --------------------------------------------------------------
Header parse_header(Cursor& c);
Schema parse_schema(Cursor& c);
Channel parse_channel(Cursor& c);
MessageRecord parse_message(Cursor& c);
ChunkRecord parse_chunk(Cursor& c);
MessageIndexRecord parse_message_index(Cursor& c);
ChunkIndex parse_chunk_index(Cursor& c);
Statistics parse_statistics(Cursor& c);
Metadata parse_metadata(Cursor& c);
MetadataIndex parse_metadata_index(Cursor& c);
Footer parse_footer(Cursor& c);
std::uint32_t parse_data_end(Cursor& c);

}  // namespace armstack::log::detail
