#pragma once
// The one error type of armstack::log. Every failure (I/O, bad input, misuse)
// throws LogError; its text says what went wrong, where (file and byte offset)
// and, when there is one, what to do about it.

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace armstack::log {

enum class ErrorKind {
  io,            // open/read/write/rename failed (errno text included)
  usage,         // the caller broke the API contract (unknown channel id, writer closed, ...)
  not_mcap,      // the input does not start with the MCAP magic
  truncated,     // the input ends in the middle of a record, or before the Footer
  malformed,     // a record or field is inconsistent with the specification
  crc_mismatch,  // a CRC32 stored in the file does not match the bytes
  unsupported,   // valid MCAP that this library cannot decode (e.g. lz4 chunks)
};

const char* to_string(ErrorKind kind) noexcept;

class LogError : public std::runtime_error {
 public:
  static constexpr std::uint64_t kNoOffset = std::numeric_limits<std::uint64_t>::max();

  // `message` is the complete text (callers format path and offset into it).
  LogError(ErrorKind kind, const std::string& message, std::uint64_t offset = kNoOffset)
      : std::runtime_error(message), kind_(kind), offset_(offset) {}

  ErrorKind kind() const noexcept { return kind_; }
  // Byte offset in the file the error refers to, or kNoOffset.
  std::uint64_t offset() const noexcept { return offset_; }
  bool has_offset() const noexcept { return offset_ != kNoOffset; }

 private:
  ErrorKind kind_;
  std::uint64_t offset_;
};

}  // namespace armstack::log
