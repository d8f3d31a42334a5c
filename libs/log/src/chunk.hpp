#pragma once
// Chunk decoding, the walk over the records inside a chunk, zstd and lz4 compression
// and error formatting shared by the reader, verify and recover. Internal to
// armstack::log.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "armstack/log/error.hpp"
#include "codec.hpp"
#include "wire.hpp"

namespace armstack::log::detail {

std::string hex32(std::uint32_t v);

// LogError whose text is "<name>: offset <offset>: <message>".
[[noreturn]] void fail_at(ErrorKind kind, const std::string& name, std::uint64_t offset,
                          const std::string& message);

// A ParseFailure in the content of the top-level record at `record_offset`.
[[noreturn]] void fail_parse(const std::string& name, std::uint64_t record_offset,
                             std::uint8_t opcode, const ParseFailure& f);

class ZstdCompressor {
 public:
  ZstdCompressor();
  ~ZstdCompressor();
  ZstdCompressor(const ZstdCompressor&) = delete;
  ZstdCompressor& operator=(const ZstdCompressor&) = delete;
  // Compresses into `out` (reused as the buffer) and returns the frame in it.
  std::span<const std::byte> compress(std::span<const std::byte> in, int level, Bytes& out);

 private:
  void* ctx_;
};

// LZ4 frame format (MCAP's "lz4"), with the content size in the frame.
class Lz4Compressor {
 public:
  Lz4Compressor();
  ~Lz4Compressor();
  Lz4Compressor(const Lz4Compressor&) = delete;
  Lz4Compressor& operator=(const Lz4Compressor&) = delete;
  std::span<const std::byte> compress(std::span<const std::byte> in, Bytes& out);

 private:
  void* ctx_;
};

// Decompresses (or copies) the chunk's records into `out` after checking
// every size against the compressed size and `max_chunk_size`, then checks
// the CRC when asked and the chunk has one. Errors name `chunk_offset`.
void decode_chunk(const ChunkRecord& chunk, std::uint64_t chunk_offset, const std::string& name,
                  std::uint64_t max_chunk_size, bool check_crc, Bytes& out);

// Calls fn(opcode, offset_in_chunk, Cursor& content) for every record in the
// uncompressed chunk `records`. Framing errors and ParseFailures from fn
// become LogError(malformed) naming the chunk and the uncompressed position.
template <class F>
void for_each_chunk_record(std::span<const std::byte> records, std::uint64_t chunk_offset,
                           const std::string& name, F&& fn) {
  std::uint64_t pos = 0;
  const std::uint64_t size = records.size();
  while (pos < size) {
    const auto where = [&](std::uint64_t p) {
      return "inside the chunk at offset " + std::to_string(chunk_offset) + ", uncompressed byte " +
             std::to_string(p) + ": ";
    };
    if (size - pos < kRecordHeaderSize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              where(pos) + "partial record header (" + std::to_string(size - pos) +
                  " bytes left, 9 needed)");
    }
    const auto opcode = std::to_integer<std::uint8_t>(records[pos]);
    const std::uint64_t len = get_u64(records.data() + pos + 1);
    if (len > size - pos - kRecordHeaderSize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              where(pos) + opcode_name(opcode) + " record length " + std::to_string(len) +
                  " exceeds the " + std::to_string(size - pos - kRecordHeaderSize) +
                  " bytes left in the chunk");
    }
    Cursor content(records.subspan(pos + kRecordHeaderSize, len));
    try {
      fn(opcode, pos, content);
    } catch (const ParseFailure& f) {
      fail_at(
          ErrorKind::malformed, name, chunk_offset,
          where(pos + kRecordHeaderSize + f.pos) + opcode_name(opcode) + " record: " + f.message);
    }
    pos += kRecordHeaderSize + len;
  }
}

}  // namespace armstack::log::detail
