#include "armstack/testing/test_domain.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace armstack::testing {

// The lock on a domain id is an abstract Unix socket bound to a name of its
// own: one machine-wide namespace (so test runs from several build trees
// never share a domain), released by the kernel when the process ends, and
// no file left behind.
TestDomain::TestDomain() {
  for (uint32_t id = 1; id <= 230; ++id) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    const std::string name = "armstack-test-domain-" + std::to_string(id);
    // Abstract namespace: a leading NUL, no file.
    std::memcpy(address.sun_path + 1, name.data(), name.size());
    const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), length) == 0) {
      id_ = id;
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id for the test (all 230 taken)");
}

TestDomain::~TestDomain() {
  if (fd_ >= 0) ::close(fd_);  // frees the name
}

}  // namespace armstack::testing
