#include "armstack/testing/wake_probe.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

namespace armstack::testing {

namespace {
int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1'000'000'000LL + t.tv_nsec;
}
}  // namespace

WakeProbe::WakeProbe()
    : thread_([this] {
        int64_t due = now_ns();
        while (!stop_.load()) {
          due += 1'000'000;
          const timespec at{static_cast<time_t>(due / 1'000'000'000),
                            static_cast<long>(due % 1'000'000'000)};
          while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
          }
          const int64_t woke = now_ns();
          {
            const std::lock_guard lock(mutex_);
            lateness_ms_.push_back(static_cast<double>(woke - due) * 1e-6);
          }
          due = std::max(due, woke - 1'000'000);  // after a stall, no burst
        }
      }) {}

WakeProbe::~WakeProbe() {
  stop_ = true;
  thread_.join();
}

double WakeProbe::lateness_ms(double q) const {
  std::vector<double> v;
  {
    const std::lock_guard lock(mutex_);
    v = lateness_ms_;
  }
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

size_t WakeProbe::wakeups() const {
  const std::lock_guard lock(mutex_);
  return lateness_ms_.size();
}

}  // namespace armstack::testing
