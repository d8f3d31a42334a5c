#pragma once
// Result types shared by the planners: a status per call, never an exception
// for a request a user can get wrong (exceptions are kept for constructors
// given invalid shape parameters).
#include <limits>
#include <optional>
#include <string>

namespace armstack::trajectory {

enum class PlanStatus {
  ok,
  infeasible_duration,  // requested duration shorter than the minimum time
  invalid_input,        // NaN, negative limits, size mismatch, ...
};

[[nodiscard]] const char* to_string(PlanStatus status);

// Limits on one scalar coordinate (a joint, or the path length of a Cartesian
// move: then they bound the Euclidean norms of velocity, acceleration, jerk).
// +infinity means "unlimited"; each time law says which limits it needs finite.
struct MotionLimits {
  double velocity = std::numeric_limits<double>::infinity();      // > 0
  double acceleration = std::numeric_limits<double>::infinity();  // > 0
  double jerk = std::numeric_limits<double>::infinity();          // > 0
};

template <class T>
struct PlanResult {
  PlanStatus status = PlanStatus::invalid_input;
  std::string message;     // why, when status != ok; empty when ok
  std::optional<T> value;  // set exactly when status == ok
  [[nodiscard]] bool ok() const { return status == PlanStatus::ok; }
};

}  // namespace armstack::trajectory
