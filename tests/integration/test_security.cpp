// The secure per_service deployment (DDS-Security) against real intruders,
// each a process of its own: a goal and a program run; an authenticated
// identity without the operator's grant, one of another CA and a plain
// participant cannot move the arm; a bad identity fails at start with the
// reason; a loopback capture shows no joint-state value; a secure run is
// recorded and replayed into a secure domain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "armstack/log/mcap_reader.hpp"
#include "armstack/security/keystore.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;
using testing::Process;

std::string logs_dir() {
  return std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/security/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

bool wait_for_output(Process& process, const std::string& text,
                     std::chrono::seconds timeout = 30s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (process.output().find(text) != std::string::npos) return true;
    if (process.poll()) return false;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

const std::string kDeployment = "deploy/per_service_secure.pbtxt";

// A keystore for the secure deployment on `domain`, made by the command line.
testing::CommandResult init_keystore(const std::string& dir, uint32_t domain,
                                     const std::string& deployment = kDeployment) {
  return testing::run_command(
      {testing::bin("armstack"), "security", "init", dir, "--deployment",
       testing::source_path(deployment), "--domain", std::to_string(domain)},
      {}, 60s);
}

class SecureDeployment : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::remove_all(logs_dir());
    fs::create_directories(logs_dir());
    keystore_ = logs_dir() + "/keystore";
    const auto r = init_keystore(keystore_, domain_.id());
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  }
  void TearDown() override {
    if (launcher_) {
      EXPECT_EQ(launcher_->stop(60s), 0) << launcher_->output();
    }
  }

  void launch(const std::string& deployment = kDeployment) {
    launcher_.emplace(
        std::vector<std::string>{testing::bin("armstack"), "launch",
                                 testing::source_path(deployment), "--domain",
                                 std::to_string(domain_.id()), "--security", keystore_},
        std::map<std::string, std::string>{}, logs_dir() + "/launch.log");
    ASSERT_TRUE(wait_for_output(*launcher_, "all services ready", 60s)) << launcher_->output();
  }

  // The command line as the operator (or `identity`) of this keystore.
  testing::CommandResult cli(std::vector<std::string> args, const std::string& identity = "",
                             std::chrono::seconds timeout = 60s) const {
    std::vector<std::string> argv{testing::bin("armstack")};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--robot", "arm3r", "--domain", std::to_string(domain_.id())});
    std::map<std::string, std::string> env{{"ARMSTACK_SECURITY", keystore_}};
    if (!identity.empty()) env["ARMSTACK_IDENTITY"] = identity;
    return testing::run_command(argv, env, timeout);
  }

  // The arm's joint positions (one sample per joint), read as the operator.
  std::vector<double> joints() const {
    const auto r = testing::run_command(
        {testing::bin("armstack"), "topic", "echo", "arm3r/joint_state", "--count", "30", "--json",
         "--wait", "10", "--domain", std::to_string(domain_.id()), "--security", keystore_},
        {}, 30s);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    std::map<uint32_t, double> latest;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      const json sample = json::parse(line);
      latest[sample["joint"].get<uint32_t>()] = sample["position_rad"].get<double>();
    }
    std::vector<double> out;
    for (const auto& [joint, position] : latest) out.push_back(position);
    EXPECT_EQ(out.size(), 3u) << r.out;
    return out;
  }

  // goal_intruder in a process of its own: writes goal `id` for 2 s.
  static json intrude(uint32_t domain, uint64_t id, std::vector<std::string> identity = {}) {
    std::vector<std::string> argv{testing::bin("goal_intruder"), std::to_string(domain),
                                  std::to_string(id), "2"};
    argv.insert(argv.end(), identity.begin(), identity.end());
    const auto r = testing::run_command(argv, {}, 60s);
    return r.out.empty() ? json{{"error", "no output: " + r.err}} : json::parse(r.out);
  }

  testing::TestDomain domain_;
  std::string keystore_;
  std::optional<Process> launcher_;
};

