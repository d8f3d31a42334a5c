#pragma once
// Little-endian serialization primitives of the MCAP format (specification
// section "Serialization") and a bounds-checked cursor for parsing them.
// Internal to armstack::log.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "armstack/log/records.hpp"

namespace armstack::log::detail {

using Bytes = std::vector<std::byte>;

inline std::span<const std::byte> as_bytes(std::string_view s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

// ---- writing -------------------------------------------------------------

inline void put_u8(Bytes& b, std::uint8_t v) {
  b.push_back(std::byte{v});
}
inline void put_u16(Bytes& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::byte>(v >> (8 * i)));
}
inline void put_u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::byte>(v >> (8 * i)));
}
inline void put_u64(Bytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::byte>(v >> (8 * i)));
}
inline void put_raw(Bytes& b, std::span<const std::byte> data) {
  b.insert(b.end(), data.begin(), data.end());
}
inline void patch_u64(Bytes& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    b[at + static_cast<std::size_t>(i)] = static_cast<std::byte>(v >> (8 * i));
}
inline void patch_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b[at + static_cast<std::size_t>(i)] = static_cast<std::byte>(v >> (8 * i));
}

// Throws LogError(usage) when `size` does not fit the format's u32 prefix.
void check_u32_length(std::size_t size, const char* what);

inline void put_string(Bytes& b, std::string_view s) {
  check_u32_length(s.size(), "string");
  put_u32(b, static_cast<std::uint32_t>(s.size()));
  put_raw(b, as_bytes(s));
}
// uint32 length-prefixed Bytes (Schema.data).
inline void put_prefixed_bytes(Bytes& b, std::span<const std::byte> data) {
  check_u32_length(data.size(), "byte array");
  put_u32(b, static_cast<std::uint32_t>(data.size()));
  put_raw(b, data);
}
void put_string_map(Bytes& b, const StringMap& m);
void put_u16_u64_map(Bytes& b, const std::map<std::uint16_t, std::uint64_t>& m);

// begin_record appends opcode and a placeholder length and returns where the
// length sits; end_record patches in the content length.
inline std::size_t begin_record(Bytes& b, Opcode op) {
  put_u8(b, static_cast<std::uint8_t>(op));
  const std::size_t at = b.size();
  put_u64(b, 0);
  return at;
}
inline void end_record(Bytes& b, std::size_t at) {
  patch_u64(b, at, b.size() - at - 8);
}

// ---- reading -------------------------------------------------------------

inline std::uint16_t get_u16(const std::byte* p) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(p[0]) |
                                    (std::to_integer<unsigned>(p[1]) << 8));
}
inline std::uint32_t get_u32(const std::byte* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | std::to_integer<std::uint32_t>(p[i]);
  return v;
}
inline std::uint64_t get_u64(const std::byte* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | std::to_integer<std::uint64_t>(p[i]);
  return v;
}

// Thrown by Cursor; `pos` is relative to the start of the cursor's span. The
// record layer adds the file offset and record kind (see scan.hpp).
struct ParseFailure {
  std::size_t pos;
  std::string message;
};

class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> data) : data_(data) {}

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }

  std::uint8_t u8(const char* field) {
    need(1, field);
    return std::to_integer<std::uint8_t>(data_[pos_++]);
  }
  std::uint16_t u16(const char* field) {
    need(2, field);
    const auto v = get_u16(data_.data() + pos_);
    pos_ += 2;
    return v;
  }
  std::uint32_t u32(const char* field) {
    need(4, field);
    const auto v = get_u32(data_.data() + pos_);
    pos_ += 4;
    return v;
  }
  std::uint64_t u64(const char* field) {
    need(8, field);
    const auto v = get_u64(data_.data() + pos_);
    pos_ += 8;
    return v;
  }
  std::span<const std::byte> bytes(std::uint64_t n, const char* field) {
    if (n > remaining()) {
      fail(std::string(field) + ": length " + std::to_string(n) + " exceeds the " +
           std::to_string(remaining()) + " bytes left in the record");
    }
    auto s = data_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::span<const std::byte> rest() {
    auto s = data_.subspan(pos_);
    pos_ = data_.size();
    return s;
  }
  std::string string(const char* field) {
    const std::uint32_t n = u32(field);
    auto s = bytes(n, field);
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }
  std::span<const std::byte> prefixed_bytes(const char* field) { return bytes(u32(field), field); }
  StringMap string_map(const char* field);
  std::map<std::uint16_t, std::uint64_t> u16_u64_map(const char* field);

  [[noreturn]] void fail(std::string message) const {
    throw ParseFailure{pos_, std::move(message)};
  }

 private:
  void need(std::size_t n, const char* field) const {
    if (n > remaining()) {
      fail(std::string(field) + ": needs " + std::to_string(n) + " bytes, only " +
           std::to_string(remaining()) + " left in the record");
    }
  }

  std::span<const std::byte> data_;
  std::size_t pos_ = 0;
};

}  // namespace armstack::log::detail
