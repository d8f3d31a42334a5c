#include "armstack/log/crc32.hpp"

#include <array>

namespace armstack::log {
namespace {

constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

constexpr auto kTable = make_table();

}  // namespace

std::uint32_t crc32_update(std::uint32_t state, std::span<const std::byte> data) noexcept {
  for (const std::byte b : data) {
    state = kTable[(state ^ std::to_integer<std::uint32_t>(b)) & 0xFFu] ^ (state >> 8);
  }
  return state;
}

}  // namespace armstack::log
