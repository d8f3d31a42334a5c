// The ros2_bridge seen by an independent implementation: the Fast DDS peer,
// with types fastddsgen made from ROS 2's message definitions (idl/ros2.idl),
// reads /<robot>/joint_states, /tf, /tf_static, robot_description,
// goal_status and /rosout with ROS 2's QoS, and sends PoseStamped goals. A
// reader matches only a writer of the same type name and a QoS at least as
// strong, so a match checks names, type names and QoS; values are checked
// against armstack's own joint states and forward kinematics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "armstack/config/deployment.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/model/robot_frames.hpp"
#include "armstack/model/robot_kinematics.hpp"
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

constexpr int kStatusSucceeded = 4;
constexpr int kStatusAborted = 6;
constexpr int kLogError = 40;

Eigen::Isometry3d transform_of(const json& t) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const auto& r = t["rotation"];
  m.translate(Eigen::Vector3d(t["translation"][0], t["translation"][1], t["translation"][2]));
  m.rotate(Eigen::Quaterniond(r[3].get<double>(), r[0].get<double>(), r[1].get<double>(),
                              r[2].get<double>()));
  return m;
}

struct Ros2Run {
  std::vector<json> joint_states, tf, tf_static, descriptions, statuses, rosout;
  std::map<std::string, json> endpoints;  // "topic:role"
};

Ros2Run parse(const std::string& out) {
  Ros2Run run;
  for (const json& line : testing::json_lines(out)) {
    if (line.contains("endpoint")) {
      run.endpoints[line["endpoint"].get<std::string>() + ":" + line["role"].get<std::string>()] =
          line;
    } else if (line.contains("topic")) {
      const std::string topic = line["topic"];
      if (topic.ends_with("/joint_states")) run.joint_states.push_back(line);
      if (topic == "rt/tf") run.tf.push_back(line);
      if (topic == "rt/tf_static") run.tf_static.push_back(line);
      if (topic.ends_with("/robot_description")) run.descriptions.push_back(line);
      if (topic.ends_with("/goal_status")) run.statuses.push_back(line);
      if (topic == "rt/rosout") run.rosout.push_back(line);
    }
  }
  return run;
}

