// CRC-32 (zlib polynomial) against published check values.
#include <gtest/gtest.h>

#include <string_view>

#include "armstack/log/crc32.hpp"

namespace armstack::log {
namespace {

std::span<const std::byte> bytes(std::string_view s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

TEST(LogCrc32, KnownValues) {
  EXPECT_EQ(crc32(bytes("")), 0u);
  EXPECT_EQ(crc32(bytes("123456789")), 0xCBF43926u);  // the standard check value
  EXPECT_EQ(crc32(bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
  EXPECT_EQ(crc32(bytes("a")), 0xE8B7BE43u);
}

TEST(LogCrc32, IncrementalEqualsOneShot) {
  const std::string_view text = "MCAP data section bytes, split anywhere";
  for (std::size_t split = 0; split <= text.size(); ++split) {
    std::uint32_t s = kCrc32Init;
    s = crc32_update(s, bytes(text.substr(0, split)));
    s = crc32_update(s, bytes(text.substr(split)));
    EXPECT_EQ(crc32_final(s), crc32(bytes(text))) << "split at " << split;
  }
}

}  // namespace
}  // namespace armstack::log
