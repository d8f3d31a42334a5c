#pragma once
// What the subcommands share: the robot and domain options, and a participant.
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "armstack/config/robot.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/launch/security.hpp"

namespace armstack::cli {

// Number checks that say the range in words (CLI11's own print the largest
// double's 309 digits as the upper bound).
const CLI::Validator& non_negative();  // 0 or more, finite
const CLI::Validator& positive();      // more than 0, finite

// DDS-Security for a command: the keystore and the identity to act as.
struct SecurityOptions {
  std::string dir;       // "" = plain DDS
  std::string identity;  // default: the command's own (operator, recorder, replayer)
};
// --security DIR ($ARMSTACK_SECURITY) and --identity NAME ($ARMSTACK_IDENTITY).
void add_security_options(CLI::App& command, SecurityOptions& options);
// The identity files, or nullopt without --security; `default_identity`
// when none was given.
std::optional<security::IdentityFiles> identity_files(const SecurityOptions& options,
                                                      const std::string& default_identity);

struct BusOptions {
  std::string robot;  // name or config path
  uint32_t domain = 0;
  std::string dds_config;  // XML file; empty = built-in loopback config
  SecurityOptions security;
};

// --robot (required unless `robot_required` is false: the command finds it
// elsewhere), --domain, --dds-config and the security options.
void add_bus_options(CLI::App& command, BusOptions& options, bool robot_required = true);

// The robot's config when one can be found (a path, or a name in the robot
// search path); nullopt for a bare name without a config.
std::optional<config::RobotConfig> find_robot_config(const std::string& robot);
std::string robot_name(const BusOptions& options, const std::optional<config::RobotConfig>& config);

// As `default_identity` when --security is given without --identity.
std::unique_ptr<dds::Participant> make_participant(
    const BusOptions& options, const std::string& default_identity = launch::kOperator);

}  // namespace armstack::cli
