// The same goal scenario under every shipped deployment, started with
// `armstack launch`: a goal injected, reached within 1 mm, succeeded. Also
// restarts after a crash, and two hosts in network namespaces.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "armstack/testing/process.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using testing::Process;

std::string logs_dir() {
  return std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// Waits until `process`'s output contains `text` (it prints it when the
// event happens); false when it exits or 30 s pass.
bool wait_for_output(Process& process, const std::string& text, int occurrences = 1) {
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string out = process.output();
    size_t count = 0;
    for (size_t at = out.find(text); at != std::string::npos; at = out.find(text, at + 1)) ++count;
    if (count >= static_cast<size_t>(occurrences)) return true;
    if (process.poll()) return false;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

// PIDs the launcher reported starting.
std::vector<pid_t> started_pids(const std::string& output) {
  std::vector<pid_t> pids;
  const std::regex started(R"(started \S+ \(pid (\d+)\))");
  for (std::sregex_iterator it(output.begin(), output.end(), started), end; it != end; ++it) {
    pids.push_back(static_cast<pid_t>(std::stoi((*it)[1])));
  }
  return pids;
}

// Stops the launcher (SIGTERM) with the time its own shutdown may take: it
// stops its processes one by one, in reverse order, each given 5 s before
// SIGKILL, and a starved host stretches each. Then nothing it started may be
// left; a leftover fails the test and is killed by its PID, so no test leaves
// a process behind.
void stop_launcher(Process& launcher) {
  const auto pids = started_pids(launcher.output());
  const auto grace = std::chrono::milliseconds(5000 * static_cast<int64_t>(pids.size()) + 10000);
  EXPECT_EQ(launcher.stop(grace), 0) << launcher.output();
  EXPECT_FALSE(pids.empty()) << launcher.output();
  for (pid_t pid : pids) {
    if (::kill(pid, 0) != 0) continue;
    ADD_FAILURE() << "pid " << pid << " still runs after the launcher stopped";
    // Only one of ours (a PID may have been reused since it was reported).
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec);
    if (!ec && exe.parent_path() == std::filesystem::path(testing::bin("armstack")).parent_path()) {
      ::kill(pid, SIGKILL);
    }
  }
}

json goal(uint32_t domain, const std::string& robot, const std::vector<std::string>& xyz,
          std::vector<std::string> prefix = {}, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = std::move(prefix);
  argv.insert(argv.end(), {testing::bin("armstack"), "goal", "--robot", robot, "--domain",
                           std::to_string(domain), "--xyz", xyz[0], xyz[1], xyz[2], "--duration",
                           "1.0", "--wait", "--json"});
  argv.insert(argv.end(), extra.begin(), extra.end());
  const auto r = testing::run_command(argv, {}, 60s);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  return r.out.empty() ? json{} : json::parse(r.out.substr(r.out.rfind('{')));
}

class Deployments : public ::testing::TestWithParam<std::string> {};

TEST_P(Deployments, GoalSucceedsWithinOneMillimetre) {
  testing::TestDomain domain;
  Process launcher(
      {testing::bin("armstack"), "launch", testing::source_path("deploy/" + GetParam() + ".pbtxt"),
       "--domain", std::to_string(domain.id())},
      {}, logs_dir() + "/launch.log");
  ASSERT_TRUE(wait_for_output(launcher, "all services ready")) << launcher.output();
  const bool fivebar = GetParam() == "fivebar";
  const json first = fivebar ? goal(domain.id(), "fivebar", {"0.04", "0.29", "0"})
                             : goal(domain.id(), "arm3r", {"0.3", "0.25", "0.55"});
  EXPECT_EQ(first["state"], "succeeded");
  EXPECT_LT(first.value("error_mm", 1e9), 1.0);
  if (GetParam() == "two_robots") {
    const json second = goal(domain.id(), "fivebar", {"0.04", "0.29", "0"});
    EXPECT_EQ(second["state"], "succeeded");
    EXPECT_LT(second.value("error_mm", 1e9), 1.0);
  }
  stop_launcher(launcher);  // and nothing it started is left
}

INSTANTIATE_TEST_SUITE_P(Shipped, Deployments,
                         ::testing::Values("per_service", "all_in_one", "per_joint", "fivebar",
                                           "two_robots", "per_service_ros2"));

// per_service_logged under `armstack launch`, recording into `dir` (emptied).
Process launch_logged(const testing::TestDomain& domain, const std::string& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return Process(
      {testing::bin("armstack"), "launch", testing::source_path("deploy/per_service_logged.pbtxt"),
       "--domain", std::to_string(domain.id())},
      {{"ARMSTACK_RECORD_DIR", dir}}, logs_dir() + "/launch.log");
}

// The logger as one of a deployment's processes: the goal's run is in its file.
TEST(Launcher, LoggedDeploymentRecordsTheRunWithoutLosses) {
  testing::TestDomain domain;
  const std::string dir = logs_dir() + "/recordings";
  Process launcher = launch_logged(domain, dir);
  ASSERT_TRUE(wait_for_output(launcher, "all services ready")) << launcher.output();
  const json result = goal(domain.id(), "arm3r", {"0.3", "0.25", "0.55"});
  EXPECT_EQ(result["state"], "succeeded");
  stop_launcher(launcher);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".mcap") files.push_back(e.path().string());
  }
  ASSERT_EQ(files.size(), 1u) << launcher.output();
  const auto info =
      testing::run_command({testing::bin("armstack"), "log", "info", files[0], "--json"}, {}, 30s);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const json j = json::parse(info.out);
  EXPECT_EQ(j["losses"]["lost"], 0);
  EXPECT_EQ(j["losses"]["queue_dropped"], 0);
  std::map<std::string, uint64_t> counts;
  for (const auto& t : j["topics"]) counts[t["topic"]] = t["message_count"];
  EXPECT_EQ(counts["arm3r/goal"], 1u);
  EXPECT_GT(counts["arm3r/joint_state"], 1000u);
  EXPECT_GT(counts["arm3r/motor_command"], 1000u);
}

