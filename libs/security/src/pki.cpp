#include "armstack/security/pki.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <ctime>
#include <memory>

namespace armstack::security {
namespace {

template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509_free>>;
using NamePtr = std::unique_ptr<X509_NAME, Deleter<X509_NAME_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;
using ExtPtr = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION_free>>;

// OpenSSL's queued reasons, oldest first, cleared.
std::string openssl_reasons() {
  std::string reasons;
  while (const unsigned long code = ERR_get_error()) {
    char text[256];
    ERR_error_string_n(code, text, sizeof text);
    if (!reasons.empty()) reasons += "; ";
    reasons += text;
  }
  return reasons.empty() ? "no reason given" : reasons;
}

[[noreturn]] void fail(const std::string& what) {
  throw Error(what + " (OpenSSL: " + openssl_reasons() + ")");
}

template <class T>
T* check(T* p, const std::string& what) {
  if (p == nullptr) fail(what);
  return p;
}

void check(int ok, const std::string& what) {
  if (ok != 1) fail(what);
}

BioPtr memory_bio(const std::string& text) {
  return BioPtr(
      check(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())), "BIO_new_mem_buf"));
}

std::string bio_text(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return {data, static_cast<size_t>(size)};
}

KeyPtr read_key(const std::string& pem) {
  auto bio = memory_bio(pem);
  return KeyPtr(check(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr),
                      "read a PEM private key"));
}

X509Ptr read_x509(const std::string& pem) {
  auto bio = memory_bio(pem);
  return X509Ptr(
      check(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr), "read a PEM certificate"));
}

std::string write_x509(X509* cert) {
  BioPtr out(BIO_new(BIO_s_mem()));
  check(PEM_write_bio_X509(out.get(), cert), "write a PEM certificate");
  return bio_text(out.get());
}

std::string name_text(const X509_NAME* name) {
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), name, 0, XN_FLAG_RFC2253);
  return bio_text(out.get());
}

Clock::time_point from_asn1(const ASN1_TIME* t) {
  struct tm parts {};
  check(ASN1_TIME_to_tm(t, &parts), "read a certificate time");
  return Clock::from_time_t(timegm(&parts));
}

NamePtr make_name(const Subject& subject) {
  NamePtr name(check(X509_NAME_new(), "X509_NAME_new"));
  const auto add = [&](const char* field, const std::string& value) {
    check(X509_NAME_add_entry_by_txt(name.get(), field, MBSTRING_UTF8,
                                     reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                     0),
          std::string("set certificate field ") + field);
  };
  add("O", subject.organization);
  add("CN", subject.common_name);
  return name;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  ExtPtr ext(check(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value), "make a certificate extension"));
  check(X509_add_ext(cert, ext.get(), -1), "add a certificate extension");
}

// Everything but the issuer and signature: shared by CA and leaf certificates.
X509Ptr new_certificate(EVP_PKEY* public_key, const Subject& subject, const Validity& validity) {
  X509Ptr cert(check(X509_new(), "X509_new"));
  check(X509_set_version(cert.get(), 2), "set certificate version");
  unsigned char serial_bytes[16];
  check(RAND_bytes(serial_bytes, sizeof serial_bytes), "draw a serial number");
  serial_bytes[0] &= 0x7f;  // positive
  std::unique_ptr<BIGNUM, Deleter<BN_free>> serial(
      BN_bin2bn(serial_bytes, sizeof serial_bytes, nullptr));
  check(BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get())), "set serial number");
  check(ASN1_TIME_set(X509_getm_notBefore(cert.get()), Clock::to_time_t(validity.not_before)),
        "set notBefore");
  check(ASN1_TIME_set(X509_getm_notAfter(cert.get()), Clock::to_time_t(validity.not_after)),
        "set notAfter");
  check(X509_set_pubkey(cert.get(), public_key), "set the public key");
  auto name = make_name(subject);
  check(X509_set_subject_name(cert.get(), name.get()), "set the subject");
  return cert;
}

}  // namespace

Validity Validity::from_now(int days) {
  const auto now = Clock::now();
  return {now - std::chrono::hours(1), now + std::chrono::hours(24) * days};
}

std::string Subject::rfc2253() const {
  return "CN=" + common_name + ",O=" + organization;
}

std::string generate_private_key() {
  KeyPtr key(check(EVP_EC_gen("P-256"), "generate an EC P-256 key"));
  BioPtr out(BIO_new(BIO_s_mem()));
  check(PEM_write_bio_PrivateKey(out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr),
        "write a PEM private key");
  return bio_text(out.get());
}

