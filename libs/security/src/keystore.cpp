#include "armstack/security/keystore.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace armstack::security {
namespace fs = std::filesystem;
namespace {

constexpr auto kPrivate = fs::perms::owner_read | fs::perms::owner_write;
constexpr auto kPublic = kPrivate | fs::perms::group_read | fs::perms::others_read;

const char* kHowToRenew = "renew it with `armstack security init DIR --deployment D --force`";

std::string ca_subject_name() {
  return "armstack CA";
}

bool same_rules(const Grant& a, const Grant& b) {
  const auto same = [](const std::vector<TopicRule>& x, const std::vector<TopicRule>& y) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i) {
      if (x[i].topics != y[i].topics || x[i].partitions != y[i].partitions) return false;
    }
    return true;
  };
  return a.domain == b.domain && same(a.publish, b.publish) && same(a.subscribe, b.subscribe);
}

}  // namespace

void write_file(const fs::path& path, const std::string& text, fs::perms mode) {
  fs::create_directories(path.parent_path());
  const fs::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    // Restrict before writing, so a key is never readable by others.
    fs::permissions(temp, mode, fs::perm_options::replace);
    out << text;
    out.close();
    if (!out) throw Error("cannot write " + temp.string());
  }
  fs::rename(temp, path);
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

IdentityFiles Keystore::files(const std::string& identity) const {
  const fs::path id = dir_ / "identities" / identity;
  return {identity,       dir_ / "ca" / "cert.pem", id / "cert.pem",
          id / "key.pem", dir_ / "governance.p7s",  id / "permissions.p7s"};
}

