#include "common.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace armstack::cli {

namespace {
CLI::Validator number_check(bool zero_allowed) {
  return CLI::Validator(
      [zero_allowed](std::string& text) -> std::string {
        double v = 0;
        const bool number = CLI::detail::lexical_cast(text, v) && std::isfinite(v);
        if (number && (zero_allowed ? v >= 0 : v > 0)) return "";
        return "'" + text + "' is not " +
               (zero_allowed ? "a number of 0 or more" : "a number greater than 0");
      },
      zero_allowed ? "NUMBER >= 0" : "NUMBER > 0");
}
}  // namespace

const CLI::Validator& non_negative() {
  static const CLI::Validator check = number_check(true);
  return check;
}

const CLI::Validator& positive() {
  static const CLI::Validator check = number_check(false);
  return check;
}

void add_security_options(CLI::App& command, SecurityOptions& options) {
  if (const char* env = std::getenv("ARMSTACK_SECURITY")) options.dir = env;
  if (const char* env = std::getenv("ARMSTACK_IDENTITY")) options.identity = env;
  command.add_option("--security", options.dir,
                     "DDS-Security keystore (armstack security init) to authenticate with "
                     "(default: $ARMSTACK_SECURITY; none: plain DDS)");
  command.add_option("--identity", options.identity,
                     "with --security: the identity to act as (default: $ARMSTACK_IDENTITY, "
                     "else operator; record: recorder; replay: replayer)");
}

std::optional<security::IdentityFiles> identity_files(const SecurityOptions& options,
                                                      const std::string& default_identity) {
  if (options.dir.empty()) return std::nullopt;
  return security::Keystore(options.dir)
      .files(options.identity.empty() ? default_identity : options.identity);
}

void add_bus_options(CLI::App& command, BusOptions& options, bool robot_required) {
  if (const char* env = std::getenv("ARMSTACK_DOMAIN")) {
    options.domain = static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
  }
  auto* robot = command.add_option("--robot", options.robot, "robot name or config (.pbtxt)");
  if (robot_required) robot->required();
  command.add_option("--domain", options.domain, "DDS domain id (default: $ARMSTACK_DOMAIN or 0)")
      ->check(CLI::Range(0u, 232u));
  command
      .add_option("--dds-config", options.dds_config,
                  "Cyclone DDS XML config (default: built-in loopback config)")
      ->check(CLI::ExistingFile);
  add_security_options(command, options.security);
}

std::optional<config::RobotConfig> find_robot_config(const std::string& robot) {
  const bool is_path = robot.find('/') != std::string::npos || robot.ends_with(".pbtxt");
  try {
    return config::load_robot(config::find_robot(robot));
  } catch (const config::ConfigError&) {
    if (is_path) throw;  // a named file must load; a bare name may have no config
    return std::nullopt;
  }
}

std::string robot_name(const BusOptions& options, const std::optional<config::RobotConfig>& cfg) {
  return cfg ? cfg->name() : options.robot;
}

std::unique_ptr<dds::Participant> make_participant(const BusOptions& options,
                                                   const std::string& default_identity) {
  std::string xml;
  if (!options.dds_config.empty()) {
    std::ifstream in(options.dds_config);
    std::ostringstream text;
    text << in.rdbuf();
    xml = text.str();
  }
  dds::DomainOptions domain(options.domain, xml);
  domain.security = identity_files(options.security, default_identity);
  return std::make_unique<dds::Participant>(domain);
}

}  // namespace armstack::cli
