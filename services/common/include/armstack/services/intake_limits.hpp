#pragma once
// Bounds on what the services accept from the bus, whoever sends it: far
// above any plan the stack makes, so only a broken or hostile peer meets them.
#include <cstdint>

namespace armstack::services {

// An hour of motion at the planner's 10 ms sampling.
inline constexpr uint32_t kMaxTrajectoryPoints = 360'000;

}  // namespace armstack::services
