#pragma once
// The arm as ROS 2 sees it, spoken directly on DDS (no ROS 2 installed):
// ROS 2's topic names (rt/…), type names (pkg::msg::dds_::Type_) and default
// QoS, with the standard messages of idl/ros2.idl.
//   out  /<robot>/joint_states        sensor_msgs/JointState, every tick or --rate
//   out  /tf                          tf2_msgs/TFMessage, base -> every moving link
//   out  /tf_static                   the fixed frames (transient local)
//   out  /<robot>/robot_description   std_msgs/String, the URDF (transient local)
//   in   /<robot>/goal_pose           geometry_msgs/PoseStamped -> an armstack goal
//   out  /<robot>/goal_status         action_msgs/GoalStatusArray, the recent goals
//   out  /rosout                      rcl_interfaces/Log: goals, results, refusals
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "armstack/dds/topic.hpp"
#include "armstack/model/robot_frames.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/runtime/throttled_log.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/services/tick_gate.hpp"

namespace armstack::services {

struct Ros2BridgeOptions {
  // Joint states and TF per second; 0: one message per control tick (every
  // joint's state newer than the last message's).
  double rate_hz = 100.0;
};

// ROS 2's topic for a ROS name: "/arm3r/joint_states" -> "rt/arm3r/joint_states".
std::string ros2_topic(const std::string& ros_name);

// The ROS 2 action status for an armstack goal state. Rejected goals, which
// an action server never lists, read as aborted; preempted ones as canceled.
int8_t ros2_goal_status(armstack_GoalState state);

class Ros2Bridge final : public runtime::Service {
 public:
  Ros2Bridge(const runtime::ServiceContext& context, Ros2BridgeOptions options);
  [[nodiscard]] std::string_view name() const override { return "ros2_bridge"; }
  void run(const runtime::StopSource& stop) override;

 private:
  struct TrackedGoal {
    uint64_t id;
    int64_t accepted_ns;
    int8_t status;
    bool final;
  };
  void publish_static();
  void publish_state();
  void on_goal_pose(const geometry_msgs_msg_dds__PoseStamped_& pose);
  void on_status(const armstack_GoalStatus& status);
  void publish_goal_statuses();
  void rosout(uint8_t level, const std::string& text);

  std::shared_ptr<spdlog::logger> log_;
  const dds::Participant& participant_;
  const config::RobotConfig& robot_;
  Ros2BridgeOptions options_;
  model::RobotFrames frames_;
  JointStateCache joints_;
  dds::Reader<armstack_GoalStatus> statuses_;
  dds::Writer<armstack_GoalPose> goals_;
  dds::Writer<sensor_msgs_msg_dds__JointState_> joint_states_;
  dds::Writer<tf2_msgs_msg_dds__TFMessage_> tf_;
  dds::Writer<tf2_msgs_msg_dds__TFMessage_> tf_static_;
  dds::Writer<std_msgs_msg_dds__String_> description_;
  dds::Reader<geometry_msgs_msg_dds__PoseStamped_> goal_poses_;
  dds::Writer<action_msgs_msg_dds__GoalStatusArray_> goal_statuses_;
  dds::Writer<rcl_interfaces_msg_dds__Log_> rosout_;
  TickGate ticks_;
  std::deque<TrackedGoal> goals_seen_;  // newest last
  runtime::ThrottledLog unassemblable_;
};

}  // namespace armstack::services
