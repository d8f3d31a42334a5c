#include "armstack/runtime/domain_claim.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace armstack::runtime {

DomainClaim::~DomainClaim() {
  if (fd_ >= 0) ::close(fd_);
}

DomainClaim::DomainClaim(DomainClaim&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), id_(other.id_) {}

DomainClaim& DomainClaim::operator=(DomainClaim&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    id_ = other.id_;
  }
  return *this;
}

bool DomainClaim::try_claim(uint32_t id) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    throw std::runtime_error(std::string("cannot claim DDS domain ") + std::to_string(id) +
                             ": socket() failed: " + std::strerror(errno));
  }
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string name = "armstack-test-domain-" + std::to_string(id);
  std::memcpy(address.sun_path + 1, name.data(), name.size());  // leading NUL: abstract
  const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), length) != 0) {
    ::close(fd);
    return false;
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  id_ = id;
  return true;
}

DomainClaim DomainClaim::first_free(uint32_t first, uint32_t last) {
  DomainClaim claim;
  for (uint32_t id = first; id <= last; ++id) {
    if (claim.try_claim(id)) return claim;
  }
  throw std::runtime_error("no free DDS domain id in " + std::to_string(first) + ".." +
                           std::to_string(last) +
                           " (all held by other armstack tests or benchmarks); pass --domain");
}

std::optional<uint32_t> DomainClaim::id() const {
  if (fd_ < 0) return std::nullopt;
  return id_;
}

}  // namespace armstack::runtime