class Ros2Bridge : public ::testing::Test {
 protected:
  void start(const std::string& robot_file, std::vector<std::string> bridge_arguments) {
    robot_path_ = testing::source_path("deploy/robots/" + robot_file);
    robot_ = config::load_robot(robot_path_);
    logs_ = testing::test_logs_dir();
    testing::ServiceChainOptions options;
    options.robot_path = robot_path_;
    options.domain = domain_.id();
    options.logs = logs_;
    options.gripper = robot_.proto.has_gripper();
    chain_ = std::make_unique<testing::ServiceChain>(options);
    ASSERT_TRUE(chain_->wait_ready(30s)) << chain_->logs();
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_.id(), {}});
    dds::QosProfile everything;
    everything.name = "test_everything";
    everything.history_depth = 20000;
    states_ = std::make_unique<dds::Reader<armstack_JointState>>(
        *participant_, topics::name(robot_.name(), topics::kJointState), everything);
    dds::QosProfile history = everything;
    history.durability = dds::Durability::transient_local;
    statuses_ = std::make_unique<dds::Reader<armstack_GoalStatus>>(
        *participant_, topics::name(robot_.name(), topics::kGoalStatus), history);
    std::vector<std::string> argv = {testing::bin("armstack_ros2_bridge"), "--robot", robot_path_,
                                     "--domain", std::to_string(domain_.id())};
    argv.insert(argv.end(), bridge_arguments.begin(), bridge_arguments.end());
    bridge_ = std::make_unique<testing::Process>(argv, std::map<std::string, std::string>{},
                                                 logs_ + "/ros2_bridge.log");
    // The bridge is up once its ROS 2 joint states reach a reader here.
    dds::Reader<sensor_msgs_msg_dds__JointState_> ros_states(
        *participant_, "rt/" + robot_.name() + "/joint_states", dds::profile("command"));
    ASSERT_TRUE(ros_states.wait_for_writers(1, 20s)) << bridge_->output();
  }

  void TearDown() override {
    if (bridge_) {
      EXPECT_EQ(bridge_->stop(), 0) << bridge_->output();
    }
    if (chain_) {
      EXPECT_EQ(chain_->stop(), "") << chain_->logs();
    }
  }

  Ros2Run run_peer(double seconds, const std::vector<std::string>& poses) {
    std::vector<std::string> argv = {testing::bin("fastdds_peer"),
                                     "--domain",
                                     std::to_string(domain_.id()),
                                     "--robot",
                                     robot_.name(),
                                     "--read-ros2",
                                     "--seconds",
                                     std::to_string(seconds),
                                     "--until-succeeded"};
    for (const auto& p : poses) argv.insert(argv.end(), {"--pose", p});
    const auto r = testing::run_command(argv, {}, 90s);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    peer_output_ = r.out;
    return parse(r.out);
  }

  // armstack's joint states, by joint and source time.
  std::map<std::pair<uint32_t, int64_t>, armstack_JointState> armstack_states() {
    std::map<std::pair<uint32_t, int64_t>, armstack_JointState> by_time;
    states_->take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
      by_time[{s.joint, s.stamp.source_time_ns}] = s;
    });
    return by_time;
  }

  // Every ROS 2 endpoint matched with the bridge's, with no QoS conflict,
  // under ROS 2's type names.
  void expect_endpoints(const Ros2Run& run) {
    const std::string r = robot_.name();
    const std::map<std::string, std::string> types = {
        {"rt/" + r + "/joint_states:reader", "sensor_msgs::msg::dds_::JointState_"},
        {"rt/tf:reader", "tf2_msgs::msg::dds_::TFMessage_"},
        {"rt/tf_static:reader", "tf2_msgs::msg::dds_::TFMessage_"},
        {"rt/" + r + "/robot_description:reader", "std_msgs::msg::dds_::String_"},
        {"rt/" + r + "/goal_status:reader", "action_msgs::msg::dds_::GoalStatusArray_"},
        {"rt/rosout:reader", "rcl_interfaces::msg::dds_::Log_"},
        {"rt/" + r + "/goal_pose:writer", "geometry_msgs::msg::dds_::PoseStamped_"}};
    for (const auto& [key, type] : types) {
      ASSERT_TRUE(run.endpoints.count(key)) << key << "\n" << peer_output_.substr(0, 3000);
      const json& e = run.endpoints.at(key);
      EXPECT_EQ(e["type"], type) << key;
      EXPECT_EQ(e["matched"], 1) << key;
      EXPECT_EQ(e["incompatible_qos"], 0) << key;
    }
  }

  // Each ROS 2 joint state equals armstack's at its stamp; /tf composes to
  // the FK of those positions. Returns the intervals between messages, s.
  std::vector<double> check_states_and_tf(const Ros2Run& run) {
    const auto by_time = armstack_states();
    const auto kinematics = model::make_kinematics(robot_);
    const auto frames = model::robot_frames(robot_);
    std::vector<std::string> names;
    for (const auto& j : robot_.proto.joints()) names.push_back(j.name());
    std::map<int64_t, Eigen::VectorXd> positions_at;
    std::vector<double> intervals;
    int64_t previous = 0;
    for (const auto& m : run.joint_states) {
      EXPECT_EQ(m["name"].get<std::vector<std::string>>(), names);
      const int64_t stamp = m["stamp_ns"];
      Eigen::VectorXd q(static_cast<Eigen::Index>(names.size()));
      for (uint32_t j = 0; j < names.size(); ++j) {
        const auto it = by_time.find({j, stamp});
        if (it == by_time.end()) {
          ADD_FAILURE() << "no armstack joint state of joint " << j << " at " << stamp;
          return intervals;
        }
        EXPECT_EQ(m["position"][j].get<double>(), it->second.position_rad);
        EXPECT_EQ(m["velocity"][j].get<double>(), it->second.velocity);
        EXPECT_EQ(m["effort"][j].get<double>(),
                  it->second.motor_torque_nm /
                      robot_.proto.joints(static_cast<int>(j)).drive().gear_ratio());
        q[j] = it->second.position_rad;
      }
      positions_at[stamp] = q;
      if (previous != 0) intervals.push_back(1e-9 * static_cast<double>(stamp - previous));
      previous = stamp;
    }
    EXPECT_GT(positions_at.size(), 10u);
    // The static frames (the tool), then each /tf message composed to the tool.
    std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> parent_of;
    EXPECT_FALSE(run.tf_static.empty()) << "no /tf_static for a late reader: not transient local?";
    for (const auto& m : run.tf_static) {
      for (const auto& t : m["transforms"]) parent_of[t["child"]] = {t["parent"], transform_of(t)};
    }
    size_t checked = 0;
    for (const auto& m : run.tf) {
      auto tree = parent_of;
      int64_t stamp = 0;
      for (const auto& t : m["transforms"]) {
        tree[t["child"]] = {t["parent"], transform_of(t)};
        stamp = t["stamp_ns"];
      }
      EXPECT_EQ(m["transforms"].size(), frames.joints.size() - 1) << m.dump();  // all but the tool
      const auto it = positions_at.find(stamp);
      if (it == positions_at.end()) continue;  // outside the joint states the peer read
      Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
      std::string frame = frames.tool;
      for (int depth = 0; frame != frames.base && depth < 10; ++depth) {
        const auto& [parent, t] = tree.at(frame);
        tool = t * tool;
        frame = parent;
      }
      EXPECT_EQ(frame, frames.base);
      const auto fk = kinematics->forward(it->second);
      EXPECT_TRUE(fk.has_value());
      if (fk) {
        EXPECT_LT((tool.translation() - *fk).norm(), 1e-9);
      }
      ++checked;
    }
    EXPECT_GT(checked, 10u);
    std::printf("%s: %zu joint states equal to armstack's, %zu /tf composed to FK\n",
                robot_.name().c_str(), positions_at.size(), checked);
    return intervals;
  }

  // The goal the planner ran for the pose in the right frame succeeded, and
  // the status array says so; the pose in a wrong frame was refused.
  void check_goals(const Ros2Run& run, const Eigen::Vector3d& target) {
    uint64_t succeeded = 0;
    statuses_->take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      if (s.state == armstack_GOAL_SUCCEEDED && std::string_view(s.stage) == "planner") {
        succeeded = s.goal_id;
      }
    });
    ASSERT_NE(succeeded, 0u) << chain_->logs() << bridge_->output();
    ASSERT_FALSE(run.statuses.empty());
    std::map<uint64_t, int> last;
    for (const auto& m : run.statuses) {
      for (const auto& g : m["status_list"]) last[g["goal_id"]] = g["status"];
    }
    EXPECT_EQ(last[succeeded], kStatusSucceeded) << peer_output_;
    EXPECT_EQ(std::count_if(last.begin(), last.end(),
                            [](const auto& g) { return g.second == kStatusAborted; }),
              1)
        << "the pose in a wrong frame";
    const auto refused = std::find_if(run.rosout.begin(), run.rosout.end(), [](const json& l) {
      return l["level"] == kLogError &&
             l["msg"].get<std::string>().find("frame_id is 'wrong_frame'") != std::string::npos;
    });
    ASSERT_NE(refused, run.rosout.end()) << peer_output_;
    EXPECT_NE((*refused)["msg"].get<std::string>().find(robot_.name() + "_base_link"),
              std::string::npos);
    EXPECT_TRUE(std::any_of(run.rosout.begin(), run.rosout.end(), [&](const json& l) {
      return l["msg"].get<std::string>().find("goal " + std::to_string(succeeded) +
                                              ": succeeded") != std::string::npos;
    })) << peer_output_;
    // Where the arm stopped, from armstack's last joint states.
    std::map<uint32_t, double> q_last;
    for (const auto& [key, s] : armstack_states()) q_last[key.first] = s.position_rad;
    ASSERT_EQ(q_last.size(), robot_.joint_count());
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot_.joint_count()));
    for (const auto& [j, position] : q_last) q[j] = position;
    const auto reached = model::make_kinematics(robot_)->forward(q);
    ASSERT_TRUE(reached.has_value());
    EXPECT_LT((*reached - target).norm(), 1e-3) << reached->transpose();
  }

  testing::TestDomain domain_;
  std::string robot_path_, logs_, peer_output_;
  config::RobotConfig robot_;
  std::unique_ptr<testing::ServiceChain> chain_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<armstack_JointState>> states_;
  std::unique_ptr<dds::Reader<armstack_GoalStatus>> statuses_;
  std::unique_ptr<testing::Process> bridge_;
};

