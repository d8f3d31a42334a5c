#pragma once
// The stack's topic names: <robot>/<leaf>, so several robots share a domain.
#include <string>
#include <string_view>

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

std::string name(std::string_view robot, std::string_view leaf);

}  // namespace armstack::runtime::topics