TEST_F(SecureDeployment, KeystoreIsIdempotentPrivateAndChecked) {
  const auto again = init_keystore(keystore_, domain_.id());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out.find("created"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("identity planner: kept"), std::string::npos) << again.out;
  for (const std::string id : {"planner", "ik", "controller", "motor_driver", "gripper", "operator",
                               "recorder", "replayer", "launcher"}) {
    const auto key = fs::path(keystore_) / "identities" / id / "key.pem";
    ASSERT_TRUE(fs::exists(key)) << key;
    EXPECT_EQ(fs::status(key).permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write)
        << key;
  }
  const auto check = testing::run_command(
      {testing::bin("armstack"), "security", "check", keystore_, "--deployment",
       testing::source_path(kDeployment), "--domain", std::to_string(domain_.id())},
      {}, 60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("identity controller: ok"), std::string::npos) << check.out;
  // Least privilege from the topic table: the controller writes its joints'
  // motor commands, in their partitions, and no goal.
  EXPECT_NE(check.out.find("arm3r/motor_command [joint0,joint1,joint2]"), std::string::npos)
      << check.out;
  // A check for the wrong domain names what differs.
  const auto wrong = testing::run_command(
      {testing::bin("armstack"), "security", "check", keystore_, "--deployment",
       testing::source_path(kDeployment), "--domain", std::to_string(domain_.id() + 1)},
      {}, 60s);
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.err.find("grants domain " + std::to_string(domain_.id())), std::string::npos)
      << wrong.err;
}

TEST_F(SecureDeployment, GoalAndProgramRunAndStatusNamesEachIdentity) {
  launch();
  const auto goal =
      cli({"goal", "--xyz", "0.3", "0.25", "0.55", "--duration", "1.0", "--wait", "--json"});
  ASSERT_EQ(goal.exit_code, 0) << goal.out << goal.err;
  const json result = json::parse(goal.out.substr(goal.out.rfind('{')));
  EXPECT_EQ(result["state"], "succeeded");
  EXPECT_LT(result.value("error_mm", 1e9), 1.0);
  const auto program =
      cli({"program", "run", testing::source_path("deploy/programs/pick_and_place.pbtxt"), "--wait",
           "--json"},
          "", 120s);
  ASSERT_EQ(program.exit_code, 0) << program.out << program.err;
  EXPECT_EQ(json::parse(program.out.substr(program.out.rfind('{')))["state"], "succeeded");
  const auto status = cli({"status", "--json"});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  std::set<std::pair<std::string, std::string>> identities;
  const json parsed = json::parse(status.out);
  for (const auto& s : parsed["services"]) {
    identities.insert({s["service"].get<std::string>(), s["identity"].get<std::string>()});
  }
  EXPECT_EQ(identities,
            (std::set<std::pair<std::string, std::string>>{{"planner", "planner"},
                                                           {"ik", "ik"},
                                                           {"controller", "controller"},
                                                           {"motor_driver", "motor_driver"},
                                                           {"gripper", "gripper"}}))
      << status.out;
}

