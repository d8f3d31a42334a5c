#pragma once
// How late this host wakes a sleeping thread, measured beside a timing test
// as its peer: a thread that sleeps to absolute 1 ms deadlines
// (CLOCK_MONOTONIC) and records how late each wake-up is. A test then allows
// its own timing what the host took from this thread in the same run (an
// idle VM whose vCPUs the host parks wakes threads milliseconds late).
#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

namespace armstack::testing {

class WakeProbe {
 public:
  WakeProbe();  // starts measuring
  ~WakeProbe();
  WakeProbe(const WakeProbe&) = delete;
  WakeProbe& operator=(const WakeProbe&) = delete;

  // Percentile q (0..1) of the wake-up lateness so far, ms; 0 before any.
  [[nodiscard]] double lateness_ms(double q) const;
  [[nodiscard]] size_t wakeups() const;

 private:
  mutable std::mutex mutex_;
  std::vector<double> lateness_ms_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace armstack::testing