TEST_F(Ros2Bridge, Arm3rJointStatesTfUrdfAndPoseGoalsForRos2Tools) {
  if (!testing::fastdds_peer_built()) GTEST_SKIP() << testing::kNoFastdds;
  start("arm3r.pbtxt", {});
  const Ros2Run run = run_peer(6, {"wrong_frame,0.5,0.1,0.45", "arm3r_base_link,0.5,0.1,0.45"});
  expect_endpoints(run);
  const auto intervals = check_states_and_tf(run);
  // --rate 100 (the default): 10 ms apart at the 1 kHz ticks, never closer.
  ASSERT_GT(intervals.size(), 100u);
  auto sorted = intervals;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_GE(sorted.front(), 0.00999);
  std::printf("interval between messages: min %.4f ms, median %.4f ms\n", sorted.front() * 1e3,
              sorted[sorted.size() / 2] * 1e3);
  EXPECT_NEAR(sorted[sorted.size() / 2], 0.010, 0.0015);
  check_goals(run, {0.5, 0.1, 0.45});

  // robot_description: the URDF `armstack urdf` prints, which check_urdf parses.
  ASSERT_EQ(run.descriptions.size(), 1u) << "robot_description not latched for a late reader";
  const auto urdf =
      testing::run_command({testing::bin("armstack"), "urdf", "--robot", robot_path_}, {}, 30s);
  EXPECT_EQ(run.descriptions[0]["data"].get<std::string>(), urdf.out);
  const std::string file = logs_ + "/arm3r.urdf";
  std::ofstream(file) << run.descriptions[0]["data"].get<std::string>();
  const auto parsed = testing::run_command({"/usr/bin/check_urdf", file}, {}, 30s);
  EXPECT_EQ(parsed.exit_code, 0) << parsed.out << parsed.err
                                 << " (check_urdf: Debian's liburdfdom-tools, from scripts/setup)";
  EXPECT_NE(parsed.out.find("root Link: arm3r_base_link"), std::string::npos) << parsed.out;
}