// Authenticated, but not the operator: the goal writer is refused with the
// reason, nothing reaches the planner, and the arm stays where it is.
TEST_F(SecureDeployment, AnIdentityWithoutTheOperatorGrantCannotMoveTheArm) {
  launch();
  const auto before = joints();
  for (const std::string identity : {"recorder", "planner"}) {
    const auto r = cli({"goal", "--xyz", "0.3", "0.25", "0.55", "--wait"}, identity);
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("arm3r/goal"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Identity '" + identity + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no publish grant"), std::string::npos) << r.err;
    const json intruder = intrude(domain_.id(), 424242, {keystore_, identity});
    EXPECT_TRUE(intruder.contains("error")) << intruder;
  }
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(launcher_->output().find("goal 424242"), std::string::npos) << launcher_->output();
  EXPECT_EQ(launcher_->output().find("accepted"), std::string::npos) << launcher_->output();
  const auto after = joints();
  ASSERT_EQ(after.size(), before.size());
  for (size_t j = 0; j < after.size(); ++j) EXPECT_NEAR(after[j], before[j], 1e-4) << "joint " << j;
}

// Another CA's identity (with the very same names) and a plain participant
// match nothing: their goals never reach the planner, which logs every goal
// it takes.
TEST_F(SecureDeployment, AnotherCasParticipantAndAPlainOneSeeAndInjectNothing) {
  const std::string foreign = logs_dir() + "/foreign";
  ASSERT_EQ(init_keystore(foreign, domain_.id()).exit_code, 0);
  launch();
  const auto before = joints();
  const json plain = intrude(domain_.id(), 515151);
  const json other = intrude(domain_.id(), 616161, {foreign, "operator"});
  EXPECT_EQ(plain.value("matched_readers", 99), 0) << plain;
  EXPECT_GT(plain.value("written", 0), 10) << plain;
  EXPECT_EQ(other.value("matched_readers", 99), 0) << other;
  EXPECT_GT(other.value("written", 0), 10) << other;
  // The plain participant sees no topic of the secure domain.
  const auto list = testing::run_command({testing::bin("armstack"), "topic", "list", "--json",
                                          "--domain", std::to_string(domain_.id()), "--wait", "2"},
                                         {}, 30s);
  EXPECT_EQ(list.out.find("arm3r/"), std::string::npos) << list.out;
  std::this_thread::sleep_for(500ms);
  const std::string log = launcher_->output();
  EXPECT_EQ(log.find("goal 515151"), std::string::npos) << log;
  EXPECT_EQ(log.find("goal 616161"), std::string::npos) << log;
  const auto after = joints();
  ASSERT_EQ(after.size(), before.size());
  for (size_t j = 0; j < after.size(); ++j) EXPECT_NEAR(after[j], before[j], 1e-4) << "joint " << j;
  // The operator of this keystore, in the same run, does reach it.
  const json operator_goal = intrude(domain_.id(), 717171, {keystore_, "operator"});
  EXPECT_GE(operator_goal.value("matched_readers", 0), 1) << operator_goal;
  EXPECT_TRUE(wait_for_output(*launcher_, "goal 717171")) << launcher_->output();
}

// A service that cannot authenticate, or lacks a grant, exits at start
// naming the file or the topic, the identity and what to do.
TEST_F(SecureDeployment, ABadIdentityFailsAtStartWithTheReason) {
  const auto start = [&](const std::string& identity) {
    return testing::run_command(
        {testing::bin("armstack_planner"), "--robot", "arm3r", "--domain",
         std::to_string(domain_.id()), "--security", keystore_, "--identity", identity},
        {}, 30s);
  };
  security::Keystore store(keystore_);
  // Permissions edited by hand (one topic renamed): the signature breaks.
  const auto files = store.files("planner");
  std::string text = security::read_file(files.permissions);
  text.replace(text.find("arm3r/goal_status"), 17, "arm3r/goal_statuz");
  security::write_file(files.permissions, text, fs::perms::owner_read | fs::perms::owner_write);
  auto r = start("planner");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const std::string tampered = r.out + r.err;
  EXPECT_NE(tampered.find("identity 'planner' cannot join"), std::string::npos) << tampered;
  EXPECT_NE(tampered.find(files.permissions.string()), std::string::npos) << tampered;
  EXPECT_NE(tampered.find("was it edited?"), std::string::npos) << tampered;

  // A certificate that expired yesterday, signed by the right CA.
  const auto ik = store.files("ik");
  const auto now = security::Clock::now();
  security::write_file(
      ik.certificate,
      security::make_certificate(
          security::read_file(ik.private_key), {"ik"}, security::read_file(ik.ca_certificate),
          security::read_file(fs::path(keystore_) / "ca" / "key.pem"), {now - 48h, now - 24h}),
      fs::perms::owner_read | fs::perms::owner_write);
  r = start("ik");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const std::string expired = r.out + r.err;
  EXPECT_NE(expired.find("certificate has expired"), std::string::npos) << expired;
  EXPECT_NE(expired.find(ik.certificate.string()), std::string::npos) << expired;

  // A valid identity whose grant does not cover the planner's topics.
  r = start("gripper");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const std::string uncovered = r.out + r.err;
  EXPECT_NE(uncovered.find("Identity 'gripper'"), std::string::npos) << uncovered;
  EXPECT_NE(uncovered.find("arm3r/goal"), std::string::npos) << uncovered;
  EXPECT_NE(uncovered.find("grant"), std::string::npos) << uncovered;

  // `armstack security check` names both broken identities; `init` repairs.
  const std::vector<std::string> check{testing::bin("armstack"),
                                       "security",
                                       "check",
                                       keystore_,
                                       "--deployment",
                                       testing::source_path(kDeployment),
                                       "--domain",
                                       std::to_string(domain_.id())};
  r = testing::run_command(check, {}, 60s);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(files.permissions.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(ik.certificate.string()), std::string::npos) << r.err;
  ASSERT_EQ(init_keystore(keystore_, domain_.id()).exit_code, 0);
  r = testing::run_command(check, {}, 60s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// Every 8-byte run of `payload` with at least six distinct byte values:
// a double's bytes (the mantissa of a joint angle) are such a run, a
// padding or header run of zeros is not.
std::vector<std::string> distinctive_runs(const std::string& payload) {
  std::vector<std::string> runs;
  for (size_t i = 4; i + 8 <= payload.size(); i += 8) {  // after the encapsulation header
    const std::string run = payload.substr(i, 8);
    if (std::set<char>(run.begin(), run.end()).size() >= 6) runs.push_back(run);
  }
  return runs;
}

// The joint states of a run, as recorded (CDR bytes), and how many of their
// values a loopback capture of the same run holds in clear.
struct Exposure {
  size_t values = 0;
  size_t in_clear = 0;
};

// Only the domain's own ports (7400 + 250 domain, 250 of them): other tests
// running beside this one send plain joint states on loopback too, and an
// arm at rest at its start pose sends the same bytes in every run.
std::string domain_ports(uint32_t domain) {
  const uint32_t first = 7400 + 250 * domain;
  return "udp and portrange " + std::to_string(first) + "-" + std::to_string(first + 249);
}

class Capture {
 public:
  Capture(const std::string& pcap, uint32_t domain)
      : pcap_(pcap),
        process_(
            {"/usr/bin/tcpdump", "-i", "lo", "-U", "-w", pcap, "-s", "0", domain_ports(domain)}, {},
            pcap + ".log") {
    // tcpdump says so on stderr once it listens.
    wait_for_output(process_, "listening on");
  }
  std::string stop() {
    process_.stop(10s);
    return security::read_file(pcap_);
  }

 private:
  std::string pcap_;
  Process process_;
};

// Each recorded message of `topic`, as bytes.
std::vector<std::string> recorded(const std::string& mcap, const std::string& topic) {
  std::vector<std::string> out;
  const log::McapReader reader(mcap);
  reader.for_each_message([&](const log::MessageView& m) {
    const auto* channel = reader.channel(m.channel_id);
    if (channel == nullptr || channel->topic != topic) return;
    out.emplace_back(reinterpret_cast<const char*>(m.data.data()), m.data.size());
  });
  return out;
}

Exposure exposure(const std::string& mcap, const std::string& captured) {
  Exposure e;
  for (const auto& message : recorded(mcap, "arm3r/joint_state")) {
    for (const auto& run : distinctive_runs(message)) {
      ++e.values;
      if (captured.find(run) != std::string::npos) ++e.in_clear;
    }
  }
  return e;
}

// A capture on loopback of a secure run holds none of the joint states' bytes
// (encrypted); the same capture of a plain run, in the same test, holds most
// of them, which shows the search would find them.
TEST_F(SecureDeployment, ALoopbackCaptureShowsNoJointStateInClear) {
  if (::geteuid() != 0 || ::access("/usr/bin/tcpdump", X_OK) != 0) {
    GTEST_SKIP() << "needs root and tcpdump (scripts/setup installs it)";
  }
  const auto run = [&](bool secure, const std::string& name) {
    testing::TestDomain domain;
    const std::string store = logs_dir() + "/keystore-" + name;
    if (secure) {
      EXPECT_EQ(init_keystore(store, domain.id()).exit_code, 0);
    }
    std::vector<std::string> argv{
        testing::bin("armstack"), "launch",
        testing::source_path(secure ? kDeployment : "deploy/per_service.pbtxt"), "--domain",
        std::to_string(domain.id())};
    if (secure) argv.insert(argv.end(), {"--security", store});
    Process launcher(argv, {}, logs_dir() + "/launch-" + name + ".log");
    EXPECT_TRUE(wait_for_output(launcher, "all services ready", 60s)) << launcher.output();
    Capture capture(logs_dir() + "/" + name + ".pcap", domain.id());
    std::vector<std::string> record{testing::bin("armstack"),
                                    "record",
                                    "-o",
                                    logs_dir() + "/" + name + ".mcap",
                                    "--force",
                                    "--topics",
                                    "arm3r/joint_state",
                                    "--duration",
                                    "2",
                                    "--quiet",
                                    "--domain",
                                    std::to_string(domain.id())};
    if (secure) record.insert(record.end(), {"--security", store});
    const auto r = testing::run_command(record, {}, 60s);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string captured = capture.stop();
    EXPECT_EQ(launcher.stop(60s), 0) << launcher.output();
    return exposure(logs_dir() + "/" + name + ".mcap", captured);
  };
  const Exposure plain = run(false, "plain");
  const Exposure secure = run(true, "secure");
  std::printf("joint-state values in clear on loopback: plain %zu of %zu, secure %zu of %zu\n",
              plain.in_clear, plain.values, secure.in_clear, secure.values);
  ASSERT_GT(plain.values, 1000u);
  EXPECT_GT(plain.in_clear, plain.values / 2) << "the search would not find clear values";
  ASSERT_GT(secure.values, 1000u);
  EXPECT_EQ(secure.in_clear, 0u);
}

// The recorder (identity recorder, which writes nothing) records a secure
// run; the log replays (identity replayer) into another secure domain, where
// the operator of that domain's keystore reads the joint states.
TEST_F(SecureDeployment, RecorderRecordsASecureRunThatReplaysIntoASecureDomain) {
  launch();
  const std::string mcap = logs_dir() + "/secure.mcap";
  Process recorder(
      {testing::bin("armstack"), "record", "-o", mcap, "--force", "--duration", "8", "--robot",
       "arm3r", "--domain", std::to_string(domain_.id()), "--security", keystore_},
      {}, logs_dir() + "/record.log");
  ASSERT_TRUE(wait_for_output(recorder, "record: arm3r/joint_state")) << recorder.output();
  const auto goal = cli({"goal", "--xyz", "0.3", "0.25", "0.55", "--duration", "1.0", "--wait"});
  EXPECT_EQ(goal.exit_code, 0) << goal.err;
  ASSERT_EQ(recorder.wait(60s), 0) << recorder.output();
  EXPECT_NE(recorder.output().find("no health published"), std::string::npos) << recorder.output();
  std::map<std::string, size_t> counts;
  for (const std::string topic :
       {"arm3r/joint_state", "arm3r/goal_status", "arm3r/motor_command"}) {
    counts[topic] = recorded(mcap, topic).size();
  }
  EXPECT_GT(counts["arm3r/joint_state"], 1000u);
  EXPECT_GT(counts["arm3r/goal_status"], 0u);
  EXPECT_GT(counts["arm3r/motor_command"], 1000u) << "the per-joint partitions were not recorded";

  testing::TestDomain replay_domain;
  const std::string replay_store = logs_dir() + "/replay-keystore";
  ASSERT_EQ(init_keystore(replay_store, replay_domain.id()).exit_code, 0);
  Process replay(
      {testing::bin("armstack"), "replay", mcap, "--topics", "arm3r/joint_state", "--domain",
       std::to_string(replay_domain.id()), "--security", replay_store, "--wait", "10"},
      {}, logs_dir() + "/replay.log");
  const auto echo = testing::run_command(
      {testing::bin("armstack"), "topic", "echo", "arm3r/joint_state", "--count", "50", "--json",
       "--wait", "20", "--domain", std::to_string(replay_domain.id()), "--security", replay_store},
      {}, 60s);
  EXPECT_EQ(echo.exit_code, 0) << echo.err;
  EXPECT_EQ(std::count(echo.out.begin(), echo.out.end(), '\n'), 50) << echo.out << echo.err;
  replay.stop(10s);
}

}  // namespace
}  // namespace armstack
