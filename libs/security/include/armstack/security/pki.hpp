#pragma once
// The keys, certificates and S/MIME signatures DDS-Security needs, made and
// checked with the OpenSSL library. PEM text in and out; nothing here knows
// of DDS or of files.
#include <chrono>
#include <stdexcept>
#include <string>

namespace armstack::security {

using Clock = std::chrono::system_clock;

// An OpenSSL call failed: what was being done, and OpenSSL's own reason.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Validity {
  Clock::time_point not_before;
  Clock::time_point not_after;
  // From a little before now (clock skew between hosts) for `days`.
  static Validity from_now(int days);
};

// A certificate's subject: O=<organization>, CN=<common_name>.
struct Subject {
  std::string common_name;
  std::string organization = "armstack";
  // "CN=…,O=…": the form DDS-Security permissions name a subject in.
  [[nodiscard]] std::string rfc2253() const;
};

// A new EC P-256 private key (PKCS#8 PEM), the curve the DDS-Security
// builtin plugins support besides RSA-2048.
std::string generate_private_key();

// A self-signed CA certificate for `key`.
std::string make_ca_certificate(const std::string& key_pem, const Subject& subject,
                                const Validity& validity);

// A certificate for `subject_key_pem`'s public key, signed by the CA.
std::string make_certificate(const std::string& subject_key_pem, const Subject& subject,
                             const std::string& ca_certificate_pem, const std::string& ca_key_pem,
                             const Validity& validity);

struct CertificateInfo {
  std::string subject;  // RFC 2253, e.g. "CN=planner,O=armstack"
  std::string common_name;
  std::string issuer;
  Clock::time_point not_before;
  Clock::time_point not_after;
};
CertificateInfo read_certificate(const std::string& certificate_pem);

// "" when `certificate_pem` is signed by the CA and valid at `now`; else why not.
std::string verify_certificate(const std::string& certificate_pem, const std::string& ca_pem,
                               Clock::time_point now = Clock::now());

// "" when the private key belongs to the certificate; else why not.
std::string verify_key_matches(const std::string& key_pem, const std::string& certificate_pem);

// `text` signed by the CA as S/MIME (multipart/signed, text/plain content),
// the form DDS-Security governance and permissions documents take.
std::string smime_sign(const std::string& text, const std::string& ca_certificate_pem,
                       const std::string& ca_key_pem);

struct SmimeContent {
  std::string error;  // "" when the signature holds
  std::string text;   // the signed document
};
SmimeContent smime_verify(const std::string& smime, const std::string& ca_pem);

// "2026-12-23T21:06:28" (UTC), as DDS-Security documents write times.
std::string xml_time(Clock::time_point t);

}  // namespace armstack::security
