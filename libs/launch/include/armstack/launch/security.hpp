#pragma once
// A deployment's DDS-Security keystore: one identity per process (named as
// the process), plus the command line's, the recorder's, the replayer's and
// the launcher's, each granted what the topic table (runtime::topics) says
// its services read and write, and nothing else.
#include <filesystem>
#include <string>
#include <vector>

#include "armstack/config/deployment.hpp"
#include "armstack/security/keystore.hpp"

namespace armstack::launch {

// The identities every secure deployment has besides its processes.
inline constexpr const char* kOperator = "operator";  // the command line: goals, programs, cancel
inline constexpr const char* kRecorder = "recorder";  // record: reads everything, writes nothing
inline constexpr const char* kReplayer = "replayer";  // replay: writes what it replays
inline constexpr const char* kLauncher = "launcher";  // `armstack launch`: reads health

// Every identity's grant (subject and validity unset: the keystore sets them).
std::vector<security::Grant> deployment_grants(const config::LoadedDeployment& deployment,
                                               uint32_t domain);

struct SecurityReport {
  std::vector<std::string> lines;     // what was done or found, one per file or identity
  std::vector<std::string> problems;  // empty: the keystore serves the deployment
};

// Creates what is missing (CA, governance, identities, permissions) and
// re-signs permissions the topic table has changed; renews everything with
// `force`. Idempotent.
SecurityReport init_security(const std::filesystem::path& dir,
                             const config::LoadedDeployment& deployment, uint32_t domain,
                             const security::InitOptions& options);

// Verifies every signature and validity, and that each identity's
// permissions cover what its services publish and read.
SecurityReport check_security(const std::filesystem::path& dir,
                              const config::LoadedDeployment& deployment, uint32_t domain);

// The keystore a deployment's `security { dir }` names: relative to the
// working directory; "" when the deployment is not secure.
std::filesystem::path security_dir(const config::LoadedDeployment& deployment);

}  // namespace armstack::launch