std::string make_ca_certificate(const std::string& key_pem, const Subject& subject,
                                const Validity& validity) {
  auto key = read_key(key_pem);
  auto cert = new_certificate(key.get(), subject, validity);
  check(X509_set_issuer_name(cert.get(), X509_get_subject_name(cert.get())), "set the issuer");
  add_extension(cert.get(), cert.get(), NID_basic_constraints, "critical,CA:TRUE");
  add_extension(cert.get(), cert.get(), NID_key_usage,
                "critical,keyCertSign,cRLSign,digitalSignature");
  add_extension(cert.get(), cert.get(), NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), key.get(), EVP_sha256()) <= 0) fail("sign the CA certificate");
  return write_x509(cert.get());
}

std::string make_certificate(const std::string& subject_key_pem, const Subject& subject,
                             const std::string& ca_certificate_pem, const std::string& ca_key_pem,
                             const Validity& validity) {
  auto key = read_key(subject_key_pem);
  auto ca = read_x509(ca_certificate_pem);
  auto ca_key = read_key(ca_key_pem);
  auto cert = new_certificate(key.get(), subject, validity);
  check(X509_set_issuer_name(cert.get(), X509_get_subject_name(ca.get())), "set the issuer");
  add_extension(cert.get(), ca.get(), NID_basic_constraints, "critical,CA:FALSE");
  add_extension(cert.get(), ca.get(), NID_key_usage, "critical,digitalSignature,keyAgreement");
  if (X509_sign(cert.get(), ca_key.get(), EVP_sha256()) <= 0) fail("sign a certificate");
  return write_x509(cert.get());
}

CertificateInfo read_certificate(const std::string& certificate_pem) {
  auto cert = read_x509(certificate_pem);
  CertificateInfo info;
  info.subject = name_text(X509_get_subject_name(cert.get()));
  info.issuer = name_text(X509_get_issuer_name(cert.get()));
  char cn[256] = {};
  if (X509_NAME_get_text_by_NID(X509_get_subject_name(cert.get()), NID_commonName, cn, sizeof cn) >
      0) {
    info.common_name = cn;
  }
  info.not_before = from_asn1(X509_get0_notBefore(cert.get()));
  info.not_after = from_asn1(X509_get0_notAfter(cert.get()));
  return info;
}

std::string verify_certificate(const std::string& certificate_pem, const std::string& ca_pem,
                               Clock::time_point now) {
  X509Ptr cert;
  X509Ptr ca;
  try {
    cert = read_x509(certificate_pem);
    ca = read_x509(ca_pem);
  } catch (const Error& e) {
    return e.what();
  }
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
  X509_STORE_CTX_set_time(ctx.get(), 0, Clock::to_time_t(now));
  if (X509_verify_cert(ctx.get()) == 1) return "";
  ERR_clear_error();
  return X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
}

std::string verify_key_matches(const std::string& key_pem, const std::string& certificate_pem) {
  try {
    auto key = read_key(key_pem);
    auto cert = read_x509(certificate_pem);
    if (X509_check_private_key(cert.get(), key.get()) == 1) return "";
    ERR_clear_error();
    return "the private key does not belong to the certificate";
  } catch (const Error& e) {
    return e.what();
  }
}

std::string smime_sign(const std::string& text, const std::string& ca_certificate_pem,
                       const std::string& ca_key_pem) {
  auto ca = read_x509(ca_certificate_pem);
  auto key = read_key(ca_key_pem);
  constexpr int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  auto in = memory_bio(text);
  Pkcs7Ptr p7(check(PKCS7_sign(ca.get(), key.get(), nullptr, in.get(), flags), "S/MIME-sign"));
  BioPtr out(BIO_new(BIO_s_mem()));
  auto again = memory_bio(text);  // PKCS7_STREAM: the content is read while writing
  check(SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags), "write S/MIME");
  return bio_text(out.get());
}

SmimeContent smime_verify(const std::string& smime, const std::string& ca_pem) {
  SmimeContent result;
  try {
    auto ca = read_x509(ca_pem);
    auto in = memory_bio(smime);
    BIO* content_raw = nullptr;
    Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content_raw));
    BioPtr content(content_raw);
    if (!p7) {
      result.error = "not an S/MIME document (OpenSSL: " + openssl_reasons() + ")";
      return result;
    }
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    BioPtr out(BIO_new(BIO_s_mem()));
    // As the DDS-Security plugin verifies: the signer must chain to the CA.
    if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
      result.error = "the signature does not verify against the permissions CA (OpenSSL: " +
                     openssl_reasons() + ")";
      return result;
    }
    // S/MIME signs the canonical form, with CRLF line ends.
    for (const char c : bio_text(out.get())) {
      if (c != '\r') result.text += c;
    }
  } catch (const Error& e) {
    result.error = e.what();
  }
  return result;
}

std::string xml_time(Clock::time_point t) {
  const std::time_t seconds = Clock::to_time_t(t);
  struct tm parts {};
  gmtime_r(&seconds, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &parts);
  return text;
}

}  // namespace armstack::security
