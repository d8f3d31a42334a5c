// eProsima Fast DDS against the per-service deployment on loopback: its
// program (fastdds_peer, types from the project's IDL by fastddsgen) reads
// joint states and goal statuses, every field equal to what armstack
// published (seen by a Cyclone reader in this test), and sends a goal and a
// cancel that the planner executes; armstack record records its writers
// with their schemas although Fast DDS announces no type information.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "armstack/config/robot.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/service_chain.hpp"
#include "armstack/testing/test_domain.hpp"
#include "fastdds_peer_test.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace topics = runtime::topics;

TEST(FastDds, ReadsStatesAndStatusesSendsGoalAndCancelAndIsRecorded) {
  if (!testing::fastdds_peer_built()) GTEST_SKIP() << testing::kNoFastdds;
  testing::TestDomain domain;
  const std::string robot_path = testing::source_path("deploy/robots/arm3r.pbtxt");
  const auto robot = config::load_robot(robot_path);
  const std::string logs = testing::test_logs_dir();
  testing::ServiceChainOptions options;
  options.robot_path = robot_path;
  options.domain = domain.id();
  options.logs = logs;
  options.gripper = true;
  testing::ServiceChain chain(options);
  ASSERT_TRUE(chain.wait_ready(30s)) << chain.logs();

  // armstack's own view of the same samples, through Cyclone.
  dds::Participant participant(dds::DomainOptions{domain.id(), {}});
  dds::QosProfile everything;
  everything.name = "test_everything";
  everything.history_depth = 20000;
  dds::Reader<armstack_JointState> states(participant, topics::name("arm3r", topics::kJointState),
                                          dds::in_partitions(everything, dds::every_partition()));
  dds::QosProfile history = everything;
  history.durability = dds::Durability::transient_local;
  dds::Reader<armstack_GoalStatus> statuses(participant, topics::name("arm3r", topics::kGoalStatus),
                                            history);

  const std::string recording = logs + "/fastdds.mcap";
  testing::Process recorder(
      {testing::bin("armstack"), "record", "-o", recording, "--force", "--domain",
       std::to_string(domain.id()), "--topics", "arm3r/(goal|cancel|goal_status)", "--quiet"},
      {}, logs + "/record.log");
  // Goal 1 runs to its end; goal 2 is canceled half-way. The peer sends
  // once the planner and the recorder read its goals (a volatile writer's
  // samples reach only the readers matched when it writes).
  const auto peer = testing::run_command(
      {testing::bin("fastdds_peer"), "--domain", std::to_string(domain.id()), "--seconds", "7",
       "--read-armstack", "--goal", "7001,0.5,0.1,0.45,1.0,0.2", "--goal",
       "7002,0.3,0.3,0.5,4.0,3.0", "--cancel", "7002", "--cancel-at", "4.0", "--goal-readers", "2"},
      {}, 60s);
  ASSERT_EQ(peer.exit_code, 0) << peer.err << chain.logs();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(recorder.stop(), 0) << recorder.output();

  std::map<std::tuple<uint32_t, uint64_t>, armstack_JointState> cyclone_states;
  states.take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
    cyclone_states[{s.joint, s.stamp.seq}] = s;
  });
  std::map<std::tuple<std::string, uint64_t, uint64_t>, armstack_GoalStatus> cyclone_statuses;
  statuses.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
    cyclone_statuses[{s.stage, s.goal_id, s.stamp.seq}] = s;
  });

  size_t state_lines = 0, status_lines = 0;
  std::map<uint64_t, json> last_status;  // by goal id, the planner's last one the peer read
  std::map<std::string, json> endpoints;
  for (const json& line : testing::json_lines(peer.out)) {
    if (line.contains("endpoint")) {
      endpoints[line["endpoint"].get<std::string>() + ":" + line["role"].get<std::string>()] = line;
      continue;
    }
    if (!line.contains("topic")) continue;
    if (line["topic"] == "arm3r/joint_state") {
      ++state_lines;
      const auto it = cyclone_states.find({line["joint"], line["seq"]});
      ASSERT_NE(it, cyclone_states.end()) << line.dump();
      const auto& s = it->second;
      EXPECT_EQ(line["source_time_ns"].get<int64_t>(), s.stamp.source_time_ns);
      EXPECT_EQ(line["position_rad"].get<double>(), s.position_rad) << line.dump();
      EXPECT_EQ(line["velocity"].get<double>(), s.velocity);
      EXPECT_EQ(line["motor_torque_nm"].get<double>(), s.motor_torque_nm);
      EXPECT_EQ(line["current_a"].get<double>(), s.current_a);
      EXPECT_EQ(line["braked"].get<bool>(), s.braked);
    } else if (line["topic"] == "arm3r/goal_status") {
      ++status_lines;
      const auto it =
          cyclone_statuses.find({line["stage"].get<std::string>(), line["goal_id"], line["seq"]});
      ASSERT_NE(it, cyclone_statuses.end()) << line.dump();
      const auto& s = it->second;
      EXPECT_EQ(line["source_time_ns"].get<int64_t>(), s.stamp.source_time_ns);
      EXPECT_EQ(line["state"].get<int>(), static_cast<int>(s.state));
      EXPECT_EQ(line["reason"].get<int>(), static_cast<int>(s.reason));
      EXPECT_EQ(line["text"].get<std::string>(), s.text);
      EXPECT_EQ(line["progress"].get<double>(), s.progress);
      EXPECT_EQ(line["trajectory_start_ns"].get<int64_t>(), s.trajectory_start_ns);
      EXPECT_EQ(line["joint_mask"].get<uint32_t>(), s.joint_mask);
      // The planner ends each goal (a controller may report after it: the
      // canceled goal's trajectory is then replaced by the stop).
      if (line["stage"] == "planner") last_status[line["goal_id"]] = line;
    }
  }
  std::printf("Fast DDS read %zu joint states and %zu goal statuses, each equal to Cyclone's\n",
              state_lines, status_lines);
  // 3 joints at 1 kHz for ~6 s: thousands, each equal to the Cyclone sample.
  EXPECT_GT(state_lines, 3000u) << peer.out.substr(0, 2000);
  EXPECT_GT(status_lines, 4u);
  ASSERT_TRUE(last_status.count(7001)) << peer.out;
  EXPECT_EQ(last_status[7001]["state"], armstack_GOAL_SUCCEEDED) << last_status[7001].dump();
  ASSERT_TRUE(last_status.count(7002)) << peer.out;
  EXPECT_EQ(last_status[7002]["state"], armstack_GOAL_ABORTED) << last_status[7002].dump();
  EXPECT_EQ(last_status[7002]["reason"], armstack_REASON_CANCELED) << last_status[7002].dump();
  for (const auto& [key, e] : endpoints) {
    EXPECT_GE(e["matched"].get<int>(), 1) << key;
    EXPECT_EQ(e["incompatible_qos"].get<int>(), 0) << key;
  }
  EXPECT_EQ(endpoints["arm3r/goal:writer"]["type"], "armstack::GoalPose");
  EXPECT_NE(chain.output("planner").find("7002"), std::string::npos);

  // The recording: Fast DDS's goal and cancel writers with the project's schemas.
  const auto info =
      testing::run_command({testing::bin("armstack"), "log", "info", recording, "--json"}, {}, 30s);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const json summary = json::parse(info.out);
  std::map<std::string, json> channels;
  for (const auto& t : summary["topics"]) channels[t["topic"]] = t;
  ASSERT_TRUE(channels.count("arm3r/goal")) << info.out;
  EXPECT_EQ(channels["arm3r/goal"]["type"], "armstack::GoalPose") << info.out;
  EXPECT_EQ(channels["arm3r/goal"]["message_count"], 2) << info.out;
  ASSERT_TRUE(channels.count("arm3r/cancel")) << info.out;
  EXPECT_EQ(channels["arm3r/cancel"]["message_count"], 1) << info.out;
  const auto goals = testing::run_command(
      {testing::bin("armstack"), "log", "echo", recording, "--topic", "arm3r/goal", "--json"}, {},
      30s);
  ASSERT_EQ(goals.exit_code, 0) << goals.err;
  const auto decoded = testing::json_lines(goals.out);
  ASSERT_EQ(decoded.size(), 2u) << goals.out;
  EXPECT_NE(decoded[0].dump().find("7001"), std::string::npos) << goals.out;
  EXPECT_NE(goals.out.find("0.45"), std::string::npos) << goals.out;
  EXPECT_NE(goals.out.find("7002"), std::string::npos) << goals.out;
  EXPECT_EQ(chain.stop(), "");
}

}  // namespace
}  // namespace armstack
