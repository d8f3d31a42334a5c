#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "armstack/security/keystore.hpp"

namespace armstack::security {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/armstack-security-XXXXXX";
    path_ = ::mkdtemp(pattern);
  }
  ~TempDir() { fs::remove_all(path_); }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct Ca {
  std::string key = generate_private_key();
  // Valid since three days ago, so certificates of the past can be checked.
  std::string cert = make_ca_certificate(
      key, {"test CA"},
      {Clock::now() - std::chrono::hours(72), Clock::now() + std::chrono::hours(24)});
};

TEST(Pki, CertificateChainsToItsCaOnly) {
  const Ca ca;
  const Ca other;
  const std::string key = generate_private_key();
  const std::string cert =
      make_certificate(key, {"planner"}, ca.cert, ca.key, Validity::from_now(1));
  EXPECT_EQ(verify_certificate(cert, ca.cert), "");
  EXPECT_NE(verify_certificate(cert, other.cert), "");
  EXPECT_EQ(verify_key_matches(key, cert), "");
  EXPECT_NE(verify_key_matches(generate_private_key(), cert), "");
  const auto info = read_certificate(cert);
  EXPECT_EQ(info.subject, "CN=planner,O=armstack");
  EXPECT_EQ(info.common_name, "planner");
  EXPECT_EQ(info.subject, Subject{"planner"}.rfc2253());
}

TEST(Pki, ExpiredCertificateIsRefusedWithTheReason) {
  const Ca ca;
  const auto now = Clock::now();
  const std::string cert =
      make_certificate(generate_private_key(), {"old"}, ca.cert, ca.key, {now - 48h, now - 24h});
  EXPECT_NE(verify_certificate(cert, ca.cert).find("expired"), std::string::npos)
      << verify_certificate(cert, ca.cert);
  EXPECT_EQ(verify_certificate(cert, ca.cert, now - 36h), "");
}

TEST(Pki, SmimeSignatureCoversTheText) {
  const Ca ca;
  const Ca other;
  const std::string text = "<dds>\n  <permissions/>\n</dds>\n";
  const std::string signed_text = smime_sign(text, ca.cert, ca.key);
  EXPECT_NE(signed_text.find("multipart/signed"), std::string::npos);
  const auto ok = smime_verify(signed_text, ca.cert);
  EXPECT_EQ(ok.error, "");
  EXPECT_EQ(ok.text, text);
  EXPECT_NE(smime_verify(signed_text, other.cert).error, "");
  std::string tampered = signed_text;
  tampered.replace(tampered.find("<permissions/>"), 14, "<permissionz/>");
  EXPECT_NE(smime_verify(tampered, ca.cert).error, "");
  EXPECT_NE(smime_verify("not smime at all", ca.cert).error, "");
}

TEST(Documents, PermissionsRoundTripAndDecideLikeThePlugin) {
  Grant grant;
  grant.identity = "controller_j0";
  grant.subject = "CN=controller_j0,O=armstack";
  grant.validity = Validity::from_now(1);
  grant.domain = 7;
  grant.publish = {{{"arm3r/motor_command"}, {"joint0"}}, {{"arm3r/health"}, {}}};
  grant.subscribe = {{{"*"}, {"*"}}};
  const Grant back = parse_permissions_document(permissions_document(grant));
  EXPECT_EQ(back.subject, grant.subject);
  EXPECT_EQ(back.identity, "controller_j0");
  EXPECT_EQ(back.domain, 7u);
  ASSERT_EQ(back.publish.size(), 2u);
  EXPECT_EQ(back.publish[0].partitions, std::vector<std::string>{"joint0"});
  EXPECT_TRUE(back.publish[1].partitions.empty());
  EXPECT_EQ(xml_time(back.validity.not_after), xml_time(grant.validity.not_after));

  EXPECT_TRUE(back.allows(Access::kPublish, "arm3r/motor_command", {"joint0"}));
  EXPECT_FALSE(back.allows(Access::kPublish, "arm3r/motor_command", {"joint1"}));
  EXPECT_FALSE(back.allows(Access::kPublish, "arm3r/motor_command", {"joint0", "joint1"}));
  EXPECT_FALSE(back.allows(Access::kPublish, "arm3r/motor_command"));  // default partition
  EXPECT_TRUE(back.allows(Access::kPublish, "arm3r/health"));
  EXPECT_FALSE(back.allows(Access::kPublish, "arm3r/health", {"joint0"}));
  EXPECT_FALSE(back.allows(Access::kPublish, "arm3r/goal"));
  EXPECT_TRUE(back.allows(Access::kSubscribe, "arm3r/goal"));
  EXPECT_TRUE(back.allows(Access::kSubscribe, "arm3r/motor_command", {"joint2"}));
}