// A killed logger loses at most what it had not flushed: its file is
// recovered (the original kept beside it) and its restart writes a new file
// instead of replacing the old one.
TEST(Launcher, AKilledLoggerLosesOnlyItsOpenChunkAndItsRestartWritesANewFile) {
  testing::TestDomain domain;
  const std::string dir = logs_dir() + "/recordings";
  Process launcher = launch_logged(domain, dir);
  ASSERT_TRUE(wait_for_output(launcher, "all services ready")) << launcher.output();
  EXPECT_EQ(goal(domain.id(), "arm3r", {"0.3", "0.25", "0.55"})["state"], "succeeded");
  std::this_thread::sleep_for(1s);  // past the recorder's 0.5 s flush interval
  std::smatch m;
  const std::string out = launcher.output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(started logger \(pid (\d+)\))"))) << out;
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stoi(m[1])), SIGKILL), 0);  // by its PID
  ASSERT_TRUE(wait_for_output(launcher, "ready: logger (logger, pid")) << launcher.output();
  ASSERT_TRUE(wait_for_output(launcher, ", restart 1)")) << launcher.output();
  EXPECT_EQ(goal(domain.id(), "arm3r", {"0.35", "0.2", "0.5"})["state"], "succeeded");
  stop_launcher(launcher);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".mcap") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return std::filesystem::last_write_time(a) < std::filesystem::last_write_time(b);
  });
  ASSERT_EQ(files.size(), 2u) << launcher.output();
  // The killed logger's file (the first) needs recovery; the original stays.
  const auto damaged =
      testing::run_command({testing::bin("armstack"), "log", "info", files[0]}, {}, 30s);
  EXPECT_NE(damaged.exit_code, 0) << damaged.out;
  const auto size_before = std::filesystem::file_size(files[0]);
  const auto rec =
      testing::run_command({testing::bin("armstack"), "log", "recover", files[0]}, {}, 30s);
  ASSERT_EQ(rec.exit_code, 0) << rec.out << rec.err;
  ASSERT_TRUE(std::filesystem::exists(files[0] + ".orig")) << rec.out;
  EXPECT_EQ(std::filesystem::file_size(files[0] + ".orig"), size_before);
  const auto first =
      testing::run_command({testing::bin("armstack"), "log", "info", files[0], "--json"}, {}, 30s);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const json first_info = json::parse(first.out);
  std::map<std::string, uint64_t> counts;
  for (const auto& t : first_info["topics"]) counts[t["topic"]] = t["message_count"];
  EXPECT_EQ(counts["arm3r/goal"], 1u) << first.out;  // flushed before the kill
  EXPECT_GT(counts["arm3r/joint_state"], 1000u) << first.out;
  const auto second =
      testing::run_command({testing::bin("armstack"), "log", "info", files[1], "--json"}, {}, 30s);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const json second_info = json::parse(second.out);
  counts.clear();
  for (const auto& t : second_info["topics"]) counts[t["topic"]] = t["message_count"];
  EXPECT_EQ(counts["arm3r/goal"], 1u) << second.out;
}

