// armstack record / log on a multi-process stack: the services as separate
// processes on a private domain, goals sent with the CLI, the recording read
// back with `armstack log`.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "armstack/config/robot.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/mcap_writer.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/service_chain.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using testing::Process;

fs::path output_dir() {
  const fs::path dir = fs::path(ARMSTACK_TEST_OUTPUT_DIR) / "recording" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

testing::CommandResult armstack_cli(std::vector<std::string> args,
                                    const std::map<std::string, std::string>& env = {}) {
  args.insert(args.begin(), testing::bin("armstack"));
  return testing::run_command(args, env, 60s);
}

class Recording : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = output_dir();
    robot_ = config::load_robot(config_path_);
    env_ = {{"ARMSTACK_DOMAIN", std::to_string(domain_.id())}};
    testing::ServiceChainOptions chain;
    chain.robot_path = config_path_;
    chain.domain = domain_.id();
    chain.env = env_;
    chain.logs = dir_;
    chain.gripper = robot_.proto.has_gripper();
    chain_ = std::make_unique<testing::ServiceChain>(chain);
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_.id(), {}});
    ASSERT_TRUE(chain_->wait_ready(20s)) << "services not ready\n" << chain_->logs();
  }

  void TearDown() override {
    if (chain_) {
      EXPECT_EQ(chain_->stop(), "") << chain_->logs();
    }
  }

  testing::CommandResult goal(double x, double y, double z) {
    return armstack_cli({"goal", "--robot", config_path_, "--xyz", std::to_string(x),
                         std::to_string(y), std::to_string(z), "--duration", "1.0", "--json",
                         "--wait", "--domain", std::to_string(domain_.id())},
                        env_);
  }

  // The recorder, started and waited for until it records `topics` topics.
  Process start_recorder(const fs::path& file, size_t topics) {
    Process p(
        {testing::bin("armstack"), "record", "-o", file.string(), "--domain",
         std::to_string(domain_.id()), "--robot", config_path_, "--topics", robot_.name() + "/.*"},
        env_, dir_ / "record.log");
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    for (;;) {
      const std::string out = p.output();
      size_t n = 0;
      for (size_t pos = 0;
           (pos = out.find("record: " + robot_.name() + "/", pos)) != std::string::npos; ++pos) {
        ++n;
      }
      if (n >= topics) break;
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "recorder saw only " << n << " topics:\n" << out;
        break;
      }
      std::this_thread::sleep_for(20ms);
    }
    return p;
  }

  static nlohmann::json info(const fs::path& file) {
    const auto r = armstack_cli({"log", "info", file.string(), "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
  }

  static std::map<std::string, uint64_t> counts(const nlohmann::json& info) {
    std::map<std::string, uint64_t> m;
    for (const auto& t : info["topics"]) m[t["topic"]] = t["message_count"];
    return m;
  }

  testing::TestDomain domain_;
  std::string config_path_ = testing::source_path("deploy/robots/arm3r.pbtxt");
  config::RobotConfig robot_;
  fs::path dir_;
  std::map<std::string, std::string> env_;
  std::unique_ptr<testing::ServiceChain> chain_;
  std::unique_ptr<dds::Participant> participant_;
};

TEST_F(Recording, GoalRunIsRecordedCompletelyAndReadsBack) {
  // Goal 1 before recording: its goal_status samples (transient-local) must
  // still be in the file.
  const auto first = goal(0.3, -0.2, 0.6);
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  const uint64_t first_id = nlohmann::json::parse(first.out)["goal_id"];

  const fs::path file = dir_ / "run.mcap";
  // goal_status, joint_state, motor_command, health at least are live now.
  Process recorder = start_recorder(file, 4);
  const auto second = goal(0.35, 0.25, 0.55);
  ASSERT_EQ(second.exit_code, 0) << second.out << second.err;
  const uint64_t second_id = nlohmann::json::parse(second.out)["goal_id"];
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(recorder.stop(), 0) << recorder.output();
  EXPECT_NE(recorder.output().find("lost 0, queue drops 0, disk errors 0"), std::string::npos)
      << recorder.output();

  const auto j = info(file);
  ASSERT_FALSE(j.empty());
  auto c = counts(j);
  const std::string r = robot_.name() + "/";
  for (const char* leaf : {"goal", "goal_status", "cartesian_trajectory", "joint_trajectory",
                           "joint_state", "motor_command", "health"}) {
    EXPECT_TRUE(c.contains(r + leaf)) << "missing " << leaf << " in " << j.dump(1);
  }
  EXPECT_EQ(c[r + "goal"], 1u);
  EXPECT_EQ(c[r + "cartesian_trajectory"], 1u);  // LIN goal: one plan
  EXPECT_GE(c[r + "joint_trajectory"], 1u);
  // 1 kHz per joint for > 1 s.
  EXPECT_GT(c[r + "joint_state"], 1000u * robot_.joint_count());
  EXPECT_EQ(j["losses"]["lost"], 0);
  EXPECT_EQ(j["losses"]["queue_dropped"], 0);
  EXPECT_EQ(j["losses"]["disk_errors"], 0);
  // Every sample taken was written.
  const auto& losses = j["metadata"]["losses"];
  for (const auto& [topic, n] : c) {
    EXPECT_EQ(losses["topic." + topic + ".written"], std::to_string(n)) << topic;
    EXPECT_EQ(losses["topic." + topic + ".lost"], "0") << topic;
  }
  EXPECT_GE(j["chunk_count"].get<int>(), 1);
  EXPECT_GT(j["compression_ratio"].get<double>(), 1.0);
  EXPECT_EQ(j["metadata"]["armstack"]["robot"], robot_.name());
  const auto& gs = j["topics"];
  for (const auto& t : gs) {
    if (t["topic"] == r + "goal_status") {
      EXPECT_EQ(t["metadata"]["dds.durability"], "transient_local");
      EXPECT_EQ(t["type"], "armstack::GoalStatus");
    }
  }

  // echo: the goal's target; goal_status of both goals.
  const auto echo = armstack_cli({"log", "echo", file.string(), "--topic", r + "goal", "--json"});
  ASSERT_EQ(echo.exit_code, 0) << echo.err;
  const auto g = nlohmann::json::parse(echo.out.substr(0, echo.out.find('\n')));
  EXPECT_EQ(g["data"]["goal_id"], second_id);
  EXPECT_NEAR(g["data"]["position"]["x"].get<double>(), 0.35, 1e-9);
  EXPECT_NEAR(g["data"]["position"]["y"].get<double>(), 0.25, 1e-9);
  EXPECT_NEAR(g["data"]["position"]["z"].get<double>(), 0.55, 1e-9);
  const auto status =
      armstack_cli({"log", "echo", file.string(), "--topic", r + "goal_status", "--json"});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  bool first_seen = false, second_succeeded = false;
  std::istringstream lines(status.out);
  for (std::string line; std::getline(lines, line);) {
    const auto s = nlohmann::json::parse(line)["data"];
    if (s["goal_id"] == first_id) first_seen = true;
    if (s["goal_id"] == second_id && s["state"] == "GOAL_SUCCEEDED") second_succeeded = true;
  }
  EXPECT_TRUE(first_seen) << "the transient-local history of goal 1 is missing";
  EXPECT_TRUE(second_succeeded) << status.out;
  const auto limited = armstack_cli(
      {"log", "echo", file.string(), "--topic", r + "joint_state", "--json", "--limit", "5"});
  EXPECT_EQ(std::count(limited.out.begin(), limited.out.end(), '\n'), 5);

  // export: joint_state rows with the flattened columns.
  const fs::path csv = dir_ / "joint_state.csv";
  const auto exp = armstack_cli(
      {"log", "export", file.string(), "--topic", r + "joint_state", "--csv", "-o", csv.string()});
  ASSERT_EQ(exp.exit_code, 0) << exp.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "log_time_ns,publish_time_ns,sequence,stamp.source_time_ns,stamp.seq,joint,"
            "position_rad,velocity,motor_torque_nm,current_a,braked");
  uint64_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, c[r + "joint_state"]);
}

