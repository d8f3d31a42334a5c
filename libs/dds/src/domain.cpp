#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

#include "armstack/dds/entity.hpp"

namespace armstack::dds {

std::string host_domain_config(const std::string& address, const std::vector<std::string>& peers,
                               double lease_s, bool realtime_threads) {
  // Without multicast, discovery is unicast to every peer on the ports of
  // every participant index. MaxAutoParticipantIndex 100 keeps all ports
  // (7400 + 250*domain + 10 + 2*index + 1) inside the domain's own 250-port
  // block while leaving room for 100 processes per host.
  //
  // Receive buffers of 256 KiB, not Cyclone's 1 MiB: messages are carved
  // from a buffer's fresh end, so every page of it is touched in turn, and
  // once malloc keeps freed buffers (past its first mmapped ones) a process
  // grew by the pages of about two 1 MiB buffers over its first quarter
  // hour (bench_soak): 2 MiB of memory for what our samples never need. A
  // sample larger than a buffer takes several (Sizing/ReceiveBufferSize).
  std::string peer_list;
  for (const auto& p : peers) peer_list += "<Peer address=\"" + p + "\"/>";
  char lease[32];
  std::snprintf(lease, sizeof lease, "%.3fs", lease_s);
  std::string threads;
  if (realtime_threads) {
    // One receive thread ("recv"; the per-socket "recvUC" cannot be
    // configured by name) and the event and delivery threads.
    threads = "<Threads>";
    for (const char* name : {"recv", "tev", "dq.builtins", "dq.user"}) {
      threads += std::string("<Thread Name=\"") + name +
                 "\"><Scheduling><Class>realtime</Class><Priority>" +
                 std::to_string(kDdsThreadPriority) + "</Priority></Scheduling></Thread>";
    }
    threads += "</Threads>";
  }
  return std::string(R"(<CycloneDDS><Domain id="any">
  <General>
    <Interfaces><NetworkInterface address=")") +
         address + R"("/></Interfaces>
    <AllowMulticast>false</AllowMulticast>
  </General>
  <Discovery>
    <ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
    <Peers>)" +
         peer_list + R"(</Peers>
    <LeaseDuration>)" +
         lease + R"(</LeaseDuration>
  </Discovery>
  <Sizing><ReceiveBufferSize>256KiB</ReceiveBufferSize></Sizing>
  <Internal><GenerateKeyhash>true</GenerateKeyhash>)" +
         (realtime_threads ? "<MultipleReceiveThreads>false</MultipleReceiveThreads>" : "") +
         R"(</Internal>
  )" + threads +
         R"(
</Domain></CycloneDDS>)";
}

std::string default_domain_config(bool realtime_threads) {
  return host_domain_config("127.0.0.1", {"127.0.0.1"}, 10.0, realtime_threads);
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
  const std::string config =
      options.config.empty() ? default_domain_config(options.realtime_threads) : options.config;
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
