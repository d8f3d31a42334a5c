// armstack launch / status / deploy emit: running deployments.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "armstack/config/deployment.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/dds/qos.hpp"
#include "armstack/runtime/child_process.hpp"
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

// The processes of one host; "" = this machine when the deployment names no
// hosts; "all" = every process here, on loopback.
std::vector<config::PlannedProcess> processes_for(const config::LoadedDeployment& d,
                                                  const std::string& host) {
  if (d.proto.hosts_size() > 0 && host.empty()) {
    std::string names;
    for (const auto& h : d.proto.hosts()) names += (names.empty() ? "" : ", ") + h.name();
    throw CLI::ValidationError("deployment '" + d.proto.name() + "' names hosts (" + names +
                               "): give --host NAME, or --host all to run everything here");
  }
  std::vector<config::PlannedProcess> out;
  for (const auto& p : d.processes) {
    if (host.empty() || host == "all" || p.host == host) out.push_back(p);
  }
  if (out.empty())
    throw CLI::ValidationError("no process of the deployment runs on host '" + host + "'");
  return out;
}

// A host's Cyclone configuration: its address, the other hosts as peers.
std::string host_config(const config::LoadedDeployment& d, const std::string& host) {
  std::string address;
  std::vector<std::string> peers;
  for (const auto& h : d.proto.hosts()) {
    const std::string a = h.address().empty() ? "127.0.0.1" : h.address();
    peers.push_back(a);
    if (h.name() == host) address = a;
  }
  if (address.empty()) throw CLI::ValidationError("unknown host '" + host + "'");
  return dds::host_domain_config(address, peers, d.proto.dds().lease_s());
}

std::string command_line(const std::string& exe, const std::vector<std::string>& args) {
  std::string s = exe;
  for (const auto& a : args) s += " " + a;
  return s;
}

struct LaunchOptions {
  std::string deployment;
  std::string host;
  std::optional<uint32_t> domain;  // overrides the deployment's
  bool dry_run = false;
  double ready_timeout = 30;
};

struct Child {
  config::PlannedProcess spec;
  std::vector<std::string> argv;
  pid_t pid = -1;
  int output = -1;      // read end of the child's stdout+stderr
  std::string partial;  // an unfinished output line
  uint32_t restarts = 0;
  double backoff = 0;
  std::optional<Clock::time_point> restart_at;
  bool ready = false;
  bool gave_up = false;
};

class Launcher {
 public:
  Launcher(const config::LoadedDeployment& d, const LaunchOptions& o) : d_(d), o_(o) {}

  int run() {
    const auto processes = processes_for(d_, o_.host);
    for (const auto& q : d_.proto.dds().qos()) {
      try {
        (void)dds::parse_profile_override(q);
      } catch (const std::invalid_argument& e) {
        throw config::ConfigError(d_.path.string() + ": dds { qos: \"" + q + "\" }: " + e.what());
      }
    }
    std::string dds_config_path;
    if (d_.proto.dds().has_config_file()) {
      dds_config_path = config::resolve_next_to(d_.path, d_.proto.dds().config_file()).string();
    } else if (d_.proto.hosts_size() > 0 && o_.host != "all") {
      dds_config_path = write_host_config();
    }
    for (const auto& p : processes) {
      Child c;
      c.spec = p;
      c.argv = {(bin_dir() / p.executable).string()};
      c.argv.insert(c.argv.end(), p.arguments.begin(), p.arguments.end());
      for (size_t i = 1; i + 1 < c.argv.size(); ++i) {
        if (c.argv[i] == "--domain") c.argv[i + 1] = std::to_string(domain());
      }
      if (!dds_config_path.empty()) c.argv.insert(c.argv.end(), {"--dds-config", dds_config_path});
      c.backoff = d_.proto.restart().backoff_s();
      children_.push_back(std::move(c));
    }
    if (o_.dry_run) {
      std::cout << "deployment '" << d_.proto.name() << "'"
                << (o_.host.empty() ? "" : " host " + o_.host) << ": " << children_.size()
                << " processes, domain " << domain()
                << ", DDS: " << (dds_config_path.empty() ? "built-in loopback" : dds_config_path)
                << "\n";
      for (const auto& c : children_) {
        std::string services;
        for (const auto& s : c.spec.services) services += (services.empty() ? "" : ",") + s;
        std::cout << "  " << c.spec.name << " [" << c.spec.robot_name << ": " << services << "] "
                  << command_line(c.argv[0], {c.argv.begin() + 1, c.argv.end()}) << "\n";
      }
      return kOk;
    }
    runtime::StopSource stop;
    runtime::SignalStopper signals(stop);
    participant_ = std::make_unique<dds::Participant>(
        dds::DomainOptions{domain(), read_file(dds_config_path)});
    for (const auto& [name, robot] : d_.robots) {
      monitors_.emplace(name, std::make_unique<runtime::HealthMonitor>(*participant_, name));
    }
    const auto started = Clock::now();
    for (auto& c : children_) start(c);
    bool all_ready = false;
    while (!stop.stop_requested()) {
      pump_output(10);
      reap();
      restart_due();
      for (auto& [name, m] : monitors_) m->update();
      if (!all_ready) {
        all_ready = check_ready();
        if (all_ready) {
          say("launch",
              "all services ready (" + std::to_string(children_.size()) + " processes, " +
                  std::to_string(std::chrono::duration<double>(Clock::now() - started).count()) +
                  " s)");
        } else if (Clock::now() - started > std::chrono::duration<double>(o_.ready_timeout)) {
          say("launch",
              "not every service is ready after " + std::to_string(o_.ready_timeout) + " s");
          break;
        }
      } else {
        check_ready();  // reports restarted processes becoming ready again
      }
    }
    const bool timed_out = !all_ready && !stop.stop_requested();
    const int code = shutdown();
    return timed_out ? kTimeout : code;
  }