// Every message of `file` per topic, in file order (log time), as bytes and
// source timestamps; best-effort health is left out (it may drop by design).
std::map<std::string, std::vector<std::pair<std::vector<std::byte>, uint64_t>>> messages_of(
    const fs::path& file) {
  std::map<std::string, std::vector<std::pair<std::vector<std::byte>, uint64_t>>> out;
  const log::McapReader reader(file.string());
  reader.for_each_message_in_log_time_order([&](const log::MessageView& m) {
    const std::string topic = reader.channel(m.channel_id)->topic;
    if (topic.ends_with("/health")) return;
    out[topic].emplace_back(std::vector<std::byte>(m.data.begin(), m.data.end()), m.publish_time);
  });
  return out;
}

// Record a goal run, replay the file into a fresh bus with no services, and
// record that: the same samples, byte for byte, in the same order, with the
// same source timestamps. The replay announces the recorded type
// information, so the second recorder discovers the replayed topics.
TEST_F(Recording, RecordReplayRecordGivesTheSameSamplesInOrder) {
  const fs::path first = dir_ / "first.mcap", second = dir_ / "second.mcap";
  {
    Process recorder = start_recorder(first, 6);
    const auto r = goal(0.32, 0.2, 0.55);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_EQ(recorder.stop(), 0) << recorder.output();
  }
  testing::TestDomain fresh;
  Process recorder({testing::bin("armstack"), "record", "-o", second.string(), "--domain",
                    std::to_string(fresh.id()), "--topics", robot_.name() + "/.*"},
                   {}, dir_ / "record_again.log");
  // The recorder subscribes to each replayed topic after a type lookup:
  // the replay waits for all of them (up to 20 s) before the first message.
  const auto replay =
      armstack_cli({"replay", first.string(), "--domain", std::to_string(fresh.id()), "--exclude",
                    "health", "--wait", "20"});
  ASSERT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  EXPECT_EQ(replay.err.find("no reader of"), std::string::npos) << replay.err;
  std::this_thread::sleep_for(500ms);  // the last samples are in the recorder's queue
  EXPECT_EQ(recorder.stop(), 0) << recorder.output();

  const auto a = messages_of(first), b = messages_of(second);
  ASSERT_GE(a.size(), 6u);
  for (const auto& [topic, sent] : a) {
    ASSERT_TRUE(b.contains(topic)) << topic << " was not recorded again:\n" << recorder.output();
    const auto& again = b.at(topic);
    ASSERT_EQ(again.size(), sent.size()) << topic;
    for (size_t i = 0; i < sent.size(); ++i) {
      ASSERT_EQ(again[i].first, sent[i].first) << topic << " message " << i;
      ASSERT_EQ(again[i].second, sent[i].second) << topic << " message " << i;
    }
  }
  EXPECT_EQ(b.size(), a.size());
}

