// CRC-32 (zlib polynomial) against published check values.
#include <gtest/gtest.h>

#include <random>
#include <string_view>
#include <vector>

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

// The definition itself, one bit at a time: the fast path (folding with
// carry-less multiplies, separate code for short inputs and tails) must agree
// at every length and alignment.
std::uint32_t reference_crc32(std::span<const std::byte> data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::byte b : data) {
    c ^= std::to_integer<std::uint32_t>(b);
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

TEST(LogCrc32, AgreesWithTheBitwiseDefinitionAtEveryLengthAndAlignment) {
  std::mt19937 rng(7);
  std::vector<std::byte> buffer(70000);
  for (auto& b : buffer) b = static_cast<std::byte>(rng());
  const std::span<const std::byte> all(buffer);
  for (std::size_t offset = 0; offset < 16; ++offset) {
    for (std::size_t n = 0; n <= 600; ++n) {
      ASSERT_EQ(crc32(all.subspan(offset, n)), reference_crc32(all.subspan(offset, n)))
          << "offset " << offset << ", " << n << " bytes";
    }
  }
  for (std::size_t n : {4095u, 4096u, 16384u, 16411u, 65536u, 69983u}) {
    EXPECT_EQ(crc32(all.subspan(3, n)), reference_crc32(all.subspan(3, n))) << n << " bytes";
  }
}

}  // namespace
}  // namespace armstack::log
