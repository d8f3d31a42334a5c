#pragma once
// A DDS domain id that no other test process holds at the same time, so
// tests run in parallel without seeing each other's traffic.
#include <cstdint>

namespace armstack::testing {

class TestDomain {
 public:
  TestDomain();  // takes the first free id in 1..230, machine-wide
  ~TestDomain();
  TestDomain(const TestDomain&) = delete;
  TestDomain& operator=(const TestDomain&) = delete;
  [[nodiscard]] uint32_t id() const { return id_; }

 private:
  uint32_t id_ = 0;
  int fd_ = -1;
};

}  // namespace armstack::testing
