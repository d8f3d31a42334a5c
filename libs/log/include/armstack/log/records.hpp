#pragma once
// MCAP record types as this library exposes them (MCAP specification,
// foxglove/mcap docs/specification/README.md). Times are uint64 nanoseconds
// since an epoch the application chooses; ids are the file's own.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace armstack::log {

// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': starts and ends every MCAP file; '0' is
// the major version.
inline constexpr std::array<std::byte, 8> kMagic{std::byte{0x89}, std::byte{'M'}, std::byte{'C'},
                                                 std::byte{'A'},  std::byte{'P'}, std::byte{'0'},
                                                 std::byte{'\r'}, std::byte{'\n'}};

enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

// "schema", "chunk", ... or "unknown (0x42)" for opcodes outside the spec.
std::string opcode_name(std::uint8_t opcode);

using StringMap = std::map<std::string, std::string>;

struct Header {
  std::string profile;
  std::string library;
  bool operator==(const Header&) const = default;
};

struct Schema {
  std::uint16_t id = 0;  // never 0 in a valid file
  std::string name;
  std::string encoding;  // e.g. "omgidl"
  std::vector<std::byte> data;
  std::string_view data_as_text() const {
    return {reinterpret_cast<const char*>(data.data()), data.size()};
  }
  bool operator==(const Schema&) const = default;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  StringMap metadata;
  bool operator==(const Channel&) const = default;
};

// A message as the reader hands it out: `data` points into the reader's
// buffer and is valid only during the callback that receives it.
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::span<const std::byte> data;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;  // 0 when there are no messages
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
  bool operator==(const Statistics&) const = default;
};

struct Metadata {
  std::string name;
  StringMap metadata;
  bool operator==(const Metadata&) const = default;
};

struct MetadataIndex {
  std::uint64_t offset = 0;  // of the Metadata record from the start of the file
  std::uint64_t length = 0;  // of the whole record (opcode and length included)
  std::string name;
  bool operator==(const MetadataIndex&) const = default;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;  // of the Chunk record from the start of the file
  std::uint64_t chunk_length = 0;        // of the whole record (opcode and length included)
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> file offset
  std::uint64_t message_index_length = 0;
  std::string compression;  // "zstd" or "" (none)
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  bool operator==(const ChunkIndex&) const = default;
};

}  // namespace armstack::log