std::vector<std::string> Keystore::identities() const {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir_ / "identities", ec)) {
    if (entry.is_directory()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool Keystore::has_ca() const {
  return fs::exists(dir_ / "ca" / "cert.pem") && fs::exists(dir_ / "ca" / "key.pem");
}

std::string Keystore::ensure_ca(const InitOptions& options) {
  const fs::path cert = dir_ / "ca" / "cert.pem";
  const fs::path key = dir_ / "ca" / "key.pem";
  if (!options.force && has_ca()) {
    const auto info = read_certificate(read_file(cert));
    if (info.not_after > Clock::now()) return "kept";
  }
  const bool renewing = has_ca();
  const std::string key_pem = generate_private_key();
  const std::string cert_pem =
      make_ca_certificate(key_pem, {ca_subject_name()}, Validity::from_now(options.valid_days));
  write_file(key, key_pem, kPrivate);
  write_file(cert, cert_pem, kPublic);
  return renewing ? "renewed" : "created";
}

std::string Keystore::ensure_governance(uint32_t domain, const InitOptions& options) {
  const auto f = files("");
  if (!options.force && fs::exists(f.governance)) {
    const auto content = smime_verify(read_file(f.governance), read_file(f.ca_certificate));
    if (content.error.empty() && check_governance_document(content.text, domain).empty()) {
      return "kept";
    }
  }
  const bool existed = fs::exists(f.governance);
  write_file(f.governance,
             smime_sign(governance_document(domain), read_file(f.ca_certificate),
                        read_file(dir_ / "ca" / "key.pem")),
             kPublic);
  return existed ? "renewed" : "created";
}

std::string Keystore::ensure_identity(Grant grant, const InitOptions& options) {
  const IdentityFiles f = files(grant.identity);
  const std::string ca_pem = read_file(f.ca_certificate);
  const std::string ca_key_pem = read_file(dir_ / "ca" / "key.pem");
  std::string what;
  const bool usable =
      !options.force && fs::exists(f.certificate) && fs::exists(f.private_key) &&
      verify_certificate(read_file(f.certificate), ca_pem).empty() &&
      verify_key_matches(read_file(f.private_key), read_file(f.certificate)).empty();
  if (usable) {
    what = "kept";
  } else {
    const bool existed = fs::exists(f.certificate);
    const std::string key_pem = generate_private_key();
    write_file(f.private_key, key_pem, kPrivate);
    write_file(f.certificate,
               make_certificate(key_pem, {grant.identity}, ca_pem, ca_key_pem,
                                Validity::from_now(options.valid_days)),
               kPublic);
    what = existed ? "renewed" : "created";
  }
  const auto info = read_certificate(read_file(f.certificate));
  grant.subject = info.subject;
  // The grant lives as long as the certificate it names.
  grant.validity = {info.not_before, info.not_after};
  if (what == "kept" && fs::exists(f.permissions)) {
    const auto content = smime_verify(read_file(f.permissions), ca_pem);
    if (content.error.empty()) {
      try {
        const Grant existing = parse_permissions_document(content.text);
        if (existing.subject == grant.subject && same_rules(existing, grant) &&
            existing.validity.not_after > Clock::now()) {
          return what;
        }
      } catch (const Error&) {  // rewritten below
      }
    }
    what = "kept, permissions updated";
  }
  write_file(f.permissions, smime_sign(permissions_document(grant), ca_pem, ca_key_pem), kPublic);
  return what;
}

Grant read_grant(const IdentityFiles& files) {
  const auto content = smime_verify(read_file(files.permissions), read_file(files.ca_certificate));
  if (!content.error.empty()) throw Error(files.permissions.string() + ": " + content.error);
  try {
    return parse_permissions_document(content.text);
  } catch (const Error& e) {
    throw Error(files.permissions.string() + ": not a permissions document: " + e.what());
  }
}

std::vector<std::string> check_identity(const IdentityFiles& f, uint32_t domain,
                                        Clock::time_point now) {
  std::vector<std::string> problems;
  const auto missing = [&](const fs::path& p, const char* what) {
    if (fs::exists(p)) return false;
    problems.push_back(std::string(what) + " " + p.string() +
                       " is missing: create the keystore with `armstack security init DIR "
                       "--deployment D`");
    return true;
  };
  // Every missing file named, not just the first.
  bool any_missing = false;
  for (const auto& [path, what] :
       {std::pair{&f.ca_certificate, "the CA certificate"},
        std::pair{&f.certificate, "the certificate"}, std::pair{&f.private_key, "the private key"},
        std::pair{&f.governance, "the governance document"},
        std::pair{&f.permissions, "the permissions document"}}) {
    any_missing = missing(*path, what) || any_missing;
  }
  if (any_missing) return problems;
  try {
    const std::string ca_pem = read_file(f.ca_certificate);
    const std::string cert_pem = read_file(f.certificate);
    if (const auto e = verify_certificate(cert_pem, ca_pem, now); !e.empty()) {
      problems.push_back("the certificate " + f.certificate.string() + " is refused by the CA " +
                         f.ca_certificate.string() + ": " + e + "; " + kHowToRenew);
    }
    if ((fs::status(f.private_key).permissions() &
         (fs::perms::group_all | fs::perms::others_all)) != fs::perms::none) {
      problems.push_back("the private key " + f.private_key.string() +
                         " can be read by others: chmod 600 it");
    }
    if (const auto e = verify_key_matches(read_file(f.private_key), cert_pem); !e.empty()) {
      problems.push_back(f.private_key.string() + ": " + e + "; " + kHowToRenew);
    }
    const auto governance = smime_verify(read_file(f.governance), ca_pem);
    if (!governance.error.empty()) {
      problems.push_back("the governance document " + f.governance.string() + ": " +
                         governance.error + " (was it edited? " + kHowToRenew + ")");
    } else if (const auto e = check_governance_document(governance.text, domain); !e.empty()) {
      problems.push_back("the governance document " + f.governance.string() + ": " + e);
    }
    const auto permissions = smime_verify(read_file(f.permissions), ca_pem);
    if (!permissions.error.empty()) {
      problems.push_back("the permissions document " + f.permissions.string() + ": " +
                         permissions.error + " (was it edited? " + kHowToRenew + ")");
      return problems;
    }
    const Grant grant = parse_permissions_document(permissions.text);
    const auto subject = read_certificate(cert_pem).subject;
    if (grant.subject != subject) {
      problems.push_back("the permissions document " + f.permissions.string() + " grants " +
                         grant.subject + ", the certificate is " + subject + "; " + kHowToRenew);
    }
    if (grant.domain != domain) {
      problems.push_back("the permissions document " + f.permissions.string() + " grants domain " +
                         std::to_string(grant.domain) + ", not domain " + std::to_string(domain) +
                         ": make the keystore for this domain (`armstack security init DIR "
                         "--deployment D --domain " +
                         std::to_string(domain) + "`)");
    }
    if (now < grant.validity.not_before || now >= grant.validity.not_after) {
      problems.push_back("the grant in " + f.permissions.string() + " is valid from " +
                         xml_time(grant.validity.not_before) + " to " +
                         xml_time(grant.validity.not_after) + " (UTC), not now; " + kHowToRenew);
    }
  } catch (const Error& e) {
    problems.push_back(e.what());
  }
  return problems;
}

}  // namespace armstack::security
