#pragma once
// The process supervisor: the processes a deployment runs on one host,
// started, judged ready from the health topic, restarted with back-off up to
// the deployment's limit, signalled or frozen by name (always by their PID),
// and stopped in reverse order. `armstack launch` and `armstack accuracy`,
// the integration tests and the benchmarks run deployments through it.
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "armstack/config/deployment.hpp"

namespace armstack::dds {
class Participant;
}
namespace armstack::runtime {
class HealthMonitor;
class StopSource;
}  // namespace armstack::runtime

namespace armstack::launch {

// The processes of `host`: "" when the deployment names no hosts, a host's
// name, or "all" (every process, here). Throws std::invalid_argument naming
// the hosts when the deployment has some and none is given.
std::vector<config::PlannedProcess> processes_for(const config::LoadedDeployment& deployment,
                                                  const std::string& host);

// A host's Cyclone configuration: its own address, the other hosts as peers.
std::string host_config(const config::LoadedDeployment& deployment, const std::string& host);

struct SupervisorOptions {
  std::string host;                        // as processes_for()
  std::optional<uint32_t> domain;          // overrides the deployment's
  std::filesystem::path bin_dir;           // where the services' executables are
  std::map<std::string, std::string> env;  // added to every child's environment
  // The DDS-Security keystore; overrides the deployment's `security { dir }`.
  std::filesystem::path security_dir;
  // The identity the supervisor itself reads health as (default "launcher");
  // a process that is already another identity on the domain passes that
  // one (Cyclone takes one identity per process and domain).
  std::string security_identity;
  // Each line the children print, and the supervisor's own reports (who is
  // "launch"); called from the thread that calls poll().
  std::function<void(const std::string& who, const std::string& line)> on_line;
};

struct ProcessStatus {
  std::string name;
  std::vector<std::string> services;
  pid_t pid = -1;  // -1 while not running
  uint32_t restarts = 0;
  bool ready = false;            // each of its services reported ready from this PID
  bool frozen = false;           // sent SIGSTOP, not SIGCONT since
  bool gave_up = false;          // exited with the restart limit reached
  std::optional<int> last_exit;  // exit code, or -signal, of its last run
};

class Supervisor {
 public:
  // Plans (checks the deployment's QoS overrides, writes the host's DDS
  // configuration when it needs one); starts nothing.
  Supervisor(const config::LoadedDeployment& deployment, SupervisorOptions options);
  ~Supervisor();  // stop() when still running
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  [[nodiscard]] uint32_t domain() const;
  // "" when the processes use the built-in loopback configuration.
  [[nodiscard]] const std::string& dds_config_path() const { return dds_config_path_; }
  // The plan, a line per process with its command line.
  [[nodiscard]] std::string describe() const;

  void start();
  // One round, waiting up to `timeout` for output: copies the children's
  // output, notices exits (a restart after the back-off, or giving up at the
  // limit), starts due restarts, reads health and reports readiness changes.
  void poll(std::chrono::milliseconds timeout);
  [[nodiscard]] bool all_ready() const;
  // poll() until all_ready() (true), or `timeout` or `stop` (false).
  bool wait_ready(std::chrono::duration<double> timeout, const runtime::StopSource* stop = nullptr);
  // poll() until `name` runs with `restarts` restarts and is ready again.
  bool wait_restarted(const std::string& name, uint32_t restarts,
                      std::chrono::duration<double> timeout);

  [[nodiscard]] std::vector<ProcessStatus> processes() const;
  // Throws std::out_of_range for a name the deployment does not have.
  [[nodiscard]] ProcessStatus process(const std::string& name) const;
  // Sends `signal` to the running process `name` by its PID. SIGSTOP
  // freezes it (until SIGCONT); stop() thaws a frozen one first. Throws
  // std::runtime_error when it is not running.
  void signal(const std::string& name, int signal);

  // Stops the running process `name` as stop() does and does not restart
  // it: its exit code (-signal when it was killed by one). Throws
  // std::runtime_error when it is not running.
  int stop_process(const std::string& name,
                   std::chrono::milliseconds grace = std::chrono::milliseconds(5000));

  // Reverse order: SIGTERM, up to `grace` each, then SIGKILL. 0 when every
  // process stopped cleanly and none had been given up on, else 1.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(5000));

 private:
  struct Child;
  void say(const std::string& who, const std::string& line) const;
  void start(Child& child);
  // SIGTERM (after SIGCONT when frozen), then SIGKILL after `grace`: the
  // exit code; `killed` when it took SIGKILL.
  int end(Child& child, std::chrono::milliseconds grace, bool& killed);
  void pump_output(std::chrono::milliseconds timeout);
  void drain_output(const Child& child);  // until its output ends (at most 1 s)
  void reap();
  void restart_due();
  void update_readiness();
  Child& find(const std::string& name);
  [[nodiscard]] const Child& find(const std::string& name) const;

  const config::LoadedDeployment& deployment_;
  SupervisorOptions options_;
  std::string dds_config_path_;
  std::string temp_dir_;
  std::vector<Child> children_;
  std::unique_ptr<dds::Participant> participant_;
  std::map<std::string, std::unique_ptr<runtime::HealthMonitor>> monitors_;
  bool running_ = false;
};

// A Supervisor polled on a thread of its own, for a caller busy with other
// work (`armstack accuracy`): restarts and output go on meanwhile.
class BackgroundSupervisor {
 public:
  // Starts the deployment's processes and the polling thread.
  BackgroundSupervisor(const config::LoadedDeployment& deployment, SupervisorOptions options);
  ~BackgroundSupervisor();  // stop()
  BackgroundSupervisor(const BackgroundSupervisor&) = delete;
  BackgroundSupervisor& operator=(const BackgroundSupervisor&) = delete;

  // True once every process is ready; false after `timeout` or `stop`.
  bool wait_ready(std::chrono::duration<double> timeout, const runtime::StopSource* stop = nullptr);
  // Ends the polling thread, then Supervisor::stop(); its result (again: 0).
  int stop();

  // Runs fn(supervisor) between two polls, from any thread: signal(),
  // process(), stop_process() for a caller busy with other work.
  template <class Fn>
  decltype(auto) with(Fn&& fn) {
    const std::lock_guard lock(supervisor_mutex_);
    return std::forward<Fn>(fn)(supervisor_);
  }

 private:
  Supervisor supervisor_;
  std::mutex supervisor_mutex_;  // held while polling, and by with()
  std::mutex mutex_;
  std::condition_variable changed_;
  bool ready_ = false;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace armstack::launch
