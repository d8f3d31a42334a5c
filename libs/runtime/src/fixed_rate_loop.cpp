#include "armstack/runtime/fixed_rate_loop.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace armstack::runtime {

namespace {
constexpr int64_t kNsPerS = 1'000'000'000;

int64_t to_ns(const timespec& t) {
  return t.tv_sec * kNsPerS + t.tv_nsec;
}

timespec from_ns(int64_t ns) {
  timespec t;
  t.tv_sec = ns / kNsPerS;
  t.tv_nsec = ns % kNsPerS;
  return t;
}

int64_t monotonic_now() {
  timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now);
  return to_ns(now);
}
}  // namespace

std::string format(const LoopStatistics& s, double nominal_period_us) {
  char buffer[400];
  int n = std::snprintf(
      buffer, sizeof buffer,
      "period p50 %.1f us, p99 %.1f us, max %.1f us (nominal %.1f us), jitter p99 %.1f "
      "us, max %.1f us, %llu overruns in %llu iterations",
      s.period_p50_us, s.period_p99_us, s.period_max_us, nominal_period_us, s.jitter_p99_us,
      s.jitter_max_us, static_cast<unsigned long long>(s.overruns),
      static_cast<unsigned long long>(s.iterations));
  if (s.injected_stalls > 0 && n > 0 && static_cast<size_t>(n) < sizeof buffer) {
    std::snprintf(buffer + n, sizeof buffer - static_cast<size_t>(n),
                  ", %llu injected stalls (%.1f ms in all)",
                  static_cast<unsigned long long>(s.injected_stalls), s.injected_stall_ms);
  }
  return buffer;
}

FixedRateLoop::FixedRateLoop(double rate_hz, std::string name)
    : name_(std::move(name)), stalls_(StallInjector::from_environment(name_)) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("loop rate must be > 0 Hz, got " + std::to_string(rate_hz));
  }
  period_ns_ = static_cast<int64_t>(std::llround(1e9 / rate_hz));
  next_ = from_ns(monotonic_now() + period_ns_);
}

void FixedRateLoop::wait_next() {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) == EINTR) {
  }
  int64_t stall_ns = 0;
  if (stalls_) {
    stall_ns = stalls_->stall_due(monotonic_now());
    if (stall_ns > 0) {  // frozen, as a descheduled thread: the tick comes late
      const timespec until = from_ns(monotonic_now() + stall_ns);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr) == EINTR) {
      }
    }
  }
  const int64_t now = monotonic_now();
  int64_t next = to_ns(next_) + period_ns_;
  bool overrun = false;
  if (now >= next) {  // woke after the following tick was already due
    overrun = true;
    next += ((now - next) / period_ns_ + 1) * period_ns_;
  }
  next_ = from_ns(next);
  std::lock_guard lock(mutex_);
  ++iterations_;
  if (overrun) ++overruns_;
  if (stall_ns > 0) {
    ++injected_stalls_;
    injected_stall_ns_ += stall_ns;
  }
  if (last_wake_ns_ != 0) {
    const double period_us = static_cast<double>(now - last_wake_ns_) * 1e-3;
    periods_.add(period_us);
    jitters_.add(std::abs(period_us - static_cast<double>(period_ns_) * 1e-3));
  }
  last_wake_ns_ = now;
}

LoopStatistics FixedRateLoop::statistics() const {
  std::lock_guard lock(mutex_);
  LoopStatistics s;
  s.overruns = overruns_;
  s.iterations = iterations_;
  s.injected_stalls = injected_stalls_;
  s.injected_stall_ms = static_cast<double>(injected_stall_ns_) * 1e-6;
  s.period_max_us = periods_.max_us();
  s.period_p50_us = periods_.percentile_us(0.50);
  s.period_p99_us = periods_.percentile_us(0.99);
  s.jitter_p99_us = jitters_.percentile_us(0.99);
  s.jitter_max_us = jitters_.max_us();
  return s;
}

}  // namespace armstack::runtime
