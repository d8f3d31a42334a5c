#pragma once
// One message per control tick, or at most `rate_hz` of them, from the joint
// states: a tick is complete when every joint has a state newer than the
// last message's, and the joints of one driver all have that driver's
// latest tick (its states of a tick arrive one after another). For views of
// the arm (the ROS 2 bridge's joint states and TF, the scene's transforms).
#include <cstdint>
#include <optional>
#include <vector>

#include "armstack/services/joint_state_cache.hpp"

namespace armstack::services {

class TickGate {
 public:
  TickGate(size_t joint_count, double rate_hz);  // rate_hz 0: every tick
  // The instant of the next message (the newest joint state's) when one is
  // due, and then counts it as sent; nullopt when none is.
  std::optional<int64_t> next(const JointStateCache& states);

 private:
  std::vector<int64_t> published_;  // per joint: the state in the last message
  int64_t last_ns_ = 0;
  double rate_hz_;
};

}  // namespace armstack::services
