// DDS-Security on real participants (Cyclone's builtin plugins): who may
// create which endpoint, who sees whose data, and what a refusal says.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "armstack/dds/topic.hpp"
#include "armstack/security/keystore.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using security::Grant;
using security::Keystore;

class SecureDds : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/armstack-secure-dds-XXXXXX";
    dir_ = ::mkdtemp(pattern);
    make_store(dir_ / "main");
    make_store(dir_ / "other");  // another CA, same identity names
  }
  void TearDown() override { fs::remove_all(dir_); }

  void make_store(const fs::path& path) {
    Keystore store(path);
    store.ensure_ca({});
    store.ensure_governance(domain_.id(), {});
    store.ensure_identity(grant("writer", {{{"arm3r/goal"}, {}}}, {}), {});
    store.ensure_identity(grant("reader", {}, {{{"arm3r/goal"}, {}}}), {});
    store.ensure_identity(grant("pair", {{{"arm3r/goal"}, {}}}, {{{"arm3r/goal"}, {}}}), {});
    store.ensure_identity(grant("bystander", {}, {{{"arm3r/health"}, {}}}), {});
  }

  Grant grant(const std::string& identity, std::vector<security::TopicRule> publish,
              std::vector<security::TopicRule> subscribe) const {
    Grant g;
    g.identity = identity;
    g.domain = domain_.id();
    g.publish = std::move(publish);
    g.subscribe = std::move(subscribe);
    return g;
  }

  DomainOptions as(const std::string& identity, const std::string& store = "main") const {
    DomainOptions options(domain_.id());
    options.security = Keystore(dir_ / store).files(identity);
    return options;
  }

  // Writes goals for `how_long`; returns how many `reader` took.
  static size_t delivered(Writer<armstack_GoalPose>& writer, Reader<armstack_GoalPose>& reader,
                          std::chrono::milliseconds how_long) {
    size_t taken = 0;
    const auto until = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < until) {
      armstack_GoalPose goal{};
      goal.goal_id = 1;
      writer.write(goal);
      std::this_thread::sleep_for(20ms);
      taken += reader.take_each([](const armstack_GoalPose&, const dds_sample_info_t&) {});
    }
    return taken;
  }

  testing::TestDomain domain_;
  fs::path dir_;
};

TEST_F(SecureDds, GrantedWriterReachesGrantedReader) {
  // One identity per process and domain (Cyclone): identities against each
  // other are tested across processes (tests/integration/test_security.cpp).
  Participant participant(as("pair"));
  EXPECT_EQ(participant.identity(), "pair");
  Writer<armstack_GoalPose> writer(participant, "arm3r/goal", profile("command"));
  Reader<armstack_GoalPose> reader(participant, "arm3r/goal", profile("command"));
  ASSERT_TRUE(writer.wait_for_readers(1, 20s)) << "the authenticated pair never matched";
  EXPECT_GT(delivered(writer, reader, 500ms), 0u);
}

TEST_F(SecureDds, TopicWithoutAnyGrantFailsNamingTopicIdentityAndGrant) {
  Participant bystander(as("bystander"));
  try {
    Writer<armstack_GoalPose> writer(bystander, "arm3r/goal", profile("command"));
    FAIL() << "a writer without a publish grant was created";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::not_allowed_by_security) << what;
    EXPECT_NE(what.find("arm3r/goal"), std::string::npos) << what;
    EXPECT_NE(what.find("'bystander'"), std::string::npos) << what;
    EXPECT_NE(what.find("no publish or subscribe grant"), std::string::npos) << what;
  }
}

TEST_F(SecureDds, WriterWithOnlyASubscribeGrantFailsNamingWhatItMayDo) {
  Participant reader_side(as("reader"));
  Reader<armstack_GoalPose> reader(reader_side, "arm3r/goal", profile("command"));
  try {
    Writer<armstack_GoalPose> writer(reader_side, "arm3r/goal", profile("command"));
    FAIL() << "a writer with only a subscribe grant was created";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("has no publish grant for arm3r/goal in the default partition"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("permissions.p7s"), std::string::npos) << what;
    EXPECT_NE(what.find("it may publish nothing"), std::string::npos) << what;
  }
}

TEST_F(SecureDds, ASecondIdentityOrAPlainParticipantInTheSameProcessIsRefusedWithTheReason) {
  Participant first(as("writer"));
  for (const auto& second : {as("reader"), DomainOptions(domain_.id())}) {
    try {
      Participant p(second);
      FAIL() << "a second identity joined the same domain in the same process";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("one identity per process and domain"),
                std::string::npos)
          << e.what();
    }
  }
  Participant same(as("writer"));  // the same identity again is fine
  EXPECT_EQ(same.identity(), "writer");
}

TEST_F(SecureDds, ExpiredOrTamperedIdentityIsRefusedBeforeJoining) {
  Keystore store(dir_ / "main");
  const auto files = store.files("reader");
  std::string permissions = security::read_file(files.permissions);
  permissions.replace(permissions.find("arm3r/goal"), 10, "arm3r/gold");
  security::write_file(files.permissions, permissions,
                       fs::perms::owner_read | fs::perms::owner_write);
  try {
    Participant p(as("reader"));
    FAIL() << "a tampered permissions document was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("identity 'reader' cannot join domain"), std::string::npos) << what;
    EXPECT_NE(what.find(files.permissions.string()), std::string::npos) << what;
    EXPECT_NE(what.find("was it edited?"), std::string::npos) << what;
  }

  // A certificate that expired yesterday, signed by the right CA.
  const auto now = security::Clock::now();
  const auto writer_files = store.files("writer");
  const std::string key = security::read_file(writer_files.private_key);
  security::write_file(
      writer_files.certificate,
      security::make_certificate(key, {"writer"}, security::read_file(writer_files.ca_certificate),
                                 security::read_file(dir_ / "main" / "ca" / "key.pem"),
                                 {now - 48h, now - 24h}),
      fs::perms::owner_read | fs::perms::owner_write);
  try {
    Participant p(as("writer"));
    FAIL() << "an expired certificate was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("certificate has expired"), std::string::npos) << what;
    EXPECT_NE(what.find(writer_files.certificate.string()), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace armstack::dds
