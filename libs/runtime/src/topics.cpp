#include "armstack/runtime/topics.hpp"

#include <array>
#include <stdexcept>

namespace armstack::runtime::topics {

std::string name(std::string_view robot, std::string_view leaf) {
  std::string n(robot);
  n += '/';
  n += leaf;
  return n;
}

std::string joint_partition(uint32_t joint) {
  return "joint" + std::to_string(joint);
}

std::vector<std::string> joint_partitions(const std::vector<uint32_t>& joints, size_t joint_count) {
  std::vector<std::string> partitions;
  if (joints.empty()) {
    for (uint32_t j = 0; j < joint_count; ++j) partitions.push_back(joint_partition(j));
  } else {
    for (const uint32_t j : joints) partitions.push_back(joint_partition(j));
  }
  return partitions;
}

namespace {

constexpr Endpoint read(std::string_view leaf, bool per_joint = false) {
  return {leaf, Use::read, per_joint};
}
constexpr Endpoint write(std::string_view leaf, bool per_joint = false) {
  return {leaf, Use::write, per_joint};
}

// Every service writes its health and may read the others'.
constexpr std::array kPlanner{read(kGoal),
                              read(kCancel),
                              read(kProgram),
                              read(kGoalStatus),
                              read(kGripperState),
                              read(kJointState),
                              read(kHealth),
                              write(kCartesianTrajectory),
                              write(kJointTrajectory),
                              write(kGripperCommand),
                              write(kGoalStatus),
                              write(kHealth)};
constexpr std::array kIk{
    read(kCartesianTrajectory), read(kIkRequest), read(kJointState),  read(kHealth),
    write(kJointTrajectory),    write(kIkReply),  write(kGoalStatus), write(kHealth)};
constexpr std::array kController{read(kJointTrajectory),     read(kJointState),  read(kHealth),
                                 write(kMotorCommand, true), write(kGoalStatus), write(kHealth)};
constexpr std::array kMotorDriver{read(kMotorCommand, true), read(kHealth), write(kJointState),
                                  write(kHealth)};
constexpr std::array kGripper{read(kGripperCommand), read(kHealth), write(kGripperState),
                              write(kHealth)};
// Its ROS 2 topics (rt/…) are outside the table: DDS Security does not
// cover them, and a secure deployment refuses the bridge.
constexpr std::array kRos2Bridge{read(kJointState), read(kGoalStatus), read(kHealth), write(kGoal),
                                 write(kHealth)};
constexpr std::array kSceneService{read(kJointState),      read(kGripperState), read(kGoal),
                                   read(kJointTrajectory), read(kHealth),       write(kTransforms),
                                   write(kScene),          write(kHealth)};
}  // namespace

std::span<const Endpoint> endpoints_of(std::string_view service) {
  if (service == "planner") return kPlanner;
  if (service == "ik") return kIk;
  if (service == "controller") return kController;
  if (service == "motor_driver") return kMotorDriver;
  if (service == "gripper") return kGripper;
  if (service == "ros2_bridge") return kRos2Bridge;
  if (service == "scene") return kSceneService;
  throw std::invalid_argument("the topic table has no service '" + std::string(service) + "'");
}

}  // namespace armstack::runtime::topics
