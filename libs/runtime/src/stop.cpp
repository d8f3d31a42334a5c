#include "armstack/runtime/stop.hpp"

#include <pthread.h>
#include <signal.h>

#include <thread>

namespace armstack::runtime {

void StopSource::request_stop() {
  {
    std::lock_guard lock(mutex_);
    stopped_.store(true, std::memory_order_release);
  }
  cv_.notify_all();
}

bool StopSource::wait_for(std::chrono::nanoseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return stop_requested(); });
}

namespace {
sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);  // used by the destructor to end the waiting thread
  return set;
}
}  // namespace

SignalStopper::SignalStopper(StopSource& stop) : stop_(stop) {
  sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = new std::thread([this, set] {
    for (;;) {
      int signal_number = 0;
      if (sigwait(&set, &signal_number) != 0) continue;
      if (quitting_.load()) return;
      if (signal_number == SIGUSR1) continue;
      received_.store(signal_number);
      stop_.request_stop();
    }
  });
}

SignalStopper::~SignalStopper() {
  auto* thread = static_cast<std::thread*>(thread_);
  quitting_.store(true);
  pthread_kill(thread->native_handle(), SIGUSR1);
  thread->join();
  delete thread;
  // Unblock what the constructor blocked, so the thread that made us (and
  // the threads it makes later) get SIGINT/SIGTERM again.
  sigset_t set = stop_signals();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

}  // namespace armstack::runtime
