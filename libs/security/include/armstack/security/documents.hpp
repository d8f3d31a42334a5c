#pragma once
// DDS-Security governance and permissions documents (OMG DDS-Security 1.1,
// 9.4.1), written from data and read back for checks and for refusals that
// name what is missing. Unsigned XML; pki.hpp signs it.
#include <cstdint>
#include <string>
#include <vector>

#include "armstack/security/pki.hpp"

namespace armstack::security {

// Topics (names or fnmatch patterns) in partitions. No partitions = the
// default partition only; "*" = every partition, the default one included.
struct TopicRule {
  std::vector<std::string> topics;
  std::vector<std::string> partitions;
};

// "a/x, a/y [joint0,joint1]": the topics, then the partitions if any.
std::string describe(const TopicRule& rule);

enum class Access { kPublish, kSubscribe };

// One identity's rights: what its grant allows, everything else denied.
struct Grant {
  std::string identity;  // the certificate's common name, e.g. "planner"
  std::string subject;   // RFC 2253, e.g. "CN=planner,O=armstack"
  Validity validity;
  uint32_t domain = 0;
  std::vector<TopicRule> publish;
  std::vector<TopicRule> subscribe;

  // Whether a writer (kPublish) or reader (kSubscribe) of `topic` in
  // `partitions` (none = the default partition) is allowed, as the builtin
  // access-control plugin decides: every partition must be covered.
  [[nodiscard]] bool allows(Access access, const std::string& topic,
                            const std::vector<std::string>& partitions = {}) const;
};

// Every topic of `domain`: authenticated participants only, join access
// control, discovery and liveliness encrypted, every topic's data and
// metadata encrypted and access-controlled.
std::string governance_document(uint32_t domain);

std::string permissions_document(const Grant& grant);

// The grant of a permissions document (signed content); throws Error when it
// is not one.
Grant parse_permissions_document(const std::string& xml);

// "" when the governance document says what governance_document says for
// `domain`; else which setting differs.
std::string check_governance_document(const std::string& xml, uint32_t domain);

}  // namespace armstack::security