TEST(Launcher, RestartsACrashedServiceAndTheNextGoalSucceeds) {
  testing::TestDomain domain;
  Process launcher(
      {testing::bin("armstack"), "launch", testing::source_path("deploy/per_service.pbtxt"),
       "--domain", std::to_string(domain.id())},
      {}, logs_dir() + "/launch.log");
  ASSERT_TRUE(wait_for_output(launcher, "all services ready")) << launcher.output();
  const std::smatch match = [&] {
    static std::string out;
    out = launcher.output();
    std::smatch m;
    std::regex_search(out, m, std::regex(R"(started controller \(pid (\d+)\))"));
    return m;
  }();
  ASSERT_EQ(match.size(), 2u) << launcher.output();
  const pid_t controller = static_cast<pid_t>(std::stoi(match[1]));
  ASSERT_EQ(::kill(controller, SIGKILL), 0);  // by its PID, as the launcher reported it
  ASSERT_TRUE(wait_for_output(launcher, "controller exited (signal 9); restarting"))
      << launcher.output();
  ASSERT_TRUE(wait_for_output(launcher, "ready: controller (controller, pid")) << launcher.output();
  ASSERT_TRUE(wait_for_output(launcher, ", restart 1)")) << launcher.output();
  const json next = goal(domain.id(), "arm3r", {"0.3", "-0.25", "0.5"});
  EXPECT_EQ(next["state"], "succeeded");
  EXPECT_LT(next.value("error_mm", 1e9), 1.0);
  stop_launcher(launcher);
}

