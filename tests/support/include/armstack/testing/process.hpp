#pragma once
// Child processes for multi-process tests. Each is stopped by its own PID
// (never by name) when the test ends, even when an assertion fails.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace armstack::testing {

class Process {
 public:
  // Starts argv[0] (a path) with `env` added to the environment; stdout and
  // stderr go to `log` (for failure messages).
  Process(std::vector<std::string> argv, const std::map<std::string, std::string>& env,
          std::filesystem::path log);
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  Process(Process&& other) noexcept;
  ~Process();

  [[nodiscard]] pid_t pid() const { return pid_; }
  // Exit code once it has ended (-signal when killed by one).
  std::optional<int> poll();
  std::optional<int> wait(std::chrono::milliseconds timeout);
  // SIGTERM, then SIGKILL after `grace`; returns the exit status.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(5000));
  [[nodiscard]] std::string output() const;
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::filesystem::path log_;
  std::string name_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs a command to completion (killed by PID after `timeout`).
CommandResult run_command(std::vector<std::string> argv,
                          const std::map<std::string, std::string>& env,
                          std::chrono::milliseconds timeout);

std::string bin(const std::string& executable);  // build/bin/<executable>
std::string source_path(const std::string& relative);

}  // namespace armstack::testing
