#pragma once
// The stack's topic names: <robot>/<leaf>, so several robots share a domain.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace armstack::runtime::topics {

inline constexpr std::string_view kGoal = "goal";
inline constexpr std::string_view kCartesianTrajectory = "cartesian_trajectory";
inline constexpr std::string_view kJointTrajectory = "joint_trajectory";
inline constexpr std::string_view kMotorCommand = "motor_command";
inline constexpr std::string_view kJointState = "joint_state";
inline constexpr std::string_view kGoalStatus = "goal_status";
inline constexpr std::string_view kHealth = "health";
inline constexpr std::string_view kIkRequest = "ik_request";
inline constexpr std::string_view kIkReply = "ik_reply";
inline constexpr std::string_view kCancel = "cancel";
inline constexpr std::string_view kProgram = "program";
inline constexpr std::string_view kGripperCommand = "gripper_command";
inline constexpr std::string_view kGripperState = "gripper_state";
// The arm for Foxglove's 3D panel (foxglove::FrameTransforms, foxglove::SceneUpdate).
inline constexpr std::string_view kTransforms = "transforms";
inline constexpr std::string_view kScene = "scene";

std::string name(std::string_view robot, std::string_view leaf);

// Motor commands travel in their joint's partition, "joint<j>", so that
// DDS-Security grants each controller its own joints only.
std::string joint_partition(uint32_t joint);
// The partitions of `joints`; none = every joint of a `joint_count`-joint robot.
std::vector<std::string> joint_partitions(const std::vector<uint32_t>& joints, size_t joint_count);

// The topic table: which topics each service reads and writes. DDS-Security
// permissions (`armstack security init`) are derived from it, so a service
// that creates an endpoint not listed here is refused at start.
enum class Use { read, write };
struct Endpoint {
  std::string_view leaf;
  Use use;
  bool per_joint = false;  // in the partitions of the process's joints
};
// Throws std::invalid_argument for a service the table does not know.
std::span<const Endpoint> endpoints_of(std::string_view service);

}  // namespace armstack::runtime::topics