TEST(Documents, GovernanceProtectsEverything) {
  const std::string xml = governance_document(3);
  EXPECT_EQ(check_governance_document(xml, 3), "");
  EXPECT_NE(check_governance_document(xml, 4), "");
  std::string weak = xml;
  weak.replace(weak.find("<data_protection_kind>ENCRYPT"), 29, "<data_protection_kind>NONE");
  EXPECT_NE(check_governance_document(weak, 3).find("data_protection_kind"), std::string::npos);
}

TEST(Keystore, IdempotentPrivateAndRenewedOnForce) {
  const TempDir dir;
  Keystore store(dir.path());
  const InitOptions options;
  EXPECT_EQ(store.ensure_ca(options), "created");
  EXPECT_EQ(store.ensure_governance(0, options), "created");
  Grant grant;
  grant.identity = "planner";
  grant.publish = {{{"arm3r/goal_status"}, {}}};
  EXPECT_EQ(store.ensure_identity(grant, options), "created");
  const auto files = store.files("planner");
  const std::string cert = read_file(files.certificate);
  EXPECT_EQ(fs::status(files.private_key).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(dir.path() / "ca" / "key.pem").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(check_identity(files, 0), std::vector<std::string>{});

  EXPECT_EQ(store.ensure_ca(options), "kept");
  EXPECT_EQ(store.ensure_governance(0, options), "kept");
  EXPECT_EQ(store.ensure_identity(grant, options), "kept");
  EXPECT_EQ(read_file(files.certificate), cert);
  grant.subscribe = {{{"arm3r/goal"}, {}}};
  EXPECT_EQ(store.ensure_identity(grant, options), "kept, permissions updated");
  EXPECT_TRUE(read_grant(files).allows(Access::kSubscribe, "arm3r/goal"));
  EXPECT_EQ(store.ensure_governance(1, options), "renewed");  // another domain

  InitOptions force;
  force.force = true;
  EXPECT_EQ(store.ensure_ca(force), "renewed");
  // The old certificate no longer chains to the new CA: named, with the fix.
  const auto problems = check_identity(files, 0);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find(files.certificate.string()), std::string::npos);
  EXPECT_NE(problems.front().find("--force"), std::string::npos);
  store.ensure_governance(0, force);
  EXPECT_EQ(store.ensure_identity(grant, force), "renewed");
  EXPECT_EQ(check_identity(files, 0), std::vector<std::string>{});
  EXPECT_EQ(store.identities(), std::vector<std::string>{"planner"});
}

TEST(Keystore, TamperedPermissionsAndLooseKeyAreNamed) {
  const TempDir dir;
  Keystore store(dir.path());
  store.ensure_ca({});
  store.ensure_governance(0, {});
  Grant grant;
  grant.identity = "ik";
  grant.publish = {{{"arm3r/joint_trajectory"}, {}}};
  store.ensure_identity(grant, {});
  const auto files = store.files("ik");
  std::string text = read_file(files.permissions);
  text.replace(text.find("arm3r/joint_trajectory"), 22, "arm3r/motor_command___");
  write_file(files.permissions, text, fs::perms::owner_read | fs::perms::owner_write);
  fs::permissions(files.private_key, fs::perms::others_read, fs::perm_options::add);
  const auto problems = check_identity(files, 0);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].find("chmod 600"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find(files.permissions.string()), std::string::npos) << problems[1];
  EXPECT_NE(problems[1].find("signature"), std::string::npos) << problems[1];
  EXPECT_THROW(read_grant(files), Error);
}

TEST(Keystore, MissingFilesSayHowToCreateThem) {
  const TempDir dir;
  const auto problems = check_identity(Keystore(dir.path()).files("operator"), 0);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("armstack security init"), std::string::npos);
}

}  // namespace
}  // namespace armstack::security
