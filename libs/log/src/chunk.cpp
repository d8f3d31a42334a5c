#include "chunk.hpp"

#include <zstd.h>

#include "armstack/log/crc32.hpp"

namespace armstack::log::detail {
namespace {

// zstd needs >= 4 compressed bytes (3-byte block header + 1 RLE byte) per
// block of at most 128 KiB, so it cannot expand more than 32768x. A larger
// claim is corruption, caught before allocating for it.
constexpr std::uint64_t kMaxZstdRatio = 32768;

struct DCtxDeleter {
  void operator()(ZSTD_DCtx* c) const { ZSTD_freeDCtx(c); }
};

// The total content size the zstd frames declare: ZSTD_CONTENTSIZE_UNKNOWN
// when a frame leaves it out, ZSTD_CONTENTSIZE_ERROR when the bytes are not
// frames. (ZSTD_findDecompressedSize does this but is not stable API.)
unsigned long long declared_size(const std::byte* p, std::size_t n) {
  unsigned long long total = 0;
  bool unknown = false;
  while (n > 0) {
    const std::size_t frame = ZSTD_findFrameCompressedSize(p, n);
    if (ZSTD_isError(frame) != 0U || frame == 0 || frame > n) return ZSTD_CONTENTSIZE_ERROR;
    const unsigned long long content = ZSTD_getFrameContentSize(p, n);
    if (content == ZSTD_CONTENTSIZE_ERROR) return ZSTD_CONTENTSIZE_ERROR;
    if (content == ZSTD_CONTENTSIZE_UNKNOWN) {
      unknown = true;
    } else {
      if (content > ZSTD_CONTENTSIZE_ERROR - 1 - total) return ZSTD_CONTENTSIZE_ERROR;
      total += content;
    }
    p += frame;
    n -= frame;
  }
  return unknown ? ZSTD_CONTENTSIZE_UNKNOWN : total;
}

ZSTD_DCtx* thread_dctx() {
  thread_local std::unique_ptr<ZSTD_DCtx, DCtxDeleter> ctx{ZSTD_createDCtx()};
  return ctx.get();
}

}  // namespace

std::string hex32(std::uint32_t v) {
  static const char* digits = "0123456789ABCDEF";
  std::string s = "0x";
  for (int i = 7; i >= 0; --i) s += digits[(v >> (4 * i)) & 15u];
  return s;
}

void fail_at(ErrorKind kind, const std::string& name, std::uint64_t offset,
             const std::string& message) {
  throw LogError(kind, name + ": offset " + std::to_string(offset) + ": " + message, offset);
}

void fail_parse(const std::string& name, std::uint64_t record_offset, std::uint8_t opcode,
                const ParseFailure& f) {
  fail_at(ErrorKind::malformed, name, record_offset + kRecordHeaderSize + f.pos,
          opcode_name(opcode) + " record at offset " + std::to_string(record_offset) + ": " +
              f.message);
}

ZstdCompressor::ZstdCompressor() : ctx_(ZSTD_createCCtx()) {
  if (ctx_ == nullptr) throw LogError(ErrorKind::io, "ZSTD_createCCtx failed (out of memory)");
}

ZstdCompressor::~ZstdCompressor() {
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(ctx_));
}

std::span<const std::byte> ZstdCompressor::compress(std::span<const std::byte> in, int level,
                                                    Bytes& out) {
  // Grown, never shrunk: resizing down to the result and back up to the
  // bound would zero-fill a chunk's worth of bytes for every chunk.
  const std::size_t bound = ZSTD_compressBound(in.size());
  if (out.size() < bound) out.resize(bound);
  const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(ctx_), out.data(), out.size(),
                                          in.data(), in.size(), level);
  if (ZSTD_isError(n) != 0U) {
    throw LogError(ErrorKind::io, std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  }
  return std::span<const std::byte>(out).first(n);
}

void decode_chunk(const ChunkRecord& chunk, std::uint64_t chunk_offset, const std::string& name,
                  std::uint64_t max_chunk_size, bool check_crc, Bytes& out) {
  const std::uint64_t usize = chunk.uncompressed_size;
  const std::uint64_t csize = chunk.records.size();
  if (chunk.compression.empty()) {
    if (usize != csize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "uncompressed chunk: uncompressed_size " + std::to_string(usize) +
                  " differs from its " + std::to_string(csize) + " record bytes");
    }
    out.assign(chunk.records.begin(), chunk.records.end());
  } else if (chunk.compression == "zstd" && csize == 0 && usize == 0) {
    out.clear();  // no frame at all: nothing to decompress
  } else if (chunk.compression == "zstd") {
    if (usize > max_chunk_size) {
      fail_at(ErrorKind::unsupported, name, chunk_offset,
              "chunk uncompressed_size " + std::to_string(usize) + " exceeds the reader limit " +
                  std::to_string(max_chunk_size) + " (ReaderOptions::max_chunk_size)");
    }
    if (usize / kMaxZstdRatio > csize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "chunk uncompressed_size " + std::to_string(usize) + " is impossible for " +
                  std::to_string(csize) + " zstd bytes (zstd expands at most 32768x)");
    }
    const unsigned long long framed = declared_size(chunk.records.data(), csize);
    if (framed == ZSTD_CONTENTSIZE_ERROR) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "chunk records (" + std::to_string(csize) + " bytes) are not valid zstd frames");
    }
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != usize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "zstd frames hold " + std::to_string(framed) + " bytes but the chunk's " +
                  "uncompressed_size is " + std::to_string(usize));
    }
    out.resize(static_cast<std::size_t>(usize));
    const std::size_t n =
        ZSTD_decompressDCtx(thread_dctx(), out.data(), out.size(), chunk.records.data(), csize);
    if (ZSTD_isError(n) != 0U) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              std::string("zstd decompression of the chunk failed: ") + ZSTD_getErrorName(n));
    }
    if (n != usize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "zstd chunk decompressed to " + std::to_string(n) +
                  " bytes, uncompressed_size says " + std::to_string(usize));
    }
  } else {
    fail_at(ErrorKind::unsupported, name, chunk_offset,
            "chunk compression '" + chunk.compression +
                "' is not supported (this library decodes 'zstd' and '' = uncompressed)");
  }
  if (check_crc && chunk.uncompressed_crc != 0) {
    const std::uint32_t crc = crc32(out);
    if (crc != chunk.uncompressed_crc) {
      fail_at(ErrorKind::crc_mismatch, name, chunk_offset,
              "chunk CRC mismatch: the record says " + hex32(chunk.uncompressed_crc) + ", its " +
                  std::to_string(usize) + " uncompressed bytes give " + hex32(crc) +
                  "; the chunk is corrupted");
    }
  }
}

}  // namespace armstack::log::detail
