#pragma once
// A deployment of one robot's services built in code rather than read from
// a file: for the tests and benchmarks that run the chain (one process per
// service, as deploy/per_service.pbtxt, or one all-in-one process) with
// arguments or a restart limit of their own.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "armstack/config/deployment.hpp"

namespace armstack::launch {

struct ChainSpec {
  std::string robot_path;   // the robot config file
  bool all_in_one = false;  // one process, "allinone"
  bool gripper = false;     // the gripper service too
  uint32_t max_restarts = 3;
  // Further arguments by process name ("controller": --control-log …).
  std::map<std::string, std::vector<std::string>> arguments;
};

// The processes are named after their service ("motor_driver",
// "controller", "ik", "planner", "gripper"), or "allinone". The text is
// written to `path` (for the record); relative robot paths resolve from it.
config::LoadedDeployment chain_deployment(const ChainSpec& spec, const std::filesystem::path& path);

}  // namespace armstack::launch
