#include <cstdlib>
#include <map>
#include <mutex>

#include "armstack/dds/entity.hpp"

namespace armstack::dds {

std::string default_domain_config() {
  // Loopback has no multicast, so discovery is unicast to the loopback peer
  // on the ports of every participant index. MaxAutoParticipantIndex 100
  // keeps all ports (7400 + 250*domain + 10 + 2*index + 1) inside the
  // domain's own 250-port block while leaving room for 100 processes.
  return R"(<CycloneDDS><Domain id="any">
  <General>
    <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
    <AllowMulticast>false</AllowMulticast>
  </General>
  <Discovery>
    <ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
    <Peers><Peer address="127.0.0.1"/></Peers>
  </Discovery>
  <Internal><GenerateKeyhash>true</GenerateKeyhash></Internal>
</Domain></CycloneDDS>)";
}

namespace {

const char* environment_uri() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return (uri != nullptr && *uri != '\0') ? uri : nullptr;
}

// Cyclone keeps one domain per id and process. An explicitly configured
// domain must exist before the first participant in it, and lives while any
// participant of this process uses it.
std::shared_ptr<void> acquire_domain(const DomainOptions& options) {
  if (environment_uri() != nullptr) return nullptr;  // Cyclone reads the URI itself
  static std::mutex mutex;
  static std::map<uint32_t, std::weak_ptr<void>> domains;
  std::lock_guard lock(mutex);
  if (auto existing = domains[options.domain_id].lock()) return existing;
  const std::string config = options.config.empty() ? default_domain_config() : options.config;
  const dds_entity_t domain = dds_create_domain(options.domain_id, config.c_str());
  if (domain < 0) {
    throw Error(domain, "create DDS domain " + std::to_string(options.domain_id) +
                            " (check the DDS configuration: " + describe_domain_config(options) +
                            ")");
  }
  auto owner = std::make_shared<Entity>(domain);
  domains[options.domain_id] = owner;
  return owner;
}

}  // namespace

std::string describe_domain_config(const DomainOptions& options) {
  if (const char* uri = environment_uri()) return std::string("CYCLONEDDS_URI=") + uri;
  return options.config.empty() ? "built-in loopback" : "deployment config";
}

Participant::Participant(const DomainOptions& options)
    : domain_(acquire_domain(options)), domain_id_(options.domain_id) {
  entity_ = Entity(check(dds_create_participant(options.domain_id, nullptr, nullptr),
                         "create participant on domain " + std::to_string(options.domain_id)));
}

}  // namespace armstack::dds