TEST_F(Recording, KilledRecorderLeavesRecoverableChunks) {
  const fs::path file = dir_ / "killed.mcap";
  Process recorder = start_recorder(file, 4);
  // A goal keeps the trajectory topics busy; chunks close every 0.5 s.
  const auto g = goal(0.35, 0.25, 0.55);
  ASSERT_EQ(g.exit_code, 0) << g.err;
  ASSERT_EQ(::kill(recorder.pid(), SIGKILL), 0);
  EXPECT_EQ(recorder.wait(5s), -SIGKILL);

  const auto bad = armstack_cli({"log", "info", file.string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("offset"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("armstack log recover"), std::string::npos) << bad.err;

  const fs::path fixed = dir_ / "recovered.mcap";
  const auto rec = armstack_cli({"log", "recover", file.string(), "-o", fixed.string()});
  ASSERT_EQ(rec.exit_code, 0) << rec.out << rec.err;
  const auto j = info(fixed);
  ASSERT_FALSE(j.empty());
  EXPECT_GE(j["chunk_count"].get<int>(), 2) << rec.out;
  EXPECT_GT(counts(j)[robot_.name() + "/joint_state"], 1000u);
  EXPECT_NE(rec.out.find("chunks"), std::string::npos) << rec.out;
  // Every complete chunk was kept: none dropped.
  EXPECT_EQ(rec.out.find("dropped 1"), std::string::npos) << rec.out;
}

// A valid file of 1000 messages on one topic "t".
void write_small_mcap(const fs::path& path) {
  log::McapWriter w;
  w.open(path.string());
  const auto schema = w.add_schema("m::S", "omgidl", "module m { struct S { double x; }; };");
  const auto ch = w.add_channel(schema, "t", "cdr");
  const std::vector<uint8_t> data{0, 1, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8};
  for (uint32_t i = 0; i < 1000; ++i) w.write_message(ch, i, i, i, data);
  w.close();
}

// Bad inputs without any services.
TEST(RecordingBadInput, InfoNamesTheOffsetAndExitsOne) {
  const fs::path dir = output_dir();
  const fs::path good = dir / "good.mcap";
  write_small_mcap(good);
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return (dir / name).string();
  };
  const auto ok = armstack_cli({"log", "info", good.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;

  const auto truncated =
      armstack_cli({"log", "info", write("cut.mcap", bytes.substr(0, bytes.size() / 2))});
  EXPECT_EQ(truncated.exit_code, 1);
  EXPECT_NE(truncated.err.find("offset"), std::string::npos) << truncated.err;

  // The Footer's summary_start pointed past the end.
  std::string corrupt = bytes;
  const size_t footer = corrupt.size() - 8 - 29;
  for (size_t i = 0; i < 8; ++i) corrupt[footer + 9 + i] = static_cast<char>(0x7f);
  const auto bad = armstack_cli({"log", "info", write("corrupt.mcap", corrupt)});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("offset"), std::string::npos) << bad.err;

  const auto text = armstack_cli({"log", "info", write("text.mcap", "hello, not mcap\n")});
  EXPECT_EQ(text.exit_code, 1);
  EXPECT_NE(text.err.find("not an MCAP file"), std::string::npos) << text.err;
  EXPECT_NE(text.err.find("offset"), std::string::npos) << text.err;

  const auto echo =
      armstack_cli({"log", "echo", write("cut2.mcap", bytes.substr(0, 100)), "--topic", "t"});
  EXPECT_EQ(echo.exit_code, 1);
  EXPECT_NE(echo.err.find("offset"), std::string::npos) << echo.err;
}

// No command loses a user's file: recovery keeps the original, refuses
// to write a file with nothing in it, and outputs are never overwritten
// without --force.
TEST(RecordingBadInput, NoCommandDestroysAFile) {
  const fs::path dir = output_dir() / "no_destroy";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  // Random bytes after the MCAP magic: nothing to recover.
  std::string noise = std::string("\x89MCAP0\r\n", 8);
  uint32_t x = 12345;
  for (int i = 0; i < 3000; ++i) {
    x = x * 1664525u + 1013904223u;
    noise.push_back(static_cast<char>(x >> 24));
  }
  const fs::path random = dir / "random.mcap";
  std::ofstream(random, std::ios::binary) << noise;
  const auto nothing = armstack_cli({"log", "recover", random.string()});
  EXPECT_NE(nothing.exit_code, 0) << nothing.out;
  EXPECT_NE(nothing.err.find("nothing written"), std::string::npos) << nothing.err;
  EXPECT_EQ(read(random), noise) << "the input was changed";
  EXPECT_FALSE(fs::exists(dir / "random.mcap.orig"));
  EXPECT_FALSE(fs::exists(dir / "random.mcap.recovering"));

  // A truncated file recovered in place keeps its original as FILE.orig.
  const fs::path good = dir / "good.mcap";
  write_small_mcap(good);
  const std::string bytes = read(good);
  const fs::path cut = dir / "cut.mcap";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 200);
  const std::string cut_bytes = read(cut);
  const auto in_place = armstack_cli({"log", "recover", cut.string()});
  ASSERT_EQ(in_place.exit_code, 0) << in_place.out << in_place.err;
  EXPECT_EQ(read(dir / "cut.mcap.orig"), cut_bytes);
  EXPECT_EQ(armstack_cli({"log", "info", cut.string()}).exit_code, 0);
  // Again: the kept original is not replaced without --force.
  const auto again = armstack_cli({"log", "recover", cut.string()});
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(read(dir / "cut.mcap.orig"), cut_bytes);

  // -o onto an existing file, export -o, record -o: refused without --force.
  const auto onto =
      armstack_cli({"log", "recover", (dir / "cut.mcap.orig").string(), "-o", good.string()});
  EXPECT_NE(onto.exit_code, 0);
  EXPECT_NE(onto.err.find("--force"), std::string::npos) << onto.err;
  EXPECT_EQ(read(good), bytes);
  const fs::path csv = dir / "t.csv";
  std::ofstream(csv) << "precious\n";
  const auto exported =
      armstack_cli({"log", "export", good.string(), "--topic", "t", "--csv", "-o", csv.string()});
  EXPECT_NE(exported.exit_code, 0);
  EXPECT_EQ(read(csv), "precious\n");
  const auto forced = armstack_cli(
      {"log", "export", good.string(), "--topic", "t", "--csv", "-o", csv.string(), "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  const auto recorded = armstack_cli({"record", "-o", good.string(), "--duration", "0.1"});
  EXPECT_NE(recorded.exit_code, 0);
  EXPECT_NE(recorded.err.find("--force"), std::string::npos) << recorded.err;
  EXPECT_EQ(read(good), bytes);
}

}  // namespace
}  // namespace armstack