 private:
  [[nodiscard]] uint32_t domain() const { return o_.domain.value_or(d_.proto.dds().domain()); }

  static std::string read_file(const std::string& path) {
    if (path.empty()) return {};
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::string write_host_config() {
    char dir_template[] = "/tmp/armstack-launch-XXXXXX";
    const char* dir = ::mkdtemp(dir_template);
    if (dir == nullptr)
      throw std::runtime_error("cannot create a folder for the DDS configuration");
    temp_dir_ = dir;
    std::string path = temp_dir_ + "/cyclonedds-" + o_.host + ".xml";
    std::ofstream(path) << host_config(d_, o_.host);
    return path;
  }

  void say(const std::string& who, const std::string& line) {
    std::lock_guard lock(print_mutex_);
    std::cout << "[" << who << "] " << line << std::endl;
  }

  void start(Child& c) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    c.pid = runtime::spawn(
        {c.argv, {{"ARMSTACK_RESTARTS", std::to_string(c.restarts)}}, fds[1], fds[1]});
    ::close(fds[1]);
    c.output = fds[0];
    c.ready = false;
    c.restart_at.reset();
    say("launch", "started " + c.spec.name + " (pid " + std::to_string(c.pid) +
                      "): " + command_line(c.spec.executable, c.spec.arguments));
  }

  // Copies the children's output, each line prefixed with the process name.
  void pump_output(int timeout_ms) {
    std::vector<pollfd> fds;
    for (const auto& c : children_) {
      if (c.output >= 0) fds.push_back({c.output, POLLIN, 0});
    }
    if (fds.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return;
    }
    if (::poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
    for (auto& c : children_) {
      if (c.output < 0) continue;
      for (const auto& f : fds) {
        if (f.fd != c.output || !(f.revents & (POLLIN | POLLHUP))) continue;
        char buffer[4096];
        const ssize_t n = ::read(c.output, buffer, sizeof buffer);
        if (n <= 0) {
          if (!c.partial.empty()) say(c.spec.name, c.partial);
          c.partial.clear();
          ::close(c.output);
          c.output = -1;
          continue;
        }
        c.partial.append(buffer, static_cast<size_t>(n));
        size_t eol;
        while ((eol = c.partial.find('\n')) != std::string::npos) {
          say(c.spec.name, c.partial.substr(0, eol));
          c.partial.erase(0, eol + 1);
        }
      }
    }
  }

  void reap() {
    for (auto& c : children_) {
      if (c.pid <= 0) continue;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
      const int code = runtime::exit_code(status);
      c.pid = -1;
      const auto& policy = d_.proto.restart();
      if (c.restarts >= policy.max_restarts()) {
        c.gave_up = true;
        say("launch", c.spec.name + " exited (" + describe(code) + "); restarted " +
                          std::to_string(c.restarts) + " times already, giving up");
        continue;
      }
      say("launch", c.spec.name + " exited (" + describe(code) + "); restarting in " +
                        std::to_string(c.backoff) + " s");
      c.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(c.backoff));
      c.backoff = std::min(c.backoff * 2, policy.max_backoff_s());
    }
  }

  void restart_due() {
    for (auto& c : children_) {
      if (c.restart_at && Clock::now() >= *c.restart_at) {
        ++c.restarts;
        start(c);
      }
    }
  }

  static std::string describe(int code) {
    return code < 0 ? "signal " + std::to_string(-code) : "exit code " + std::to_string(code);
  }

