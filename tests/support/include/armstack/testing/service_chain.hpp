#pragma once
// A robot's services for a multi-process test, run by the project's process
// supervisor (launch::BackgroundSupervisor) as users run them: a deployment
// of one process per service (or one all-in-one process) on the test's
// domain, judged ready from health, each process's output kept and written
// to <logs>/<process>.log, and every process stopped by its PID when the
// test ends. A process that dies stays dead (no restarts): the tests using
// this fault the chain themselves; restarts are the fault matrix's subject.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "armstack/config/deployment.hpp"
#include "armstack/launch/supervisor.hpp"

namespace armstack::testing {

struct ServiceChainOptions {
  std::string robot_path;  // the robot config file
  uint32_t domain = 0;
  std::map<std::string, std::string> env;  // added to every process's environment
  std::filesystem::path logs;              // folder of the processes' logs
  bool all_in_one = false;                 // one process, "allinone"
  bool gripper = false;                    // a gripper process too
  // Further arguments by process name ("controller": --control-log …).
  std::map<std::string, std::vector<std::string>> arguments;
};

class ServiceChain {
 public:
  // Starts the processes: "motor_driver", "controller", "ik", "planner"
  // (and "gripper"), or "allinone".
  explicit ServiceChain(ServiceChainOptions options);
  ~ServiceChain();
  ServiceChain(const ServiceChain&) = delete;
  ServiceChain& operator=(const ServiceChain&) = delete;

  // True once every process reported ready (the planner only once the whole
  // chain is connected).
  bool wait_ready(std::chrono::duration<double> timeout);
  // -1 when not running.
  [[nodiscard]] pid_t pid(const std::string& process);
  // By the process's PID; SIGSTOP/SIGCONT freeze and thaw it.
  void signal(const std::string& process, int signal);
  // Stops one process (SIGTERM): its exit code.
  int stop_process(const std::string& process);
  [[nodiscard]] std::string output(const std::string& process) const;
  [[nodiscard]] std::string logs() const;  // every process's output, headed by its name
  // Stops every process still running, in reverse order: "" when each of
  // them exited with code 0, else a line for each one that did not.
  std::string stop();

 private:
  void append(const std::string& who, const std::string& line);

  ServiceChainOptions options_;
  config::LoadedDeployment deployment_;
  mutable std::mutex output_mutex_;
  std::map<std::string, std::string> output_;  // by process, "launch" for the supervisor
  std::unique_ptr<launch::BackgroundSupervisor> supervisor_;
};

}  // namespace armstack::testing
