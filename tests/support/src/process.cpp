#include "armstack/testing/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "armstack/runtime/child_process.hpp"

namespace armstack::testing {

namespace {

int decode(int status) {
  return runtime::exit_code(status);
}

pid_t spawn(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env,
            const std::string& out_path, const std::string& err_path) {
  const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = err_path == out_path
                      ? out
                      : ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t pid = runtime::spawn({argv, env, out, err});
  if (out >= 0) ::close(out);
  if (err >= 0 && err != out) ::close(err);
  return pid;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string bin(const std::string& executable) {
  return std::string(ARMSTACK_BIN_DIR) + "/" + executable;
}

std::string source_path(const std::string& relative) {
  return std::string(ARMSTACK_SOURCE_DIR) + "/" + relative;
}

Process::Process(std::vector<std::string> argv, const std::map<std::string, std::string>& env,
                 std::filesystem::path log)
    : log_(std::move(log)), name_(std::filesystem::path(argv.at(0)).filename().string()) {
  std::filesystem::create_directories(log_.parent_path());
  pid_ = spawn(argv, env, log_.string(), log_.string());
}

Process::Process(Process&& other) noexcept
    : pid_(other.pid_),
      status_(other.status_),
      log_(std::move(other.log_)),
      name_(std::move(other.name_)) {
  other.pid_ = -1;
}

Process::~Process() {
  if (pid_ > 0 && !status_) stop();
}

std::optional<int> Process::poll() {
  if (status_ || pid_ <= 0) return status_;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) status_ = decode(status);
  return status_;
}

std::optional<int> Process::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return status_;
}

int Process::stop(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return -1;
  if (poll()) return *status_;
  ::kill(pid_, SIGTERM);
  if (wait(grace)) return *status_;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  status_ = decode(status);
  return *status_;
}

std::string Process::output() const {
  return slurp(log_);
}

CommandResult run_command(std::vector<std::string> argv,
                          const std::map<std::string, std::string>& env,
                          std::chrono::milliseconds timeout) {
  char dir_template[] = "/tmp/armstack-cmd-XXXXXX";
  const char* dir = ::mkdtemp(dir_template);
  if (dir == nullptr) throw std::runtime_error("mkdtemp failed");
  const std::string out_path = std::string(dir) + "/out", err_path = std::string(dir) + "/err";
  const pid_t pid = spawn(argv, env, out_path, err_path);
  CommandResult result;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      result.exit_code = decode(status);
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      result.exit_code = -SIGKILL;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  std::filesystem::remove_all(dir);
  return result;
}

}  // namespace armstack::testing
