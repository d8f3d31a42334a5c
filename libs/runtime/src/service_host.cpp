#include "armstack/runtime/service_host.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "armstack/runtime/health.hpp"
#include "armstack/runtime/joint_mask.hpp"

namespace armstack::runtime {

std::shared_ptr<spdlog::logger> make_logger(const std::string& name) {
  if (auto existing = spdlog::get(name)) return existing;
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  return logger;
}

namespace {

uint32_t default_domain() {
  const char* env = std::getenv("ARMSTACK_DOMAIN");
  return env == nullptr ? 0u : static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
}

std::string read_dds_config(const std::string& path) {
  if (path.empty()) return {};
  std::ifstream in(path);
  if (!in) throw config::ConfigError(path + ": cannot open the DDS configuration file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

int run_services_main(int argc, char** argv, const std::string& program,
                      const std::vector<ServiceEntry>& available, bool selectable) {
  CLI::App app("armstack " + program + ": runs the " + program +
               " service until SIGINT or SIGTERM");
  std::string robot_arg;
  uint32_t domain = default_domain();
  std::string dds_config_path;
  std::vector<uint32_t> joints;
  std::string log_level = "info";
  app.add_option("--robot", robot_arg, "robot config (.pbtxt path) or robot name")->required();
  app.add_option("--domain", domain, "DDS domain id (default: $ARMSTACK_DOMAIN or 0)")
      ->check(CLI::Range(0u, 232u));
  app.add_option("--dds-config", dds_config_path,
                 "Cyclone DDS XML config (default: built-in loopback-only config; "
                 "CYCLONEDDS_URI overrides both)");
  app.add_option("--joints", joints, "joint indices this process serves (default: all)")
      ->delimiter(',');
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  std::string realtime_arg = "auto";
  app.add_option("--realtime", realtime_arg,
                 "real-time loops: auto (SCHED_FIFO and locked memory when allowed, else a "
                 "warning), required, off")
      ->check(CLI::IsMember({"off", "auto", "required"}));
  std::string control_log;
  app.add_option("--control-log", control_log,
                 "controller: write every control tick to this CSV file (armstack plot reads it)");
  std::string security_dir;
  std::string identity;
  app.add_option("--security", security_dir,
                 "DDS-Security keystore (armstack security init): authenticate, encrypt, and use "
                 "only the topics this identity is granted");
  app.add_option("--identity", identity,
                 "with --security: the identity to run as (the process's name in the deployment)");
  std::vector<std::string> qos_overrides;
  app.add_option("--qos", qos_overrides,
                 "override a QoS profile: NAME:key=value,… (depth, deadline_ms, lease_ms, "
                 "reliability, durability); repeatable");
  std::vector<std::string> selected;
  if (selectable) {
    std::vector<std::string> names;
    names.reserve(available.size());
    for (const auto& e : available) names.push_back(e.name);
    app.add_option("--services", selected,
                   "services to host in this process (default: every one that applies)")
        ->delimiter(',')
        ->check(CLI::IsMember(names));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  auto log = make_logger(program);
  const RealtimeMode realtime = parse_realtime_mode(realtime_arg);
  if (realtime != RealtimeMode::off) {
    const RealtimeOutcome locked = lock_process_memory();
    if (locked.granted) {
      log->info("{}", locked.detail);
    } else if (realtime == RealtimeMode::required) {
      log->error("--realtime required: {}", locked.detail);
      return 2;
    } else {
      log->warn("{}", locked.detail);
    }
  }

  // Signals are blocked before any other thread exists (DDS makes its own).
  StopSource stop;
  SignalStopper signals(stop);

  std::vector<ServiceEntry> services;
  std::unique_ptr<config::RobotConfig> robot;
  std::unique_ptr<dds::Participant> participant;
  std::vector<std::unique_ptr<Service>> instances;
  bool realtime_threads = false;
  try {
    for (const auto& spec : qos_overrides) {
      try {
        dds::override_profile(spec);
      } catch (const std::invalid_argument& e) {
        throw config::ConfigError(std::string("--qos: ") + e.what());
      }
    }
    robot =
        std::make_unique<config::RobotConfig>(config::load_robot(config::find_robot(robot_arg)));
    for (uint32_t j : joints) {
      if (j >= robot->joint_count()) {
        throw config::ConfigError("--joints: joint " + std::to_string(j) + " does not exist; " +
                                  robot->name() + " has joints 0.." +
                                  std::to_string(robot->joint_count() - 1));
      }
    }
    if (joints.empty()) {
      for (uint32_t j = 0; j < robot->joint_count(); ++j) joints.push_back(j);
    }
    for (const auto& entry : available) {
      const bool chosen = selected.empty() ? (!entry.applies || entry.applies(*robot))
                                           : std::find(selected.begin(), selected.end(),
                                                       entry.name) != selected.end();
      if (chosen) services.push_back(entry);
    }
    dds::DomainOptions domain_options(domain, read_dds_config(dds_config_path));
    if (!security_dir.empty()) {
      if (identity.empty()) {
        throw config::ConfigError("--security " + security_dir +
                                  ": give --identity NAME, the process's name in the deployment");
      }
      domain_options.security = security::Keystore(security_dir).files(identity);
    } else if (!identity.empty()) {
      throw config::ConfigError("--identity " + identity + " needs --security DIR");
    }
    const bool has_loop = std::any_of(services.begin(), services.end(),
                                      [](const ServiceEntry& e) { return e.fixed_rate_loop; });
    domain_options.realtime_threads =
        has_loop && realtime != RealtimeMode::off && realtime_allowed();
    realtime_threads = domain_options.realtime_threads;
    participant = std::make_unique<dds::Participant>(domain_options);
    std::string joint_list;
    for (uint32_t j : joints) joint_list += (joint_list.empty() ? "" : ",") + std::to_string(j);
    std::string service_list;
    for (const auto& e : services) service_list += (service_list.empty() ? "" : ",") + e.name;
    log->info("starting {}: robot {} ({}), domain {}, DDS config: {}, joints {}, {}", service_list,
              robot->name(), robot->path.string(), domain,
              dds::describe_domain_config(domain_options), joint_list,
              identity.empty() ? std::string("no DDS-Security")
                               : "DDS-Security identity " + identity + " (" + security_dir + ")");
    for (const auto& entry : services) {
      ServiceContext context{
          *participant, *robot,   services.size() == 1 ? log : make_logger(entry.name),
          joints,       realtime, control_log};
      instances.push_back(entry.make(context));
    }
  } catch (const config::ConfigError& e) {
    log->error("bad configuration:\n{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    log->error("cannot start: {}", e.what());
    return 1;
  }

  std::unique_ptr<HealthPublisher> health;
  try {
    // A process serving a subset of the joints says which.
    const uint32_t mask = joints.size() < robot->joint_count() ? joint_mask(joints) : 0;
    health = std::make_unique<HealthPublisher>(*participant, robot->name(), mask);
  } catch (const std::exception& e) {
    log->error("cannot publish health: {}", e.what());
    return 1;
  }
  std::atomic<bool> failed{false};
  std::vector<std::thread> threads;
  threads.reserve(instances.size());
  for (auto& service : instances) {
    threads.emplace_back([&, s = service.get()] {
      try {
        s->run(stop);
      } catch (const std::exception& e) {
        log->error("{} failed: {}", s->name(), e.what());
        failed.store(true);
        stop.request_stop();
      }
    });
  }

  // Health of every hosted service at 10 Hz until stopped. A failure here
  // stops the services; it never leaves their threads running.
  if (realtime_threads) {
    const auto outcome = make_thread_realtime(kHealthPriority);
    if (!outcome.granted) log->warn("health publisher at normal priority: {}", outcome.detail);
  }
  try {
    while (!stop.wait_for(std::chrono::milliseconds(100))) {
      for (auto& service : instances) {
        health->publish(std::string(service->name()), service->health().snapshot());
      }
    }
    for (auto& service : instances) {
      HealthStatus::Snapshot last = service->health().snapshot();
      last.state = ServiceState::stopping;
      health->publish(std::string(service->name()), last);
    }
  } catch (const std::exception& e) {
    log->error("health publishing failed: {}", e.what());
    failed.store(true);
    stop.request_stop();
  }
  for (auto& t : threads) t.join();
  if (signals.received() != 0) log->info("stopped by signal {}", signals.received());
  return failed.load() ? 1 : 0;
}

std::optional<std::vector<char*>> take_rate_option(int argc, char** argv,
                                                   const std::string& program, double& rate_hz) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a != "--rate") {
      if (a == "--help" || a == "-h") {
        std::cout << program << " options: --rate HZ messages per second from the joint states "
                  << "(default " << rate_hz << "; 0: every control tick)\n";
      }
      rest.push_back(argv[i]);
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << program << ": --rate needs a value: messages per second, or 0 for every "
                << "control tick\n";
      return std::nullopt;
    }
    char* end = nullptr;
    rate_hz = std::strtod(argv[++i], &end);
    if (end == argv[i] || *end != '\0' || !(rate_hz >= 0) || rate_hz > 1e6) {
      std::cerr << program << ": --rate '" << argv[i]
                << "': give messages per second from 0 (every control tick) to 1000000\n";
      return std::nullopt;
    }
  }
  return rest;
}

}  // namespace armstack::runtime
