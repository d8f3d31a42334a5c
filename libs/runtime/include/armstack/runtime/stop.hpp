#pragma once
// Cooperative shutdown: one StopSource per process, observed by every service.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace armstack::runtime {

class StopSource {
 public:
  void request_stop();
  [[nodiscard]] bool stop_requested() const { return stopped_.load(std::memory_order_acquire); }
  // Sleeps up to `timeout`; returns true when stop was requested.
  bool wait_for(std::chrono::nanoseconds timeout) const;

 private:
  std::atomic<bool> stopped_{false};
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
};

// Blocks SIGINT and SIGTERM in the calling thread (and threads it creates
// afterwards) and starts a thread that turns them into stop.request_stop().
// Call once, in main, before creating other threads. Returns the signal
// number that stopped the process, via `received`, when it happens.
class SignalStopper {
 public:
  explicit SignalStopper(StopSource& stop);
  ~SignalStopper();
  SignalStopper(const SignalStopper&) = delete;
  SignalStopper& operator=(const SignalStopper&) = delete;
  [[nodiscard]] int received() const { return received_.load(); }

 private:
  StopSource& stop_;
  std::atomic<int> received_{0};
  std::atomic<bool> quitting_{false};
  void* thread_ = nullptr;  // std::thread, hidden to keep <thread> out of the header
};

}  // namespace armstack::runtime
