#pragma once
// Loading and checking robot descriptions, and turning them into the plain
// parameter structs of the algorithm libraries (the only place that does).
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "armstack/config/error.hpp"
#include "armstack/config/robot.pb.h"
#include "armstack/control/joint_controller.hpp"
#include "armstack/kinematics/arm3r.hpp"
#include "armstack/kinematics/fivebar.hpp"
#include "armstack/plant/drive.hpp"

namespace armstack::config {

enum class RobotKind { arm3r, five_bar };

struct RobotConfig {
  Robot proto;                 // as parsed, defaults applied by protobuf
  std::filesystem::path path;  // where it came from ("<inline>" when not a file)
  RobotKind kind = RobotKind::arm3r;
  [[nodiscard]] const std::string& name() const { return proto.name(); }
  [[nodiscard]] size_t joint_count() const { return static_cast<size_t>(proto.joints_size()); }
};

// Parses and validates; ConfigError naming file:line:col and the fix.
RobotConfig load_robot(const std::filesystem::path& path);
RobotConfig parse_robot(const std::string& text, const std::string& file);

// A robot given as a path (contains '/' or ends in .pbtxt) or as a name,
// looked up as <dir>/<name>.pbtxt in $ARMSTACK_ROBOTS_DIR, ./deploy/robots
// and the source tree's deploy/robots. ConfigError listing where it looked.
std::filesystem::path find_robot(const std::string& name_or_path);

kinematics::Arm3RGeometry arm3r_geometry(const RobotConfig& robot);
kinematics::FiveBarGeometry five_bar_geometry(const RobotConfig& robot);
kinematics::JointLimits3 arm3r_limits(const RobotConfig& robot);
kinematics::JointLimits2 five_bar_limits(const RobotConfig& robot);
plant::DriveParams drive_params(const Joint& joint);
control::PidGains pid_gains(const Joint& joint);
control::FeedForwardModel feedforward_model(const Joint& joint);
Eigen::VectorXd initial_positions(const RobotConfig& robot);

}  // namespace armstack::config
