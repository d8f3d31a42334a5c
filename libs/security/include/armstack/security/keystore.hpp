#pragma once
// A keystore on disk: one CA (identity and permissions CA in one), the
// governance document, and per identity a key, a certificate and a
// permissions document.
//
//   DIR/ca/cert.pem  DIR/ca/key.pem (0600)
//   DIR/governance.p7s
//   DIR/identities/NAME/{cert.pem, key.pem (0600), permissions.p7s}
#include <filesystem>
#include <string>
#include <vector>

#include "armstack/security/documents.hpp"

namespace armstack::security {

// The files one participant needs (DDS-Security builtin plugins' settings).
struct IdentityFiles {
  std::string identity;
  std::filesystem::path ca_certificate;  // identity CA and permissions CA
  std::filesystem::path certificate;
  std::filesystem::path private_key;
  std::filesystem::path governance;
  std::filesystem::path permissions;
};

struct InitOptions {
  bool force = false;    // renew the CA and every identity
  int valid_days = 365;  // of the CA, each certificate and each grant
};

class Keystore {
 public:
  explicit Keystore(std::filesystem::path dir) : dir_(std::move(dir)) {}

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] IdentityFiles files(const std::string& identity) const;
  [[nodiscard]] std::vector<std::string> identities() const;
  [[nodiscard]] bool has_ca() const;

  // Each returns what it did, for the user ("created", "kept", "renewed",
  // "updated the permissions"). Without force, what exists and holds is kept.
  std::string ensure_ca(const InitOptions& options);
  std::string ensure_governance(uint32_t domain, const InitOptions& options);
  // `grant` without subject or validity: they come from the certificate.
  std::string ensure_identity(Grant grant, const InitOptions& options);

 private:
  std::filesystem::path dir_;
};

// Every problem with one identity's files for `domain`, each a sentence
// naming the file and what to do; empty when they would let a participant
// join: files present and readable, key private (0600) and matching the
// certificate, the certificate signed by the CA and within its validity,
// governance and permissions signed by the CA and for `domain`, the grant
// for this certificate's subject and within its validity.
std::vector<std::string> check_identity(const IdentityFiles& files, uint32_t domain,
                                        Clock::time_point now = Clock::now());

// The identity's grant, read from its signed permissions document; throws
// Error naming the file when that cannot be done.
Grant read_grant(const IdentityFiles& files);

// Writes `text` to `path` atomically, with `mode` (e.g. 0600 for keys).
void write_file(const std::filesystem::path& path, const std::string& text,
                std::filesystem::perms mode);
std::string read_file(const std::filesystem::path& path);

}  // namespace armstack::security
