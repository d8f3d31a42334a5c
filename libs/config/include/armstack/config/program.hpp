#pragma once
// Loading and checking robot programs (deploy/programs/*.pbtxt).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "armstack/config/error.hpp"
#include "armstack/config/program.pb.h"
#include "armstack/config/robot.hpp"

namespace armstack::config {

// One step, with named points resolved.
struct ResolvedStep {
  enum Kind { move, gripper, wait } kind = move;
  std::string label;  // "move P2 (LIN)", "close the gripper", "wait 0.5 s"
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  MotionKind motion = PTP;
  TimeLawKind law = QUINTIC;
  double duration_s = 0;  // move: 0 fastest; wait: seconds
  bool close = false;     // gripper
};

struct LoadedProgram {
  RobotProgram proto;
  std::filesystem::path path;
  std::vector<ResolvedStep> steps;
};

// Parses, validates (every problem at its file:line:col: unknown points,
// steps without an action, duplicate point names, a program for another
// robot, a gripper step for a robot without one) and resolves named points.
LoadedProgram load_program(const std::filesystem::path& path, const RobotConfig& robot);
LoadedProgram parse_program(const std::string& text, const std::string& file,
                            const RobotConfig& robot);

}  // namespace armstack::config
