#pragma once
// What the benchmarks share: where things are, percentiles, JSON numbers and
// child processes owned (and stopped) by PID. Private domains come from
// runtime::DomainClaim.
#include <dds/dds.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "armstack/runtime/child_process.hpp"
#include "armstack/runtime/domain_claim.hpp"

namespace armstack::bench {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// Name in messages ("bench_latency: ..."), set by main.
inline std::string& program_name() {
  static std::string name = "bench";
  return name;
}

struct Paths {
  fs::path self;    // this executable
  fs::path bin;     // build/bin
  fs::path source;  // the source tree
  fs::path logs;    // build/bench-logs
};

inline Paths find_paths() {
  Paths p;
  p.self = fs::read_symlink("/proc/self/exe");
  p.bin = p.self.parent_path();
  p.source = ARMSTACK_SOURCE_DIR;
  p.logs = p.bin.parent_path() / "bench-logs";
  return p;
}

// Nearest-rank percentile; NaN for no samples.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

// The median of repeated measurements (rounds, repeats): NaN entries (a
// round that measured nothing) left out, the mean of the middle two for an
// even count; NaN when nothing is left.
inline double median(std::vector<double> v) {
  std::erase_if(v, [](double x) { return std::isnan(x); });
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

inline double us(int64_t ns) {
  return static_cast<double>(ns) * 1e-3;
}

// Rounded for output; null for NaN.
inline Json number(double v, double scale = 100.0) {
  if (!std::isfinite(v)) return nullptr;
  return std::round(v * scale) / scale;
}

// ---------------------------------------------------------------- processes

// Children this process started, for the watchdog.
inline std::mutex g_children_mutex;
inline std::vector<pid_t> g_children;

inline bool alive(pid_t pid) {
  if (::kill(pid, 0) != 0) return errno != ESRCH;
  // A zombie (exited, not reaped by whoever inherited it) is not running.
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto paren = line.rfind(')');
  return paren == std::string::npos || paren + 2 >= line.size() || line[paren + 2] != 'Z';
}

// A child process owned by PID: stopped with SIGTERM (then SIGKILL after `grace`) and
// reaped, never looked up by name.
class Child {
 public:
  Child(pid_t pid, std::string name, std::chrono::milliseconds grace = 5s)
      : pid_(pid), name_(std::move(name)), grace_(grace) {
    std::lock_guard lock(g_children_mutex);
    g_children.push_back(pid_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (!status_) (void)stop(grace_);
  }
  [[nodiscard]] pid_t pid() const { return pid_; }

  // The exit code once it has exited (reaps it).
  std::optional<int> poll() {
    if (status_) return status_;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) finished(status);
    return status_;
  }

  // Exit code (negative: signal); SIGKILL after `grace`.
  int stop(std::chrono::milliseconds grace) {
    if (poll()) return *status_;
    ::kill(pid_, SIGTERM);
    const auto deadline = Clock::now() + grace;
    while (!poll() && Clock::now() < deadline) std::this_thread::sleep_for(2ms);
    if (!status_) {
      std::cerr << program_name() << ": " << name_ << " (pid " << pid_ << ") ignored SIGTERM for "
                << grace.count() << " ms: SIGKILL\n";
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      finished(status);
    }
    return *status_;
  }

 private:
  void finished(int status) {
    status_ = runtime::exit_code(status);
    std::lock_guard lock(g_children_mutex);
    std::erase(g_children, pid_);
  }

  pid_t pid_;
  std::string name_;
  std::chrono::milliseconds grace_;
  std::optional<int> status_;
};

}  // namespace armstack::bench