TEST(Launcher, DryRunPrintsThePlanAndStartsNothing) {
  const auto r = testing::run_command({testing::bin("armstack"), "launch",
                                       testing::source_path("deploy/per_joint.pbtxt"), "--dry-run"},
                                      {}, 30s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("9 processes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("armstack_controller --robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--joints 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--qos health:lease_ms=2000"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("started"), std::string::npos);
}

TEST(Launcher, BadDeploymentsAreExplained) {
  const std::string dir = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/deployments";
  std::filesystem::create_directories(dir);
  std::filesystem::copy(
      testing::source_path("deploy/robots"), dir + "/robots",
      std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  const std::string file = dir + "/bad.pbtxt";
  std::ofstream(file) << "name: \"bad\"\nrobots: \"robots/arm3r.pbtxt\"\n"
                         "processes { name: \"c\" services: \"controler\" }\n"
                         "processes { name: \"d\" services: \"motor_driver\" joints: 7 }\n";
  const auto r =
      testing::run_command({testing::bin("armstack"), "launch", file, "--dry-run"}, {}, 30s);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(file + ":3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown service 'controler'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has no joint 7"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has no planner"), std::string::npos) << r.err;
}

// Two hosts = two network namespaces joined by a veth pair, with addresses
// that exist only inside them. Everything is removed afterwards.
class TwoHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0 || ::access("/usr/sbin/ip", X_OK) != 0) {
      GTEST_SKIP() << "needs root and iproute2 to create network namespaces";
    }
    const std::string id = std::to_string(::getpid());
    arm_ = "armstack-" + id + "-arm";
    cell_ = "armstack-" + id + "-cell";
    va_ = "va" + id;
    vc_ = "vc" + id;
    const std::string& va = va_;
    const std::string& vc = vc_;
    for (const std::vector<std::string>& cmd : std::vector<std::vector<std::string>>{
             {"netns", "add", arm_},
             {"netns", "add", cell_},
             {"link", "add", va, "type", "veth", "peer", "name", vc},
             {"link", "set", va, "netns", arm_},
             {"link", "set", vc, "netns", cell_},
             {"-n", arm_, "addr", "add", "10.77.0.1/24", "dev", va},
             {"-n", cell_, "addr", "add", "10.77.0.2/24", "dev", vc},
             {"-n", arm_, "link", "set", va, "up"},
             {"-n", cell_, "link", "set", vc, "up"},
             {"-n", arm_, "link", "set", "lo", "up"},
             {"-n", cell_, "link", "set", "lo", "up"}}) {
      std::vector<std::string> argv{"/usr/sbin/ip"};
      argv.insert(argv.end(), cmd.begin(), cmd.end());
      const auto r = testing::run_command(argv, {}, 10s);
      ASSERT_EQ(r.exit_code, 0) << "ip " << cmd[0] << " " << cmd[1] << ": " << r.err;
    }
  }

  void TearDown() override {
    for (auto& p : launchers_) p.stop(60s);  // they stop their processes one by one
    launchers_.clear();
    for (const auto& ns : {arm_, cell_}) {
      if (!ns.empty()) testing::run_command({"/usr/sbin/ip", "netns", "del", ns}, {}, 10s);
    }
  }

  std::vector<std::string> in(const std::string& ns) {
    return {"/usr/sbin/ip", "netns", "exec", ns};
  }

  // `ip ARGS` (or `ip netns exec NS CMD...` with in()), which must succeed.
  static void ip(const std::vector<std::string>& args) {
    std::vector<std::string> argv{"/usr/sbin/ip"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = testing::run_command(argv, {}, 10s);
    ASSERT_EQ(r.exit_code, 0) << "ip " << args[0] << " " << args[1] << ": " << r.err;
  }

  // Emits both hosts' configurations into `out` and launches both hosts
  // on `domain`, each in its namespace; returns when all are ready.
  // `security`: the keystore of the secure deployment (both hosts read it:
  // the namespaces share this machine's files).
  void launch_hosts(const testing::TestDomain& domain, const std::string& out,
                    const std::string& file = "deploy/two_hosts.pbtxt",
                    const std::string& security = "") {
    const std::string deployment = testing::source_path(file);
    for (const char* host : {"arm", "cell"}) {
      const auto r = testing::run_command(
          {testing::bin("armstack"), "deploy", "emit", deployment, "--host", host, "-o", out}, {},
          30s);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_NE(r.out.find(".service"), std::string::npos) << r.out;
    }
    for (const auto& [ns, host] : {std::pair{arm_, "arm"}, std::pair{cell_, "cell"}}) {
      std::vector<std::string> argv = in(ns);
      argv.insert(argv.end(), {testing::bin("armstack"), "launch", deployment, "--host", host,
                               "--domain", std::to_string(domain.id())});
      if (!security.empty()) argv.insert(argv.end(), {"--security", security});
      launchers_.emplace_back(argv, std::map<std::string, std::string>{},
                              logs_dir() + "/launch-" + host + ".log");
    }
    for (auto& l : launchers_) ASSERT_TRUE(wait_for_output(l, "all services ready")) << l.output();
  }

  // A client in the cell's namespace, as an operator at the cell computer.
  std::vector<std::string> cell_client(const testing::TestDomain& domain, const std::string& out,
                                       std::vector<std::string> args) {
    std::vector<std::string> argv = in(cell_);
    argv.push_back(testing::bin("armstack"));
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--robot", "arm3r", "--domain", std::to_string(domain.id()),
                             "--dds-config", out + "/cyclonedds-cell.xml"});
    return argv;
  }

  std::string arm_, cell_, va_, vc_;
  std::vector<Process> launchers_;
};

