#include "chunk.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include "armstack/log/crc32.hpp"

namespace armstack::log::detail {
namespace {

// zstd needs >= 4 compressed bytes (3-byte block header + 1 RLE byte) per
// block of at most 128 KiB, so it cannot expand more than 32768x. A larger
// claim is corruption, caught before allocating for it.
constexpr std::uint64_t kMaxZstdRatio = 32768;
// An LZ4 sequence of one token byte expands to at most 255 bytes + the
// length bytes; frames add headers, so 255x bounds any real frame.
constexpr std::uint64_t kMaxLz4Ratio = 255;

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

Lz4Compressor::Lz4Compressor() : ctx_(nullptr) {
  LZ4F_cctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createCompressionContext(&ctx, LZ4F_VERSION)) != 0U) {
    throw LogError(ErrorKind::io, "LZ4F_createCompressionContext failed (out of memory)");
  }
  ctx_ = ctx;
}

Lz4Compressor::~Lz4Compressor() {
  LZ4F_freeCompressionContext(static_cast<LZ4F_cctx*>(ctx_));
}

std::span<const std::byte> Lz4Compressor::compress(std::span<const std::byte> in, Bytes& out) {
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();  // readers size their buffer from it
  prefs.frameInfo.blockMode = LZ4F_blockIndependent;
  prefs.compressionLevel = 0;  // the fast compressor
  const std::size_t bound = LZ4F_compressFrameBound(in.size(), &prefs);
  if (out.size() < bound) out.resize(bound);  // grown, never shrunk (see zstd)
  auto* ctx = static_cast<LZ4F_cctx*>(ctx_);
  std::size_t n = LZ4F_compressBegin(ctx, out.data(), out.size(), &prefs);
  std::size_t total = n;
  if (LZ4F_isError(n) == 0U) {
    n = LZ4F_compressUpdate(ctx, out.data() + total, out.size() - total, in.data(), in.size(),
                            nullptr);
    total += n;
  }
  if (LZ4F_isError(n) == 0U) {
    n = LZ4F_compressEnd(ctx, out.data() + total, out.size() - total, nullptr);
    total += n;
  }
  if (LZ4F_isError(n) != 0U) {
    throw LogError(ErrorKind::io, std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
  }
  return std::span<const std::byte>(out).first(total);
}

namespace {

struct Lz4DCtxDeleter {
  void operator()(LZ4F_dctx* c) const { LZ4F_freeDecompressionContext(c); }
};

LZ4F_dctx* thread_lz4_dctx() {
  thread_local std::unique_ptr<LZ4F_dctx, Lz4DCtxDeleter> ctx{[] {
    LZ4F_dctx* c = nullptr;
    return LZ4F_isError(LZ4F_createDecompressionContext(&c, LZ4F_VERSION)) != 0U ? nullptr : c;
  }()};
  if (!ctx) throw LogError(ErrorKind::io, "LZ4F_createDecompressionContext failed (out of memory)");
  return ctx.get();
}

// The chunk's lz4 frames into `out` (sized to uncompressed_size): every byte
// of input consumed, exactly `out.size()` bytes produced.
void decode_lz4(const ChunkRecord& chunk, std::uint64_t chunk_offset, const std::string& name,
                Bytes& out) {
  LZ4F_dctx* ctx = thread_lz4_dctx();
  LZ4F_resetDecompressionContext(ctx);
  const auto* src = chunk.records.data();
  std::size_t src_left = chunk.records.size();
  std::size_t produced = 0;
  while (src_left > 0) {
    std::size_t dst_size = out.size() - produced;
    std::size_t src_size = src_left;
    const std::size_t hint =
        LZ4F_decompress(ctx, out.data() + produced, &dst_size, src, &src_size, nullptr);
    if (LZ4F_isError(hint) != 0U) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              std::string("lz4 decompression of the chunk failed: ") + LZ4F_getErrorName(hint));
    }
    produced += dst_size;
    src += src_size;
    src_left -= src_size;
    if (src_size == 0 && dst_size == 0) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "lz4 frames hold more than the chunk's uncompressed_size " +
                  std::to_string(out.size()) + " bytes");
    }
    if (src_left == 0 && hint != 0) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "the chunk's lz4 frame is cut short after " + std::to_string(produced) + " bytes");
    }
  }
  if (produced != out.size()) {
    fail_at(ErrorKind::malformed, name, chunk_offset,
            "lz4 chunk decompressed to " + std::to_string(produced) +
                " bytes, uncompressed_size says " + std::to_string(out.size()));
  }
}

}  // namespace

void decode_chunk(const ChunkRecord& chunk, std::uint64_t chunk_offset, const std::string& name,
                  std::uint64_t max_chunk_size, bool check_crc, Bytes& out) {
  const std::uint64_t usize = chunk.uncompressed_size;
  const std::uint64_t csize = chunk.records.size();
  // Before any allocation: the declared size within the reader's limit and
  // within what `csize` compressed bytes can expand to.
  const auto check_declared_size = [&](std::uint64_t max_ratio, const char* codec) {
    if (usize > max_chunk_size) {
      fail_at(ErrorKind::unsupported, name, chunk_offset,
              "chunk uncompressed_size " + std::to_string(usize) + " exceeds the reader limit " +
                  std::to_string(max_chunk_size) + " (ReaderOptions::max_chunk_size)");
    }
    if (usize / max_ratio > csize) {
      fail_at(ErrorKind::malformed, name, chunk_offset,
              "chunk uncompressed_size " + std::to_string(usize) + " is impossible for " +
                  std::to_string(csize) + " " + codec + " bytes (" + codec + " expands at most " +
                  std::to_string(max_ratio) + "x)");
    }
  };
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
    check_declared_size(kMaxZstdRatio, "zstd");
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
  } else if (chunk.compression == "lz4") {
    check_declared_size(kMaxLz4Ratio, "lz4");
    out.resize(static_cast<std::size_t>(usize));
    decode_lz4(chunk, chunk_offset, name, out);
  } else {
    fail_at(ErrorKind::unsupported, name, chunk_offset,
            "chunk compression '" + chunk.compression +
                "' is not supported (this library decodes 'zstd', 'lz4' and '' = uncompressed)");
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
