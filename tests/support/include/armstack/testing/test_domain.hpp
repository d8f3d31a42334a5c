#pragma once
// A DDS domain id that no other test process holds at the same time, so
// tests run in parallel without seeing each other's traffic.
#include <cstdint>

#include "armstack/runtime/domain_claim.hpp"

namespace armstack::testing {

class TestDomain {
 public:
  TestDomain();  // takes the first free id in 1..230, machine-wide
  [[nodiscard]] uint32_t id() const { return *claim_.id(); }

 private:
  runtime::DomainClaim claim_;
};

}  // namespace armstack::testing