  // A process is ready when each of its services reports ready from its pid.
  bool check_ready() {
    bool all = true;
    for (auto& c : children_) {
      if (c.pid <= 0) {
        all = false;
        continue;
      }
      bool ready = true;
      const auto& entries = monitors_.at(c.spec.robot_name)->entries();
      for (const auto& service : c.spec.services) {
        const auto it = entries.find({service, static_cast<uint32_t>(c.pid)});
        if (it == entries.end() || it->second.state != runtime::ServiceState::ready) ready = false;
      }
      if (ready && !c.ready) {
        std::string services;
        for (const auto& s : c.spec.services) services += (services.empty() ? "" : ", ") + s;
        say("launch", "ready: " + c.spec.name + " (" + services + ", pid " + std::to_string(c.pid) +
                          (c.restarts ? ", restart " + std::to_string(c.restarts) : "") + ")");
      }
      c.ready = ready;
      all = all && ready;
    }
    return all;
  }

  // Reverse order: SIGTERM, wait up to 5 s, then SIGKILL. 0 when every
  // process stopped cleanly and none was given up on.
  int shutdown() {
    int result = kOk;
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
      Child& c = *it;
      c.restart_at.reset();
      if (c.gave_up) result = kFailure;
      if (c.pid <= 0) continue;
      ::kill(c.pid, SIGTERM);
      int status = 0;
      const auto deadline = Clock::now() + 5s;
      pid_t done = 0;
      while ((done = ::waitpid(c.pid, &status, WNOHANG)) == 0 && Clock::now() < deadline) {
        pump_output(5);
      }
      if (done == 0) {
        say("launch", c.spec.name + " did not stop within 5 s: killing it");
        ::kill(c.pid, SIGKILL);
        ::waitpid(c.pid, &status, 0);
        result = kFailure;
      }
      const int code = runtime::exit_code(status);
      say("launch", "stopped " + c.spec.name + " (" + describe(code) + ")");
      if (code != 0) result = kFailure;
      c.pid = -1;
    }
    pump_output(0);
    for (auto& c : children_) {
      if (c.output >= 0) ::close(c.output);
    }
    if (!temp_dir_.empty()) fs::remove_all(temp_dir_);
    return result;
  }

  const config::LoadedDeployment& d_;
  LaunchOptions o_;
  std::vector<Child> children_;
  std::unique_ptr<dds::Participant> participant_;
  std::map<std::string, std::unique_ptr<runtime::HealthMonitor>> monitors_;
  std::mutex print_mutex_;
  std::string temp_dir_;
};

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
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(o.listen));
  while (Clock::now() < until) {
    std::this_thread::sleep_for(20ms);
    health.update();
  }
  nlohmann::json services = nlohmann::json::array();
  for (const auto& [key, e] : health.entries()) {
    services.push_back({{"service", e.service},
                        {"pid", e.instance},
                        {"state", runtime::to_string(e.state)},
                        {"detail", e.detail},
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
    std::printf("%-13s %8s %-9s %9s %9s %9s %10s %8s %8s  %s\n", "service", "pid", "state",
                "p50 us", "p99 us", "max us", "jitter p99", "overruns", "restarts", "detail");
    for (const auto& [key, e] : health.entries()) {
      std::printf("%-13s %8u %-9s %9.1f %9.1f %9.1f %10.1f %8llu %8u  %s\n", e.service.c_str(),
                  e.instance, std::string(runtime::to_string(e.state)).c_str(),
                  e.loop.period_p50_us, e.loop.period_p99_us, e.loop.period_max_us,
                  e.loop.jitter_p99_us, static_cast<unsigned long long>(e.loop.overruns),
                  e.restarts, e.detail.c_str());
    }
  }
  return services.empty() ? kTimeout : kOk;
}

struct EmitOptions {
  std::string deployment, host, out, bin;
};

int run_emit(const EmitOptions& o) {
  const config::LoadedDeployment d = config::load_deployment(o.deployment);
  const auto processes = processes_for(d, o.host);
  fs::create_directories(o.out);
  const std::string config_path =
      (fs::absolute(o.out) / ("cyclonedds-" + o.host + ".xml")).string();
  std::ofstream(config_path) << host_config(d, o.host);
  std::cout << config_path << "\n";
  const std::string bin = o.bin.empty() ? bin_dir().string() : o.bin;
  for (const auto& p : processes) {
    const std::string unit = "armstack-" + d.proto.name() + "-" + p.name + ".service";
    std::vector<std::string> args = p.arguments;
    for (size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--robot") args[i + 1] = fs::absolute(args[i + 1]).string();
    }
    args.insert(args.end(), {"--dds-config", config_path});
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
  return [o] {
    const config::LoadedDeployment d = config::load_deployment(o->deployment);
    return Launcher(d, *o).run();
  };
}

Run add_status_command(CLI::App& app) {
  auto o = std::make_shared<StatusOptions>();
  add_bus_options(app, o->bus);
  app.add_option("--listen", o->listen, "s to listen to the health topic (default 1.2)");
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
  return [o] { return run_emit(*o); };
}

}  // namespace armstack::cli
