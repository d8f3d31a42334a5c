#include "armstack/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/qos.hpp"
#include "armstack/launch/security.hpp"
#include "armstack/runtime/child_process.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/stop.hpp"

namespace armstack::launch {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

std::string command_line(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string describe_exit(int code) {
  return code < 0 ? "signal " + std::to_string(-code) : "exit code " + std::to_string(code);
}

std::string read_file(const std::string& path) {
  if (path.empty()) return {};
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string seconds_text(double s) {
  std::ostringstream out;
  out << s;
  return out.str();
}

}  // namespace

struct Supervisor::Child {
  config::PlannedProcess spec;
  std::vector<std::string> argv;
  pid_t pid = -1;
  int output = -1;      // read end of the child's stdout+stderr
  std::string partial;  // an unfinished output line
  uint32_t restarts = 0;
  double backoff = 0;
  std::optional<Clock::time_point> restart_at;
  bool ready = false;
  bool frozen = false;
  bool gave_up = false;
  std::optional<int> last_exit;
};

std::vector<config::PlannedProcess> processes_for(const config::LoadedDeployment& d,
                                                  const std::string& host) {
  if (d.proto.hosts_size() > 0 && host.empty()) {
    std::string names;
    for (const auto& h : d.proto.hosts()) names += (names.empty() ? "" : ", ") + h.name();
    throw std::invalid_argument("deployment '" + d.proto.name() + "' names hosts (" + names +
                                "): give --host NAME, or --host all to run everything here");
  }
  std::vector<config::PlannedProcess> out;
  for (const auto& p : d.processes) {
    if (host.empty() || host == "all" || p.host == host) out.push_back(p);
  }
  if (out.empty()) {
    throw std::invalid_argument("no process of the deployment runs on host '" + host + "'");
  }
  return out;
}

std::string host_config(const config::LoadedDeployment& d, const std::string& host) {
  std::string address;
  std::vector<std::string> peers;
  for (const auto& h : d.proto.hosts()) {
    const std::string a = h.address().empty() ? "127.0.0.1" : h.address();
    peers.push_back(a);
    if (h.name() == host) address = a;
  }
  if (address.empty()) throw std::invalid_argument("unknown host '" + host + "'");
  return dds::host_domain_config(address, peers, d.proto.dds().lease_s());
}

Supervisor::Supervisor(const config::LoadedDeployment& d, SupervisorOptions o)
    : deployment_(d), options_(std::move(o)) {
  const auto planned = processes_for(d, options_.host);
  for (const auto& q : d.proto.dds().qos()) {
    try {
      (void)dds::parse_profile_override(q);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(d.path.string() + ": dds { qos: \"" + q + "\" }: " + e.what());
    }
  }
  if (d.proto.dds().has_config_file()) {
    dds_config_path_ = config::resolve_next_to(d.path, d.proto.dds().config_file()).string();
  } else if (d.proto.hosts_size() > 0 && options_.host != "all") {
    char dir_template[] = "/tmp/armstack-launch-XXXXXX";
    const char* dir = ::mkdtemp(dir_template);
    if (dir == nullptr) {
      throw std::runtime_error("cannot create a folder for the DDS configuration");
    }
    temp_dir_ = dir;
    dds_config_path_ = temp_dir_ + "/cyclonedds-" + options_.host + ".xml";
    std::ofstream(dds_config_path_) << host_config(d, options_.host);
  }
  if (options_.security_dir.empty()) options_.security_dir = security_dir(d);
  if (!options_.security_dir.empty()) {
    options_.security_dir = fs::absolute(options_.security_dir);
    const auto report = check_security(options_.security_dir, d, domain());
    if (!report.problems.empty()) {
      std::string text;
      for (const auto& p : report.problems) text += "\n  " + p;
      throw std::runtime_error("the keystore " + options_.security_dir.string() +
                               " does not serve deployment '" + d.proto.name() + "':" + text);
    }
  }
  for (const auto& p : planned) {
    Child c;
    c.spec = p;
    c.argv = {(options_.bin_dir / p.executable).string()};
    c.argv.insert(c.argv.end(), p.arguments.begin(), p.arguments.end());
    for (size_t i = 1; i + 1 < c.argv.size(); ++i) {
      if (c.argv[i] == "--domain") c.argv[i + 1] = std::to_string(domain());
    }
    if (!dds_config_path_.empty()) c.argv.insert(c.argv.end(), {"--dds-config", dds_config_path_});
    if (!options_.security_dir.empty()) {
      // Each process is its own identity, named as the process.
      c.argv.insert(c.argv.end(),
                    {"--security", options_.security_dir.string(), "--identity", p.name});
    }
    c.backoff = d.proto.restart().backoff_s();
    children_.push_back(std::move(c));
  }
}

Supervisor::~Supervisor() {
  try {
    if (running_) (void)stop();
    if (!temp_dir_.empty()) fs::remove_all(temp_dir_);
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

uint32_t Supervisor::domain() const {
  return options_.domain.value_or(deployment_.proto.dds().domain());
}

std::string Supervisor::describe() const {
  std::ostringstream out;
  out << "deployment '" << deployment_.proto.name() << "'"
      << (options_.host.empty() ? "" : " host " + options_.host) << ": " << children_.size()
      << " processes, domain " << domain()
      << ", DDS: " << (dds_config_path_.empty() ? "built-in loopback" : dds_config_path_)
      << (options_.security_dir.empty()
              ? ", no DDS-Security"
              : ", DDS-Security keystore " + options_.security_dir.string() +
                    " (each process its own identity)")
      << "\n";
  for (const auto& c : children_) {
    std::string services;
    for (const auto& s : c.spec.services) services += (services.empty() ? "" : ",") + s;
    out << "  " << c.spec.name << " [" << c.spec.robot_name << ": " << services << "] "
        << command_line(c.argv) << "\n";
  }
  return out.str();
}

void Supervisor::say(const std::string& who, const std::string& line) const {
  if (options_.on_line) options_.on_line(who, line);
}

void Supervisor::start() {
  if (running_) return;
  dds::DomainOptions options(domain(), read_file(dds_config_path_));
  if (!options_.security_dir.empty()) {
    options.security =
        security::Keystore(options_.security_dir)
            .files(options_.security_identity.empty() ? kLauncher : options_.security_identity);
  }
  participant_ = std::make_unique<dds::Participant>(options);
  for (const auto& [name, robot] : deployment_.robots) {
    monitors_.emplace(name, std::make_unique<runtime::HealthMonitor>(*participant_, name));
  }
  running_ = true;
  for (auto& c : children_) start(c);
}

void Supervisor::start(Child& c) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  auto env = options_.env;
  env["ARMSTACK_RESTARTS"] = std::to_string(c.restarts);
  c.pid = runtime::spawn({c.argv, env, fds[1], fds[1]});
  ::close(fds[1]);
  c.output = fds[0];
  c.ready = false;
  c.frozen = false;
  c.restart_at.reset();
  say("launch", "started " + c.spec.name + " (pid " + std::to_string(c.pid) +
                    "): " + c.spec.executable + " " + command_line(c.spec.arguments));
}

void Supervisor::poll(std::chrono::milliseconds timeout) {
  pump_output(timeout);
  reap();
  restart_due();
  for (auto& [name, m] : monitors_) m->update();
  update_readiness();
}

void Supervisor::pump_output(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  for (const auto& c : children_) {
    if (c.output >= 0) fds.push_back({c.output, POLLIN, 0});
  }
  if (fds.empty()) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  if (::poll(fds.data(), fds.size(), static_cast<int>(timeout.count())) <= 0) return;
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

void Supervisor::reap() {
  for (auto& c : children_) {
    if (c.pid <= 0) continue;
    int status = 0;
    if (::waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
    const int code = runtime::exit_code(status);
    c.pid = -1;
    c.ready = false;
    c.frozen = false;
    c.last_exit = code;
    const auto& policy = deployment_.proto.restart();
    if (c.restarts >= policy.max_restarts()) {
      c.gave_up = true;
      say("launch", c.spec.name + " exited (" + describe_exit(code) + "); restarted " +
                        std::to_string(c.restarts) + " times already, giving up");
      continue;
    }
    say("launch", c.spec.name + " exited (" + describe_exit(code) + "); restarting in " +
                      seconds_text(c.backoff) + " s");
    c.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(c.backoff));
    c.backoff = std::min(c.backoff * 2, policy.max_backoff_s());
  }
}

void Supervisor::restart_due() {
  for (auto& c : children_) {
    if (c.restart_at && Clock::now() >= *c.restart_at) {
      ++c.restarts;
      start(c);
    }
  }
}

void Supervisor::update_readiness() {
  for (auto& c : children_) {
    if (c.pid <= 0) continue;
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
  }
}

bool Supervisor::all_ready() const {
  for (const auto& c : children_) {
    if (c.pid <= 0 || !c.ready) return false;
  }
  return true;
}

bool Supervisor::wait_ready(std::chrono::duration<double> timeout,
                            const runtime::StopSource* stop) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  while (!all_ready()) {
    if (Clock::now() > deadline || (stop && stop->stop_requested())) return false;
    poll(std::chrono::milliseconds(10));
  }
  return true;
}

bool Supervisor::wait_restarted(const std::string& name, uint32_t restarts,
                                std::chrono::duration<double> timeout) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  for (;;) {
    const Child& c = find(name);
    if (c.restarts >= restarts && c.pid > 0 && c.ready) return true;
    if (c.gave_up || Clock::now() > deadline) return false;
    poll(std::chrono::milliseconds(10));
  }
}

Supervisor::Child& Supervisor::find(const std::string& name) {
  for (auto& c : children_) {
    if (c.spec.name == name) return c;
  }
  throw std::out_of_range("deployment '" + deployment_.proto.name() + "' has no process '" + name +
                          "'");
}

const Supervisor::Child& Supervisor::find(const std::string& name) const {
  return const_cast<Supervisor*>(this)->find(
      name);  // NOLINT(cppcoreguidelines-pro-type-const-cast)
}

std::vector<ProcessStatus> Supervisor::processes() const {
  std::vector<ProcessStatus> out;
  for (const auto& c : children_) out.push_back(process(c.spec.name));
  return out;
}

ProcessStatus Supervisor::process(const std::string& name) const {
  const Child& c = find(name);
  return {c.spec.name, c.spec.services, c.pid,     c.restarts,
          c.ready,     c.frozen,        c.gave_up, c.last_exit};
}

void Supervisor::signal(const std::string& name, int signal) {
  Child& c = find(name);
  if (c.pid <= 0) throw std::runtime_error(name + " is not running");
  if (::kill(c.pid, signal) != 0) {
    throw std::runtime_error("cannot signal " + name + " (pid " + std::to_string(c.pid) + ")");
  }
  if (signal == SIGSTOP) c.frozen = true;
  if (signal == SIGCONT) c.frozen = false;
  say("launch", "sent signal " + std::to_string(signal) + " to " + name + " (pid " +
                    std::to_string(c.pid) + ")");
}

int Supervisor::end(Child& c, std::chrono::milliseconds grace, bool& killed) {
  c.restart_at.reset();
  if (c.frozen) ::kill(c.pid, SIGCONT);  // a stopped process cannot act on SIGTERM
  ::kill(c.pid, SIGTERM);
  int status = 0;
  const auto deadline = Clock::now() + grace;
  pid_t done = 0;
  while ((done = ::waitpid(c.pid, &status, WNOHANG)) == 0 && Clock::now() < deadline) {
    pump_output(std::chrono::milliseconds(5));
  }
  killed = done == 0;
  if (killed) {
    say("launch", c.spec.name + " did not stop within " +
                      seconds_text(std::chrono::duration<double>(grace).count()) +
                      " s: killing it");
    ::kill(c.pid, SIGKILL);
    ::waitpid(c.pid, &status, 0);
  }
  const int code = runtime::exit_code(status);
  say("launch", "stopped " + c.spec.name + " (" + describe_exit(code) + ")");
  c.pid = -1;
  c.ready = false;
  c.frozen = false;
  c.last_exit = code;
  return code;
}

int Supervisor::stop_process(const std::string& name, std::chrono::milliseconds grace) {
  Child& c = find(name);
  if (c.pid <= 0) throw std::runtime_error(name + " is not running");
  bool killed = false;
  const int code = end(c, grace, killed);
  drain_output(c);
  return code;
}

void Supervisor::drain_output(const Child& c) {
  // Up to its end of file: a process's last lines (its summary) can be more
  // than one read; bounded, for a grandchild that might hold the pipe.
  const auto deadline = Clock::now() + std::chrono::seconds(1);
  while (c.output >= 0 && Clock::now() < deadline) pump_output(std::chrono::milliseconds(5));
}

int Supervisor::stop(std::chrono::milliseconds grace) {
  if (!running_) return 0;
  int result = 0;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& c = *it;
    c.restart_at.reset();
    if (c.gave_up) result = 1;
    if (c.pid <= 0) continue;
    bool killed = false;
    if (end(c, grace, killed) != 0 || killed) result = 1;
  }
  for (const auto& c : children_) drain_output(c);
  for (auto& c : children_) {
    if (c.output >= 0) ::close(c.output);
    c.output = -1;
  }
  monitors_.clear();
  participant_.reset();
  running_ = false;
  return result;
}

BackgroundSupervisor::BackgroundSupervisor(const config::LoadedDeployment& deployment,
                                           SupervisorOptions options)
    : supervisor_(deployment, std::move(options)) {
  supervisor_.start();
  thread_ = std::thread([this] {
    for (;;) {
      {
        const std::lock_guard lock(mutex_);
        if (done_) return;
      }
      bool ready = false;
      {
        // Polled without waiting, the lock released in between: with()
        // waits for one round at most.
        const std::lock_guard lock(supervisor_mutex_);
        supervisor_.poll(std::chrono::milliseconds(0));
        ready = supervisor_.all_ready();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const std::lock_guard lock(mutex_);
      if (ready != ready_) {
        ready_ = ready;
        changed_.notify_all();
      }
    }
  });
}

BackgroundSupervisor::~BackgroundSupervisor() {
  try {
    (void)stop();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

bool BackgroundSupervisor::wait_ready(std::chrono::duration<double> timeout,
                                      const runtime::StopSource* stop) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  std::unique_lock lock(mutex_);
  while (!ready_ && Clock::now() < deadline && !(stop && stop->stop_requested())) {
    changed_.wait_for(lock, std::chrono::milliseconds(50));
  }
  return ready_;
}

int BackgroundSupervisor::stop() {
  {
    const std::lock_guard lock(mutex_);
    done_ = true;
  }
  if (thread_.joinable()) thread_.join();
  const std::lock_guard lock(supervisor_mutex_);
  return supervisor_.stop();
}

}  // namespace armstack::launch
