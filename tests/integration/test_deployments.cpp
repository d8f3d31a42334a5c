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
                                           "two_robots"));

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
    const std::string va = "va" + id, vc = "vc" + id;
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

  std::string arm_, cell_;
  std::vector<Process> launchers_;
};

TEST_F(TwoHosts, GoalSucceedsWithServicesSplitAcrossTwoHosts) {
  testing::TestDomain domain;
  const std::string deployment = testing::source_path("deploy/two_hosts.pbtxt");
  const std::string out = logs_dir() + "/emit";
  for (const char* host : {"arm", "cell"}) {
    const auto r = testing::run_command(
        {testing::bin("armstack"), "deploy", "emit", deployment, "--host", host, "-o", out}, {},
        30s);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(".service"), std::string::npos) << r.out;
  }
  std::ifstream config(out + "/cyclonedds-cell.xml");
  const std::string xml((std::istreambuf_iterator<char>(config)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find(R"(<NetworkInterface address="10.77.0.2"/>)"), std::string::npos) << xml;
  EXPECT_NE(xml.find(R"(<Peer address="10.77.0.1"/>)"), std::string::npos) << xml;

  for (const auto& [ns, host] : {std::pair{arm_, "arm"}, std::pair{cell_, "cell"}}) {
    std::vector<std::string> argv = in(ns);
    argv.insert(argv.end(), {testing::bin("armstack"), "launch", deployment, "--host", host,
                             "--domain", std::to_string(domain.id())});
    launchers_.emplace_back(argv, std::map<std::string, std::string>{},
                            logs_dir() + "/launch-" + host + ".log");
  }
  for (auto& l : launchers_) ASSERT_TRUE(wait_for_output(l, "all services ready")) << l.output();
  const json result = goal(domain.id(), "arm3r", {"0.3", "0.2", "0.6"}, in(cell_),
                           {"--dds-config", out + "/cyclonedds-cell.xml"});
  EXPECT_EQ(result["state"], "succeeded");
  EXPECT_LT(result.value("error_mm", 1e9), 1.0);
  for (auto& l : launchers_) stop_launcher(l);
  launchers_.clear();
}

}  // namespace
}  // namespace armstack
