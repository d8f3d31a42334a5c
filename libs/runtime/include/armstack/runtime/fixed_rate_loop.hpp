#pragma once
// A loop that wakes at absolute times (no drift), with period statistics.
#include <time.h>

#include <cstdint>
#include <mutex>
#include <string>

#include "armstack/runtime/latency_histogram.hpp"

namespace armstack::runtime {

struct LoopStatistics {
  double period_p50_us = 0;
  double period_p99_us = 0;
  double period_max_us = 0;
  double jitter_p99_us = 0;  // |period - nominal period|
  double jitter_max_us = 0;
  uint64_t overruns = 0;  // ticks that started after the next tick was due
  uint64_t iterations = 0;
};

std::string format(const LoopStatistics& stats, double nominal_period_us);

class FixedRateLoop {
 public:
  explicit FixedRateLoop(double rate_hz);  // throws std::invalid_argument unless > 0
  // Sleeps until the next tick (CLOCK_MONOTONIC, TIMER_ABSTIME). After an
  // overrun the schedule skips the missed ticks instead of bursting.
  void wait_next();
  [[nodiscard]] LoopStatistics statistics() const;  // thread-safe
  [[nodiscard]] double period_s() const { return static_cast<double>(period_ns_) * 1e-9; }

 private:
  int64_t period_ns_;
  timespec next_{};
  int64_t last_wake_ns_ = 0;
  mutable std::mutex mutex_;
  LatencyHistogram periods_;
  LatencyHistogram jitters_;  // |period - nominal period|
  uint64_t overruns_ = 0;
  uint64_t iterations_ = 0;
};

}  // namespace armstack::runtime
