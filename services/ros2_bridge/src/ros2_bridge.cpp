#include "armstack/services/ros2_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "armstack/runtime/topics.hpp"
#include "armstack/services/goal_status.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;

namespace {

// ROS 2's QoS (rclcpp's defaults and the tf2 / robot_state_publisher ones).
dds::QosProfile ros2_qos(std::string name, int32_t depth, bool latched) {
  dds::QosProfile p;
  p.name = std::move(name);
  p.reliability = dds::Reliability::reliable;
  p.durability = latched ? dds::Durability::transient_local : dds::Durability::volatile_;
  p.history_depth = depth;
  return p;
}
const dds::QosProfile kDefault = ros2_qos("ros2_default", 10, false);  // rclcpp's default
const dds::QosProfile kTf = ros2_qos("ros2_tf", 100, false);           // tf2 broadcaster
const dds::QosProfile kLatched = ros2_qos("ros2_latched", 1, true);    // /tf_static, description
const dds::QosProfile kRosout = ros2_qos("ros2_rosout", 1000, true);   // rcl's /rosout

constexpr uint8_t kInfo = rcl_interfaces_msg_dds__Log_Constants_INFO;
constexpr uint8_t kWarn = rcl_interfaces_msg_dds__Log_Constants_WARN;
constexpr uint8_t kError = rcl_interfaces_msg_dds__Log_Constants_ERROR;

// Recent goals listed in the status array, as an action server keeps them
// until their result expires.
constexpr size_t kGoalsListed = 16;

builtin_interfaces_msg_dds__Time_ ros2_time(int64_t ns) {
  builtin_interfaces_msg_dds__Time_ t{};
  t.sec = static_cast<int32_t>(ns / 1'000'000'000);
  t.nanosec = static_cast<uint32_t>(ns % 1'000'000'000);
  return t;
}

// The samples below point into these strings; DDS copies on write.
char* text(const std::string& s) {
  return const_cast<char*>(s.c_str());
}

geometry_msgs_msg_dds__TransformStamped_ stamped(const std::string& parent,
                                                 const std::string& child,
                                                 const Eigen::Isometry3d& t, int64_t ns) {
  geometry_msgs_msg_dds__TransformStamped_ s{};
  s.header.stamp = ros2_time(ns);
  s.header.frame_id = text(parent);
  s.child_frame_id = text(child);
  s.transform.translation = {t.translation().x(), t.translation().y(), t.translation().z()};
  const Eigen::Quaterniond q(t.rotation());
  s.transform.rotation = {q.x(), q.y(), q.z(), q.w()};
  return s;
}

}  // namespace

std::string ros2_topic(const std::string& ros_name) {
  return "rt" + (ros_name.starts_with('/') ? ros_name : "/" + ros_name);
}

int8_t ros2_goal_status(armstack_GoalState state) {
  switch (state) {
    case armstack_GOAL_ACCEPTED:
      return action_msgs_msg_dds__GoalStatus_Constants_STATUS_ACCEPTED;
    case armstack_GOAL_EXECUTING:
      return action_msgs_msg_dds__GoalStatus_Constants_STATUS_EXECUTING;
    case armstack_GOAL_SUCCEEDED:
      return action_msgs_msg_dds__GoalStatus_Constants_STATUS_SUCCEEDED;
    case armstack_GOAL_PREEMPTED:
      return action_msgs_msg_dds__GoalStatus_Constants_STATUS_CANCELED;
    case armstack_GOAL_REJECTED:
    case armstack_GOAL_ABORTED:
      return action_msgs_msg_dds__GoalStatus_Constants_STATUS_ABORTED;
  }
  return action_msgs_msg_dds__GoalStatus_Constants_STATUS_UNKNOWN;
}

Ros2Bridge::Ros2Bridge(const runtime::ServiceContext& context, Ros2BridgeOptions options)
    : log_(context.log),
      participant_(context.participant),
      robot_(context.robot),
      options_(options),
      frames_(model::robot_frames(context.robot)),
      joints_(context.participant, context.robot.name(), context.robot.joint_count()),
      statuses_(context.participant, topics::name(robot_.name(), topics::kGoalStatus),
                dds::profile("status")),
      goals_(context.participant, topics::name(robot_.name(), topics::kGoal),
             dds::with_user_data(dds::profile("command"), "ros2_bridge")),
      joint_states_(context.participant, ros2_topic(robot_.name() + "/joint_states"), kDefault),
      tf_(context.participant, ros2_topic("tf"), kTf),
      tf_static_(context.participant, ros2_topic("tf_static"), kLatched),
      description_(context.participant, ros2_topic(robot_.name() + "/robot_description"), kLatched),
      goal_poses_(context.participant, ros2_topic(robot_.name() + "/goal_pose"), kDefault),
      goal_statuses_(context.participant, ros2_topic(robot_.name() + "/goal_status"), kLatched),
      rosout_(context.participant, ros2_topic("rosout"), kRosout),
      ticks_(robot_.joint_count(), options.rate_hz) {
  if (!(options_.rate_hz >= 0) || !std::isfinite(options_.rate_hz)) {
    throw config::ConfigError(
        "ros2_bridge: --rate must be 0 (every control tick) or a positive "
        "number of messages per second, not " +
        std::to_string(options_.rate_hz));
  }
  joints_.log_refusals_to(log_);
}

void Ros2Bridge::rosout(uint8_t level, const std::string& message) {
  static const std::string kName = "armstack.ros2_bridge";
  static const std::string kFile = __FILE__;
  static const std::string kFunction;
  rcl_interfaces_msg_dds__Log_ entry{};
  entry.stamp = ros2_time(dds_time());
  entry.level = level;
  entry.name = text(kName);
  entry.msg = text(message);
  entry.file = text(kFile);
  entry.function = text(kFunction);
  rosout_.write(entry);
}

void Ros2Bridge::publish_static() {
  const std::string description = model::urdf(robot_);
  std_msgs_msg_dds__String_ s{};
  s.data = text(description);
  description_.write(s);
  // A fixed joint's transform is its origin, whatever the configuration.
  std::vector<geometry_msgs_msg_dds__TransformStamped_> fixed;
  const int64_t now = dds_time();
  for (const auto& j : frames_.joints) {
    if (j.kind != model::JointKind::fixed) continue;
    fixed.push_back(
        stamped(j.parent, j.child, Eigen::Isometry3d(Eigen::Translation3d(j.origin)), now));
  }
  tf2_msgs_msg_dds__TFMessage_ message{};
  dds::borrow(message.transforms, fixed);
  tf_static_.write(message);
}

void Ros2Bridge::publish_state() {
  const size_t n = robot_.joint_count();
  const auto tick = ticks_.next(joints_);
  if (!tick) return;
  const int64_t newest = *tick;

  std::vector<char*> names;
  std::vector<double> positions(n), velocities(n), efforts(n);
  for (uint32_t j = 0; j < n; ++j) {
    const auto& joint = robot_.proto.joints(static_cast<int>(j));
    names.push_back(text(joint.name()));
    positions[j] = joints_.positions()[j];
    velocities[j] = joints_.velocities()[j];
    // The motor's torque at the joint, through the gear (T / n).
    efforts[j] = joints_.motor_torques()[j] / joint.drive().gear_ratio();
  }
  sensor_msgs_msg_dds__JointState_ state{};
  state.header.stamp = ros2_time(newest);
  static const std::string kNoFrame;
  state.header.frame_id = text(kNoFrame);
  dds::borrow(state.name, names);
  dds::borrow(state.position, positions);
  dds::borrow(state.velocity, velocities);
  dds::borrow(state.effort, efforts);
  joint_states_.write(state, newest);

  const auto transforms = model::joint_transforms(frames_, robot_, joints_.positions());
  if (!transforms) {
    unassemblable_.warn(*log_, [&] {
      return "joint states describe no assembled pose (" + transforms.error().message +
             "): no /tf for them";
    });
    return;
  }
  std::vector<geometry_msgs_msg_dds__TransformStamped_> moving;
  for (size_t i = 0; i < frames_.joints.size(); ++i) {
    const auto& j = frames_.joints[i];
    if (j.kind == model::JointKind::revolute) {
      moving.push_back(stamped(j.parent, j.child, (*transforms)[i], newest));
    }
  }
  tf2_msgs_msg_dds__TFMessage_ message{};
  dds::borrow(message.transforms, moving);
  tf_.write(message, newest);
}

void Ros2Bridge::on_goal_pose(const geometry_msgs_msg_dds__PoseStamped_& pose) {
  const uint64_t id = new_goal_id();
  const std::string frame = pose.header.frame_id != nullptr ? pose.header.frame_id : "";
  const auto& p = pose.pose.position;
  if (frame != frames_.base) {
    const std::string why = fmt::format(
        "goal pose ({:g}, {:g}, {:g}) on /{}/goal_pose refused: header.frame_id is '{}', but "
        "goals are positions in the robot's base frame: set it to '{}' (goal {} aborted)",
        p.x, p.y, p.z, robot_.name(), frame, frames_.base, id);
    log_->warn("{}", why);
    rosout(kError, why);
    goals_seen_.push_back(
        {id, dds_time(), action_msgs_msg_dds__GoalStatus_Constants_STATUS_ABORTED, true});
    if (goals_seen_.size() > kGoalsListed) goals_seen_.pop_front();
    publish_goal_statuses();
    return;
  }
  armstack_GoalPose goal{};
  goal.goal_id = id;
  goal.position = {p.x, p.y, p.z};
  goal.duration_s = 0;  // the fastest move within the limits
  goal.mode = armstack_TRAJ_STRETCH;
  goal.motion = armstack_MOTION_LIN;
  goal.time_law = armstack_LAW_QUINTIC;
  goals_.write(goal);
  const std::string sent =
      fmt::format("goal {}: ({:g}, {:g}, {:g}) m from /{}/goal_pose sent to {}", id, p.x, p.y, p.z,
                  robot_.name(), goals_.topic_name());
  log_->info("{}", sent);
  rosout(kInfo, sent);
}

void Ros2Bridge::on_status(const armstack_GoalStatus& s) {
  const bool ends = ends_goal(s, robot_.joint_count());
  if (!ends && is_terminal(s.state)) return;  // one joint's controller of several
  const int8_t status = ros2_goal_status(s.state);
  const auto it = std::find_if(goals_seen_.begin(), goals_seen_.end(),
                               [&](const TrackedGoal& g) { return g.id == s.goal_id; });
  if (it != goals_seen_.end()) {
    // Progress reports change nothing a ROS 2 status shows, and a final
    // status is final: a late report cannot reopen the goal.
    if (it->status == status || it->final) return;
    it->status = status;
    it->final = ends;
  } else {
    goals_seen_.push_back({s.goal_id, s.stamp.source_time_ns, status, ends});
    if (goals_seen_.size() > kGoalsListed) goals_seen_.pop_front();
  }
  publish_goal_statuses();
  if (ends) {
    std::string line = fmt::format("goal {}: {} ({})", s.goal_id, to_string(s.state), s.stage);
    if (s.reason != armstack_REASON_NONE) line += fmt::format(" reason {}", to_string(s.reason));
    if (s.text[0] != '\0') line += fmt::format(": {}", s.text);
    rosout(s.state == armstack_GOAL_SUCCEEDED ? kInfo : kWarn, line);
  }
}

void Ros2Bridge::publish_goal_statuses() {
  std::vector<action_msgs_msg_dds__GoalStatus_> list;
  for (const auto& g : goals_seen_) {
    action_msgs_msg_dds__GoalStatus_ status{};
    // The goal id, little-endian, in the UUID's first 8 bytes.
    for (int b = 0; b < 8; ++b) {
      status.goal_info.goal_id.uuid[b] = static_cast<uint8_t>(g.id >> (8 * b));
    }
    status.goal_info.stamp = ros2_time(g.accepted_ns);
    status.status = g.status;
    list.push_back(status);
  }
  action_msgs_msg_dds__GoalStatusArray_ array{};
  dds::borrow(array.status_list, list);
  goal_statuses_.write(array);
}

void Ros2Bridge::run(const runtime::StopSource& stop) {
  publish_static();
  publish_goal_statuses();
  rosout(kInfo, fmt::format("armstack ros2_bridge for {}: /{}/joint_states and /tf at {}, goals "
                            "on /{}/goal_pose in frame '{}'",
                            robot_.name(), robot_.name(),
                            options_.rate_hz > 0 ? fmt::format("{:g} Hz", options_.rate_hz)
                                                 : std::string("every control tick"),
                            robot_.name(), frames_.base));
  log_->info(
      "ROS 2 topics for {}: rt/{}/joint_states, rt/tf, rt/tf_static, "
      "rt/{}/robot_description, rt/{}/goal_pose, rt/{}/goal_status, rt/rosout",
      robot_.name(), robot_.name(), robot_.name(), robot_.name(), robot_.name());
  dds::WaitSet waitset(participant_);
  waitset.attach(joints_.reader().condition(), 1);
  waitset.attach(goal_poses_.condition(), 2);
  waitset.attach(statuses_.condition(), 3);
  while (!stop.stop_requested()) {
    waitset.wait(100ms);
    joints_.update();
    goal_poses_.take_each([&](const geometry_msgs_msg_dds__PoseStamped_& pose,
                              const dds_sample_info_t&) { on_goal_pose(pose); });
    statuses_.take_each(
        [&](const armstack_GoalStatus& status, const dds_sample_info_t&) { on_status(status); });
    publish_state();
    health_.report_readiness(joints_.fresh(500ms) ? "" : "waiting for every joint's state", *log_);
  }
}

}  // namespace armstack::services
