#pragma once
// main() of every service executable: common options, config, participant,
// signals, health publishing, one thread per service.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armstack/runtime/service.hpp"

namespace armstack::runtime {

using ServiceFactory = std::function<std::unique_ptr<Service>(const ServiceContext&)>;

struct ServiceEntry {
  std::string name;
  ServiceFactory make;
  // Whether the service exists for this robot (e.g. a gripper); null: always.
  std::function<bool(const config::RobotConfig&)> applies;
  // Runs a FixedRateLoop: a process hosting one runs Cyclone's receive,
  // event and delivery threads SCHED_FIFO too (when real time is allowed),
  // so the loop's writes and takes never wait behind an ordinary process.
  bool fixed_rate_loop = false;
};

// Parses --robot, --domain, --dds-config, --joints, --log-level; builds the
// services and runs them until SIGINT/SIGTERM. With `selectable`, also
// --services a,b,c to host a subset of `services` (default: every one that
// applies to the robot), all sharing one participant. Returns the process
// exit code: 0 after a clean stop, 2 for bad options or config, 1 when a
// service failed.
int run_services_main(int argc, char** argv, const std::string& program,
                      const std::vector<ServiceEntry>& services, bool selectable = false);

// The views' own option (ros2_bridge, scene): messages per second from the
// joint states, `--rate HZ` (0: every control tick). Takes it out of argv
// into `rate_hz` and returns the rest (argv[0] first) for
// run_services_main, or nullopt after printing what is wrong.
std::optional<std::vector<char*>> take_rate_option(int argc, char** argv,
                                                   const std::string& program, double& rate_hz);

// Creates a named logger writing to stderr ("[time] [name] [level] text").
std::shared_ptr<spdlog::logger> make_logger(const std::string& name);

}  // namespace armstack::runtime
