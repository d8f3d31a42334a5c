// armstack launch / status / deploy emit: running deployments.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "armstack/config/deployment.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/launch/security.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/stop.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

fs::path bin_dir() {
  return fs::read_symlink("/proc/self/exe").parent_path();
}

std::string command_line(const std::string& exe, const std::vector<std::string>& args) {
  std::string s = exe;
  for (const auto& a : args) s += " " + a;
  return s;
}

// A CLI error for the plan's std::invalid_argument (a missing or unknown --host).
template <class Fn>
auto planned(Fn&& fn) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError(e.what());
  }
}

struct LaunchOptions {
  std::string deployment;
  std::string host;
  std::optional<uint32_t> domain;  // overrides the deployment's
  bool dry_run = false;
  double ready_timeout = 30;
  std::string security;  // overrides the deployment's security { dir }
};

// `armstack launch`: the supervisor in the foreground, every line of its
// children prefixed with the process name, until SIGINT/SIGTERM.
int run_launch(const config::LoadedDeployment& d, const LaunchOptions& o) {
  std::mutex print_mutex;
  launch::SupervisorOptions so;
  so.host = o.host;
  so.domain = o.domain;
  so.bin_dir = bin_dir();
  so.on_line = [&](const std::string& who, const std::string& line) {
    const std::lock_guard lock(print_mutex);
    std::cout << "[" << who << "] " << line << std::endl;
  };
  so.security_dir = o.security.empty() ? launch::security_dir(d) : fs::path(o.security);
  if (!so.security_dir.empty() && !security::Keystore(so.security_dir).has_ca() && !o.dry_run) {
    // A secure deployment is as easy to start as a plain one: the first
    // launch makes its keystore (`armstack security init` does the same).
    so.on_line("launch", "no keystore at " + so.security_dir.string() + ": creating it");
    const auto report =
        launch::init_security(so.security_dir, d, so.domain.value_or(d.proto.dds().domain()), {});
    for (const auto& line : report.lines) so.on_line("launch", "  " + line);
  }
  auto supervisor = planned([&] { return std::make_unique<launch::Supervisor>(d, so); });
  if (o.dry_run) {
    std::cout << supervisor->describe();
    return kOk;
  }
  runtime::StopSource stop;
  runtime::SignalStopper signals(stop);
  const auto started = Clock::now();
  supervisor->start();
  const size_t count = supervisor->processes().size();
  if (!supervisor->wait_ready(std::chrono::duration<double>(o.ready_timeout), &stop)) {
    const bool timed_out = !stop.stop_requested();
    if (timed_out) {
      so.on_line("launch",
                 "not every service is ready after " + std::to_string(o.ready_timeout) + " s");
    }
    const int code = supervisor->stop();
    return timed_out ? kTimeout : code;
  }
  so.on_line("launch",
             "all services ready (" + std::to_string(count) + " processes, " +
                 std::to_string(std::chrono::duration<double>(Clock::now() - started).count()) +
                 " s)");
  while (!stop.stop_requested()) supervisor->poll(10ms);
  return supervisor->stop();
}

struct StatusOptions {
  BusOptions bus;
  double listen = 1.2;
  bool json = false;
};

int run_status(const StatusOptions& o) {
  const auto robot = find_robot_config(o.bus.robot);
  const std::string name = robot_name(o.bus, robot);
  auto participant = make_participant(o.bus);
  runtime::HealthMonitor health(*participant, name);
  // `listen` s after the last health writer matched (at most 5 s more):
  // discovery, and with DDS Security each participant's authentication,
  // can take longer than one listening period.
  const auto listen =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.listen));
  const auto give_up = Clock::now() + listen + 5s;
  auto until = Clock::now() + listen;
  uint32_t matched = 0;
  while (Clock::now() < until && Clock::now() < give_up) {
    std::this_thread::sleep_for(20ms);
    health.update();
    const uint32_t now_matched = dds::subscription_matched(health.reader().handle());
    if (now_matched > matched) {
      matched = now_matched;
      until = Clock::now() + listen;
    }
  }
  nlohmann::json services = nlohmann::json::array();
  for (const auto& [key, e] : health.entries()) {
    services.push_back({{"service", e.service},
                        {"pid", e.instance},
                        {"state", runtime::to_string(e.state)},
                        {"detail", e.detail},
                        {"identity", e.identity},
                        {"joint_mask", e.joint_mask},
                        {"restarts", e.restarts},
                        {"loop",
                         {{"period_p50_us", e.loop.period_p50_us},
                          {"period_p99_us", e.loop.period_p99_us},
                          {"period_max_us", e.loop.period_max_us},
                          {"jitter_p99_us", e.loop.jitter_p99_us},
                          {"jitter_max_us", e.loop.jitter_max_us},
                          {"overruns", e.loop.overruns},
                          {"iterations", e.loop.iterations}}}});
  }
  if (o.json) {
    std::cout << nlohmann::json{{"robot", name}, {"services", services}}.dump() << "\n";
  } else if (services.empty()) {
    std::cout << "no services of robot '" << name << "' on domain " << o.bus.domain << "\n";
  } else {
    std::printf("%-13s %8s %-9s %-14s %9s %9s %9s %10s %8s %8s  %s\n", "service", "pid", "state",
                "identity", "p50 us", "p99 us", "max us", "jitter p99", "overruns", "restarts",
                "detail");
    for (const auto& [key, e] : health.entries()) {
      std::printf("%-13s %8u %-9s %-14s %9.1f %9.1f %9.1f %10.1f %8llu %8u  %s\n",
                  e.service.c_str(), e.instance, std::string(runtime::to_string(e.state)).c_str(),
                  e.identity.empty() ? "-" : e.identity.c_str(), e.loop.period_p50_us,
                  e.loop.period_p99_us, e.loop.period_max_us, e.loop.jitter_p99_us,
                  static_cast<unsigned long long>(e.loop.overruns), e.restarts, e.detail.c_str());
    }
  }
  return services.empty() ? kTimeout : kOk;
}

