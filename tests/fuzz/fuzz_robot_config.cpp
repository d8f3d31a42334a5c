// Robot configs (deploy/robots/*.pbtxt) from any text: parse_robot() either
// throws ConfigError or returns a config from which every derived model
// (geometry, limits, drives, gains, initial positions) builds without error.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armstack/config/robot.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armstack::config;
  const std::string text(reinterpret_cast<const char*>(data), size);
  RobotConfig robot;
  try {
    robot = parse_robot(text, "fuzz.pbtxt");
  } catch (const ConfigError&) {
    return 0;
  }
  try {
    if (robot.kind == RobotKind::arm3r) {
      (void)arm3r_geometry(robot);
      (void)arm3r_limits(robot);
    } else {
      (void)five_bar_geometry(robot);
      (void)five_bar_limits(robot);
    }
    for (const auto& joint : robot.proto.joints()) {
      (void)drive_params(joint);
      (void)pid_gains(joint);
      (void)feedforward_model(joint);
    }
    (void)initial_positions(robot);
  } catch (const std::exception& e) {
    armstack::fuzz::bug("fuzz_robot_config",
                        std::string("an accepted config fails later: ") + e.what());
  }
  return 0;
}
