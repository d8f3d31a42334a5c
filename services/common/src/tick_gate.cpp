#include "armstack/services/tick_gate.hpp"

#include <algorithm>

namespace armstack::services {

TickGate::TickGate(size_t joint_count, double rate_hz)
    : published_(joint_count, 0), rate_hz_(rate_hz) {}

std::optional<int64_t> TickGate::next(const JointStateCache& states) {
  const auto n = static_cast<uint32_t>(published_.size());
  int64_t newest = 0;
  for (uint32_t j = 0; j < n; ++j) {
    if (states.state_time_ns(j) <= published_[j]) return std::nullopt;
    for (uint32_t k = 0; k < j; ++k) {
      if (states.writer_of(k) == states.writer_of(j) &&
          states.state_time_ns(k) != states.state_time_ns(j)) {
        return std::nullopt;
      }
    }
    newest = std::max(newest, states.state_time_ns(j));
  }
  if (rate_hz_ > 0 && last_ns_ != 0 &&
      newest - last_ns_ < static_cast<int64_t>(0.999e9 / rate_hz_)) {
    return std::nullopt;
  }
  for (uint32_t j = 0; j < n; ++j) published_[j] = states.state_time_ns(j);
  last_ns_ = newest;
  return newest;
}

}  // namespace armstack::services