TEST_F(Ros2Bridge, FiveBarEveryControlTick) {
  if (!testing::fastdds_peer_built()) GTEST_SKIP() << testing::kNoFastdds;
  start("fivebar.pbtxt", {"--rate", "0"});
  const Ros2Run run = run_peer(4, {"wrong_frame,0.04,0.29,0", "fivebar_base_link,0.04,0.29,0"});
  expect_endpoints(run);
  const auto intervals = check_states_and_tf(run);
  // --rate 0: a message per 1 kHz control tick (a late wake-up merges a few).
  ASSERT_GT(intervals.size(), 500u);
  auto sorted = intervals;
  std::sort(sorted.begin(), sorted.end());
  std::printf("interval between messages: median %.4f ms\n", sorted[sorted.size() / 2] * 1e3);
  EXPECT_NEAR(sorted[sorted.size() / 2], 0.001, 0.0005);
  check_goals(run, {0.04, 0.29, 0});
}

TEST(Ros2BridgeOptions, SecureDeploymentAndBadRateAreRefused) {
  const std::string deploy = testing::source_path("deploy/per_service_secure.pbtxt");
  std::ifstream in(deploy);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text += "processes { name: \"ros2_bridge\" services: \"ros2_bridge\" }\n";
  try {
    config::parse_deployment(text, deploy);
    ADD_FAILURE() << "a secure deployment took the ros2_bridge";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("without security { }"), std::string::npos) << e.what();
  }
  const auto r = testing::run_command(
      {testing::bin("armstack_ros2_bridge"), "--robot", "arm3r", "--rate", "-1"}, {}, 30s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("from 0 (every control tick)"), std::string::npos) << r.err;
  EXPECT_NO_THROW(config::load_deployment(testing::source_path("deploy/per_service_ros2.pbtxt")));
}

}  // namespace
}  // namespace armstack
