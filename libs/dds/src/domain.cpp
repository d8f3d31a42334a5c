#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/qos.hpp"
#include "armstack/security/keystore.hpp"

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

namespace {

// The security plugins Debian's libddsc0debian ships (found by CMake).
std::string plugin_path(const char* name) {
  return std::string(ARMSTACK_DDS_SECURITY_PLUGIN_DIR) + "/libdds_security_" + name + ".so";
}

std::string file_uri(const std::filesystem::path& path) {
  return "file:" + std::filesystem::absolute(path).string();
}

// What each secure participant of this process is, for naming refusals.
struct SecureParticipant {
  security::IdentityFiles files;
  security::Grant grant;
};
std::mutex secure_mutex;
std::map<dds_entity_t, SecureParticipant> secure_participants;
// Per domain: the identity ("" = none) of this process's participants and
// how many there are. Cyclone 0.10 loads the security plugins once per
// domain and process: a plain participant beside a secure one fails, and a
// second identity is judged by the first one's permissions.
std::map<uint32_t, std::pair<std::string, int>> identity_of_domain;

void claim_identity(uint32_t domain, const std::string& identity) {
  const std::lock_guard lock(secure_mutex);
  auto& [held, count] = identity_of_domain[domain];
  if (count > 0 && held != identity) {
    const auto name = [](const std::string& id) {
      return id.empty() ? std::string("without DDS-Security") : "as identity '" + id + "'";
    };
    throw Error(DDS_RETCODE_PRECONDITION_NOT_MET,
                "a participant on domain " + std::to_string(domain) + " " + name(identity) +
                    ": this process already has one there " + name(held) +
                    ", and Cyclone DDS takes one identity per process and domain; run the other "
                    "in a process of its own");
  }
  held = identity;
  ++count;
}

void release_identity(uint32_t domain) {
  const std::lock_guard lock(secure_mutex);
  if (--identity_of_domain[domain].second == 0) identity_of_domain.erase(domain);
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string describe_partitions(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return "the default partition";
  return "partition" + std::string(partitions.size() > 1 ? "s " : " ") + join(partitions, ", ");
}

}  // namespace

void set_security_properties(dds_qos_t* qos, const security::IdentityFiles& f) {
  const std::pair<const char*, std::string> properties[] = {
      {"dds.sec.auth.library.path", plugin_path("auth")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.crypto.library.path", plugin_path("crypto")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.access.library.path", plugin_path("ac")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.auth.identity_ca", file_uri(f.ca_certificate)},
      {"dds.sec.auth.identity_certificate", file_uri(f.certificate)},
      {"dds.sec.auth.private_key", file_uri(f.private_key)},
      {"dds.sec.access.permissions_ca", file_uri(f.ca_certificate)},
      {"dds.sec.access.governance", file_uri(f.governance)},
      {"dds.sec.access.permissions", file_uri(f.permissions)},
  };
  for (const auto& [name, value] : properties) dds_qset_prop(qos, name, value.c_str());
}

std::string security_config_xml(const security::IdentityFiles& f) {
  const auto library = [](const char* name, const char* kind) {
    return "<Library path=\"" + plugin_path(name) + "\" initFunction=\"init_" + kind +
           "\" finalizeFunction=\"finalize_" + kind + "\"/>";
  };
  return "<Security>\n  <Authentication>\n    " + library("auth", "authentication") +
         "\n    <IdentityCA>" + file_uri(f.ca_certificate) +
         "</IdentityCA>\n    <IdentityCertificate>" + file_uri(f.certificate) +
         "</IdentityCertificate>\n    <PrivateKey>" + file_uri(f.private_key) +
         "</PrivateKey>\n  </Authentication>\n  <AccessControl>\n    " +
         library("ac", "access_control") + "\n    <PermissionsCA>" + file_uri(f.ca_certificate) +
         "</PermissionsCA>\n    <Governance>" + file_uri(f.governance) +
         "</Governance>\n    <Permissions>" + file_uri(f.permissions) +
         "</Permissions>\n  </AccessControl>\n  <Cryptographic>\n    " +
         library("crypto", "crypto") + "\n  </Cryptographic>\n</Security>\n";
}

Participant::Participant(const DomainOptions& options)
    : domain_(acquire_domain(options)), domain_id_(options.domain_id) {
  claim_identity(domain_id_, options.security ? options.security->identity : "");
  try {
    create(options);
  } catch (...) {
    release_identity(domain_id_);
    throw;
  }
}

void Participant::create(const DomainOptions& options) {
  const std::string where = "participant on domain " + std::to_string(options.domain_id);
  if (!options.security) {
    entity_ = Entity(
        check(dds_create_participant(options.domain_id, nullptr, nullptr), "create " + where));
    return;
  }
  const security::IdentityFiles& files = *options.security;
  const std::string cannot_join =
      "identity '" + files.identity + "' cannot join domain " + std::to_string(domain_id_) + ": ";
  // Checked here first: the plugins refuse a bad file with a code only.
  const auto problems = security::check_identity(files, domain_id_);
  if (!problems.empty()) {
    throw Error(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY, cannot_join + join(problems, "; "));
  }
  SecureParticipant secure{files, security::read_grant(files)};
  dds_qos_t* qos = dds_create_qos();
  set_security_properties(qos, files);
  const dds_entity_t handle = dds_create_participant(options.domain_id, qos, nullptr);
  dds_delete_qos(qos);
  entity_ =
      Entity(check(handle, "create " + where + " as identity '" + files.identity +
                               "' (the DDS-Security plugins refused it: run `armstack "
                               "security check " +
                               files.ca_certificate.parent_path().parent_path().string() + "`)"));
  identity_ = secure.grant.identity;  // the certificate's name, as authenticated
  const std::lock_guard lock(secure_mutex);
  secure_participants[handle] = std::move(secure);
}

Participant::~Participant() {
  if (!identity_.empty()) {
    const std::lock_guard lock(secure_mutex);
    secure_participants.erase(entity_.handle());
  }
  entity_.reset();
  release_identity(domain_id_);
}

dds_entity_t check_endpoint(dds_return_t rc, dds_entity_t participant, EndpointRole role,
                            const std::string& topic, const dds_qos_t* qos) {
  const char* what = role == EndpointRole::topic    ? "topic"
                     : role == EndpointRole::writer ? "writer"
                                                    : "reader";
  if (rc >= 0) return rc;
  std::string message =
      std::string("create ") + what + (role == EndpointRole::topic ? " " : " for ") + topic;
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    const std::vector<std::string> partitions = partitions_of(qos);
    const std::lock_guard lock(secure_mutex);
    const auto it = secure_participants.find(dds_get_participant(participant));
    if (it != secure_participants.end()) {
      const auto& [files, grant] = it->second;
      const bool writing = role == EndpointRole::writer;
      const char* right = role == EndpointRole::topic ? "publish or subscribe"
                          : writing                   ? "publish"
                                                      : "subscribe";
      std::vector<std::string> held;
      for (const auto& rule : writing ? grant.publish : grant.subscribe) {
        held.push_back(security::describe(rule));
      }
      message += ": DDS-Security refused it. Identity '" + files.identity + "' (" + grant.subject +
                 ") has no " + right + " grant for " + topic +
                 (role == EndpointRole::topic ? "" : " in " + describe_partitions(partitions)) +
                 " in " + files.permissions.string() + " (it may " +
                 (writing ? "publish " : "subscribe to ") +
                 (held.empty() ? std::string("nothing") : join(held, ", ")) +
                 "). Run this as an identity that has the grant, or add it to the topic table "
                 "(runtime::topics::endpoints_of) and renew with `armstack security init DIR "
                 "--deployment D`";
    }
  }
  throw Error(rc, message);
}

}  // namespace armstack::dds