struct EmitOptions {
  std::string deployment, host, out, bin, security;
};

int run_emit(const EmitOptions& o) {
  const config::LoadedDeployment d = config::load_deployment(o.deployment);
  const auto processes = planned([&] { return launch::processes_for(d, o.host); });
  const std::string host_xml = planned([&] { return launch::host_config(d, o.host); });
  fs::create_directories(o.out);
  const std::string config_path =
      (fs::absolute(o.out) / ("cyclonedds-" + o.host + ".xml")).string();
  std::ofstream(config_path) << host_xml;
  std::cout << config_path << "\n";
  const std::string bin = o.bin.empty() ? bin_dir().string() : o.bin;
  const fs::path keystore = o.security.empty() ? launch::security_dir(d) : fs::path(o.security);
  for (const auto& p : processes) {
    const std::string unit = "armstack-" + d.proto.name() + "-" + p.name + ".service";
    std::vector<std::string> args = p.arguments;
    for (size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--robot") args[i + 1] = fs::absolute(args[i + 1]).string();
    }
    args.insert(args.end(), {"--dds-config", config_path});
    if (!keystore.empty()) {
      args.insert(args.end(),
                  {"--security", fs::absolute(keystore).string(), "--identity", p.name});
    }
    std::ofstream(fs::path(o.out) / unit)
        << "# Generated by armstack deploy emit from " << o.deployment << " for host " << o.host
        << "\n"
        << "[Unit]\nDescription=armstack " << d.proto.name() << ": " << p.name << "\n"
        << "After=network-online.target\nWants=network-online.target\n\n"
        << "[Service]\nExecStart=" << command_line((fs::path(bin) / p.executable).string(), args)
        << "\nRestart=on-failure\nRestartSec=" << d.proto.restart().backoff_s()
        << "\nKillSignal=SIGTERM\nTimeoutStopSec=5\n\n[Install]\nWantedBy=multi-user.target\n";
    std::cout << (fs::path(o.out) / unit).string() << "\n";
  }
  return kOk;
}

}  // namespace

Run add_launch_command(CLI::App& app) {
  auto o = std::make_shared<LaunchOptions>();
  app.add_option("deployment", o->deployment, "deployment (.pbtxt)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--host", o->host, "run this host's processes (a hosts { name }, or all)");
  app.add_flag("--dry-run", o->dry_run, "print the plan and start nothing");
  app.add_option("--domain", o->domain, "DDS domain id (default: the deployment's)")
      ->check(CLI::Range(0u, 232u));
  app.add_option("--ready-timeout", o->ready_timeout, "s to wait for every service to be ready");
  app.add_option("--security", o->security,
                 "DDS-Security keystore (default: the deployment's security { dir }); created "
                 "when missing");
  return [o] {
    const config::LoadedDeployment d = config::load_deployment(o->deployment);
    return run_launch(d, *o);
  };
}

Run add_status_command(CLI::App& app) {
  auto o = std::make_shared<StatusOptions>();
  add_bus_options(app, o->bus);
  app.add_option("--listen", o->listen,
                 "s to listen to the health topic after the last new writer matched (default "
                 "1.2; at most 5 s more in all)");
  app.add_flag("--json", o->json, "print JSON");
  return [o] { return run_status(*o); };
}

Run add_deploy_command(CLI::App& app) {
  auto o = std::make_shared<EmitOptions>();
  app.require_subcommand(1);
  CLI::App* emit =
      app.add_subcommand("emit", "write a host's Cyclone DDS config and systemd units");
  emit->add_option("deployment", o->deployment, "deployment (.pbtxt)")
      ->required()
      ->check(CLI::ExistingFile);
  emit->add_option("--host", o->host, "host name from the deployment")->required();
  emit->add_option("-o,--output", o->out, "output folder")->required();
  emit->add_option("--bin-dir", o->bin,
                   "where the executables are installed (default: beside armstack)");
  emit->add_option("--security", o->security,
                   "the keystore on that host (default: the deployment's security { dir })");
  return [o] { return run_emit(*o); };
}

}  // namespace armstack::cli