TEST_F(TwoHosts, GoalSucceedsWithServicesSplitAcrossTwoHosts) {
  testing::TestDomain domain;
  const std::string out = logs_dir() + "/emit";
  launch_hosts(domain, out);
  std::ifstream config(out + "/cyclonedds-cell.xml");
  const std::string xml((std::istreambuf_iterator<char>(config)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find(R"(<NetworkInterface address="10.77.0.2"/>)"), std::string::npos) << xml;
  EXPECT_NE(xml.find(R"(<Peer address="10.77.0.1"/>)"), std::string::npos) << xml;
  const json result = goal(domain.id(), "arm3r", {"0.3", "0.2", "0.6"}, in(cell_),
                           {"--dds-config", out + "/cyclonedds-cell.xml"});
  EXPECT_EQ(result["state"], "succeeded");
  EXPECT_LT(result.value("error_mm", 1e9), 1.0);
  for (auto& l : launchers_) stop_launcher(l);
  launchers_.clear();
}

// two_hosts_secure: each process its own DDS-Security identity across the
// veth link; the operator at the cell moves the arm, a plain client there
// finds no planner.
TEST_F(TwoHosts, SecureGoalSucceedsAcrossTwoHostsAndAPlainClientSeesNothing) {
  testing::TestDomain domain;
  const std::string out = logs_dir() + "/emit";
  const std::string keystore = logs_dir() + "/keystore";
  std::filesystem::remove_all(keystore);
  const auto init =
      testing::run_command({testing::bin("armstack"), "security", "init", keystore, "--deployment",
                            testing::source_path("deploy/two_hosts_secure.pbtxt"), "--domain",
                            std::to_string(domain.id())},
                           {}, 60s);
  ASSERT_EQ(init.exit_code, 0) << init.out << init.err;
  launch_hosts(domain, out, "deploy/two_hosts_secure.pbtxt", keystore);
  const json result = goal(domain.id(), "arm3r", {"0.3", "0.2", "0.6"}, in(cell_),
                           {"--dds-config", out + "/cyclonedds-cell.xml", "--security", keystore});
  EXPECT_EQ(result["state"], "succeeded");
  EXPECT_LT(result.value("error_mm", 1e9), 1.0);
  std::vector<std::string> plain = cell_client(
      domain, out, {"goal", "--xyz", "0.3", "0.2", "0.6", "--wait", "--ready-timeout", "3"});
  const auto r = testing::run_command(plain, {}, 60s);
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;  // no planner seen
  for (auto& l : launchers_) stop_launcher(l);
  launchers_.clear();
}

// The link between the hosts cut for 2 s (`ip link set down`) 1 s into a
// 3 s LIN move: each side loses the other's health. The arm's controller
// holds where the reference is and aborts (its planner and ik stopped
// answering); the planner ends the goal with stage_lost (the controller and
// drivers stopped answering); the client on the cell exits 3 with that
// reason. Once the link is back, the next goal succeeds.
TEST_F(TwoHosts, ALinkCutMidMoveEndsSafeAndFinalAndRecovers) {
  testing::TestDomain domain;
  const std::string out = logs_dir() + "/emit";
  launch_hosts(domain, out);
  Process client(
      cell_client(domain, out,
                  {"goal", "--xyz", "0.3", "-0.2", "0.45", "--duration", "3.0", "--wait"}),
      {}, logs_dir() + "/client.log");
  ASSERT_TRUE(wait_for_output(client, "executing (controller)")) << client.output();
  std::this_thread::sleep_for(1s);
  const auto cut = std::chrono::steady_clock::now();
  ip({"-n", arm_, "link", "set", va_, "down"});
  std::optional<int> exit_code;
  double status_ms = 0;
  const auto poll_client = [&] {
    if (exit_code) return;
    exit_code = client.poll();
    if (exit_code) {
      status_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cut).count();
    }
  };
  while (std::chrono::steady_clock::now() - cut < 2s) {
    poll_client();
    std::this_thread::sleep_for(5ms);
  }
  ip({"-n", arm_, "link", "set", va_, "up"});
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!exit_code && std::chrono::steady_clock::now() < deadline) {
    poll_client();
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(exit_code) << "the client never ended\n" << client.output();
  std::printf("link cut: client exit %d %.0f ms after the cut\n", *exit_code, status_ms);
  EXPECT_EQ(*exit_code, 3) << client.output();
  // Twice the stage timeout and a busy host's margin (fault_matrix's bound).
  EXPECT_LT(status_ms, 2500.0) << client.output();
  const std::string text = client.output();
  EXPECT_NE(text.find("aborted (planner) reason stage_lost"), std::string::npos) << text;
  EXPECT_NE(text.find("stopped answering"), std::string::npos) << text;
  // The arm side made itself safe on its own, with the cell unreachable.
  EXPECT_NE(launchers_[0].output().find("stopped answering"), std::string::npos)
      << launchers_[0].output();
  EXPECT_NE(launchers_[0].output().find("holding"), std::string::npos) << launchers_[0].output();
  // Recovery: discovery across the link again, then a goal as usual.
  const auto r =
      testing::run_command(cell_client(domain, out,
                                       {"goal", "--xyz", "0.35", "0.2", "0.5", "--duration", "1.0",
                                        "--wait", "--json", "--ready-timeout", "30"}),
                           {}, 90s);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  for (auto& l : launchers_) stop_launcher(l);
  launchers_.clear();
}

