#include "armstack/log/crc32.hpp"

#include <isa-l/crc.h>

namespace armstack::log {

// ISA-L's crc32_gzip_refl is this CRC (reflected 0xEDB88320) with carry-less
// multiply (PCLMULQDQ/VPCLMULQDQ, chosen at run time): the recorder checks
// every byte twice (chunk and data section), and the table-driven loop was
// half its writer thread's CPU at 16 KiB samples. It inverts on entry and
// exit; our state is kept inverted, hence the xors.
std::uint32_t crc32_update(std::uint32_t state, std::span<const std::byte> data) noexcept {
  if (data.empty()) return state;
  return crc32_gzip_refl(state ^ 0xFFFFFFFFu, reinterpret_cast<const unsigned char*>(data.data()),
                         data.size()) ^
         0xFFFFFFFFu;
}

}  // namespace armstack::log
