#pragma once
// Input checks shared by the planners (internal).
#include <cmath>
#include <optional>
#include <string>

#include "armstack/trajectory/plan_status.hpp"

namespace armstack::trajectory::detail {

// +inf or finite > 0.
inline bool valid_limit(double x) {
  return x > 0.0 && !std::isnan(x);
}

inline std::string describe(const MotionLimits& l) {
  return "(v " + std::to_string(l.velocity) + ", a " + std::to_string(l.acceleration) + ", j " +
         std::to_string(l.jerk) + ")";
}

// Message when distance/limits are unusable, nullopt when fine.
inline std::optional<std::string> check_request(double distance, const MotionLimits& l) {
  if (!std::isfinite(distance) || distance < 0.0) {
    return "distance must be finite and >= 0, got " + std::to_string(distance);
  }
  if (!valid_limit(l.velocity) || !valid_limit(l.acceleration) || !valid_limit(l.jerk)) {
    return "limits must be > 0 (or +infinity for none), got " + describe(l);
  }
  return std::nullopt;
}

template <class T>
PlanResult<T> fail(PlanStatus status, std::string message) {
  PlanResult<T> r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

template <class T>
PlanResult<T> success(T value) {
  PlanResult<T> r;
  r.status = PlanStatus::ok;
  r.value = std::move(value);
  return r;
}

// Common part of with_duration(): checks the duration against the minimum.
// Returns a message (and sets status) when the request cannot be met.
inline std::optional<std::string> check_duration(double duration, double minimum,
                                                 PlanStatus& status) {
  if (!std::isfinite(duration) || duration < 0.0) {
    status = PlanStatus::invalid_input;
    return "duration must be finite and >= 0, got " + std::to_string(duration);
  }
  // Relative slack for durations computed from the same minimum elsewhere.
  if (duration < minimum * (1.0 - 1e-12)) {
    status = PlanStatus::infeasible_duration;
    return "requested duration " + std::to_string(duration) + " s is shorter than the minimum " +
           std::to_string(minimum) + " s for these limits";
  }
  return std::nullopt;
}

}  // namespace armstack::trajectory::detail
