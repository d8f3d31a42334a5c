#include "armstack/testing/test_domain.hpp"

namespace armstack::testing {

TestDomain::TestDomain() : claim_(runtime::DomainClaim::first_free(1, 230)) {}

}  // namespace armstack::testing
