// DomainClaim: one holder per id, machine-wide, released with the object.
#include <gtest/gtest.h>

#include "armstack/runtime/domain_claim.hpp"

namespace armstack::runtime {
namespace {

TEST(DomainClaim, OneHolderPerIdUntilReleased) {
  DomainClaim first = DomainClaim::first_free(1, 230);
  ASSERT_TRUE(first.id().has_value());
  const uint32_t id = *first.id();
  DomainClaim second;
  EXPECT_FALSE(second.try_claim(id));
  EXPECT_FALSE(second.id().has_value());
  // first_free skips the held id.
  const DomainClaim next = DomainClaim::first_free(id, 230);
  ASSERT_TRUE(next.id().has_value());
  EXPECT_NE(*next.id(), id);
  // Moving keeps the claim; destroying releases it.
  DomainClaim moved = std::move(first);
  EXPECT_EQ(moved.id(), id);
  EXPECT_FALSE(second.try_claim(id));
  moved = DomainClaim();
  EXPECT_TRUE(second.try_claim(id));
}

TEST(DomainClaim, AllTakenIsAClearError) {
  const DomainClaim held = DomainClaim::first_free(1, 230);
  try {
    (void)DomainClaim::first_free(*held.id(), *held.id());
    FAIL() << "a held id was claimed twice";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no free DDS domain id in"), std::string::npos);
  }
}

}  // namespace
}  // namespace armstack::runtime
