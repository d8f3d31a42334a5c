#pragma once
// CRC-32 as MCAP uses it: the zlib/PNG/Ethernet CRC (reflected polynomial
// 0xEDB88320, initial value and final xor 0xFFFFFFFF), computed by ISA-L;
// crc32("123456789") == 0xCBF43926.

#include <cstddef>
#include <cstdint>
#include <span>

namespace armstack::log {

// Incremental use: state = kCrc32Init; state = crc32_update(state, a);
// state = crc32_update(state, b); crc = crc32_final(state).
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;
std::uint32_t crc32_update(std::uint32_t state, std::span<const std::byte> data) noexcept;
inline std::uint32_t crc32_final(std::uint32_t state) noexcept {
  return state ^ 0xFFFFFFFFu;
}

inline std::uint32_t crc32(std::span<const std::byte> data) noexcept {
  return crc32_final(crc32_update(kCrc32Init, data));
}

}  // namespace armstack::log