// A move across a lossy link: 20 % of the packets each way dropped by
// nftables in the namespaces, and 50 ms of delay each way where the kernel
// has tc netem (this VM's has not: CONFIG_NET_SCH_NETEM is off, so the
// test says so and runs with the loss alone). Reliable topics repair the
// loss; the goal succeeds within a millimetre.
TEST_F(TwoHosts, AMoveAcrossALossyLinkSucceeds) {
  if (::access("/usr/sbin/nft", X_OK) != 0) GTEST_SKIP() << "needs nftables (scripts/setup)";
  testing::TestDomain domain;
  const std::string out = logs_dir() + "/emit";
  launch_hosts(domain, out);
  bool delayed = true;
  for (const auto& [ns, dev] : {std::pair{arm_, va_}, std::pair{cell_, vc_}}) {
    const auto netem =
        testing::run_command({"/usr/sbin/ip", "netns", "exec", ns, "/usr/sbin/tc", "qdisc", "add",
                              "dev", dev, "root", "netem", "delay", "50ms"},
                             {}, 10s);
    delayed = delayed && netem.exit_code == 0;
    for (const std::vector<std::string>& rule :
         {std::vector<std::string>{"add", "table", "inet", "armstack_loss"},
          {"add", "chain", "inet", "armstack_loss", "out",
           "{ type filter hook output priority 0 ; }"},
          {"add", "rule", "inet", "armstack_loss", "out", "oifname", dev, "numgen", "random", "mod",
           "100", "<", "20", "drop"}}) {
      std::vector<std::string> argv = in(ns);
      argv.push_back("/usr/sbin/nft");
      argv.insert(argv.end(), rule.begin(), rule.end());
      const auto r = testing::run_command(argv, {}, 10s);
      // A kernel without nf_tables cannot drop packets this way: say so.
      if (r.exit_code != 0 && rule[1] == "table") {
        GTEST_SKIP() << "nft cannot create a table here (kernel without nf_tables?): " << r.err;
      }
      ASSERT_EQ(r.exit_code, 0) << "nft " << rule[0] << " " << rule[1] << ": " << r.err;
    }
  }
  std::printf("lossy link: 20 %% loss each way%s\n",
              delayed ? ", 50 ms delay each way" : "; no delay (this kernel has no tc netem)");
  const auto started = std::chrono::steady_clock::now();
  const auto r = testing::run_command(cell_client(domain, out,
                                                  {"goal", "--xyz", "0.3", "-0.2", "0.45",
                                                   "--duration", "2.0", "--wait", "--json"}),
                                      {}, 90s);
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << "\n" << launchers_[0].output();
  const json result = json::parse(r.out.substr(r.out.rfind('{')));
  std::printf("lossy link: a 2 s LIN goal %s in %.2f s, error %.3f mm\n",
              result.value("state", "?").c_str(), took_s, result.value("error_mm", -1.0));
  EXPECT_EQ(result["state"], "succeeded");
  EXPECT_LT(result.value("error_mm", 1e9), 1.0);
  for (auto& l : launchers_) stop_launcher(l);
  launchers_.clear();
}

}  // namespace
}  // namespace armstack
