#include "armstack/testing/test_domain.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace armstack::testing {

TestDomain::TestDomain() {
  std::filesystem::create_directories(ARMSTACK_TEST_LOCK_DIR);
  for (uint32_t id = 1; id <= 230; ++id) {
    const std::string path = std::string(ARMSTACK_TEST_LOCK_DIR) + "/domain-" + std::to_string(id);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = id;
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id for the test (all 230 locked)");
}

TestDomain::~TestDomain() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace armstack::testing
