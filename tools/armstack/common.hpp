#pragma once
// What the subcommands share: the robot and domain options, and a participant.
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "armstack/config/robot.hpp"
#include "armstack/dds/entity.hpp"

namespace armstack::cli {

struct BusOptions {
  std::string robot;  // name or config path
  uint32_t domain = 0;
  std::string dds_config;  // XML file; empty = built-in loopback config
};

void add_bus_options(CLI::App& command, BusOptions& options);

// The robot's config when one can be found (a path, or a name in the robot
// search path); nullopt for a bare name without a config.
std::optional<config::RobotConfig> find_robot_config(const std::string& robot);
std::string robot_name(const BusOptions& options, const std::optional<config::RobotConfig>& config);

std::unique_ptr<dds::Participant> make_participant(const BusOptions& options);

}  // namespace armstack::cli
