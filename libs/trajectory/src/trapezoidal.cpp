#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "armstack/trajectory/time_law.hpp"
#include "plan_checks.hpp"

namespace armstack::trajectory {

TrapezoidalTimeLaw::TrapezoidalTimeLaw(double duration_s, double accel_time_s)
    : duration_(duration_s), accel_time_(accel_time_s) {
  if (!std::isfinite(duration_s) || !std::isfinite(accel_time_s) || !(accel_time_s > 0.0) ||
      !(accel_time_s <= 0.5 * duration_s)) {
    throw std::invalid_argument(
        "trapezoidal time law needs 0 < accel_time <= duration / 2, got duration " +
        std::to_string(duration_s) + " s, accel_time " + std::to_string(accel_time_s) + " s");
  }
  // Unit distance: v (T - Ta) = 1, a = v / Ta.
  velocity_ = 1.0 / (duration_ - accel_time_);
  acceleration_ = velocity_ / accel_time_;
}

PlanResult<TrapezoidalTimeLaw> TrapezoidalTimeLaw::fastest(double distance,
                                                           const MotionLimits& limits) {
  if (auto why = detail::check_request(distance, limits)) {
    return detail::fail<TrapezoidalTimeLaw>(PlanStatus::invalid_input, *why);
  }
  if (std::isinf(limits.acceleration)) {
    return detail::fail<TrapezoidalTimeLaw>(PlanStatus::invalid_input,
                                            "trapezoidal law needs a finite acceleration limit");
  }
  if (distance == 0.0) return detail::success(TrapezoidalTimeLaw());
  const double v = limits.velocity, a = limits.acceleration;
  if (v * v >= a * distance) {  // v never reached (also v = inf): triangle
    const double ta = std::sqrt(distance / a);
    return detail::success(TrapezoidalTimeLaw(2.0 * ta, ta));
  }
  const double total = distance / v + v / a;
  return detail::success(TrapezoidalTimeLaw(total, std::min(v / a, 0.5 * total)));
}

PlanResult<TrapezoidalTimeLaw> TrapezoidalTimeLaw::with_duration(double distance,
                                                                 const MotionLimits& limits,
                                                                 double duration_s) {
  auto fast = fastest(distance, limits);
  if (!fast.ok()) return fast;
  PlanStatus status = PlanStatus::ok;
  if (auto why = detail::check_duration(duration_s, fast.value->duration(), status)) {
    return detail::fail<TrapezoidalTimeLaw>(status, *why);
  }
  if (duration_s == 0.0) return fast;
  if (distance == 0.0) return detail::success(TrapezoidalTimeLaw(duration_s, 0.5 * duration_s));
  const double k = duration_s / fast.value->duration();
  return detail::success(
      TrapezoidalTimeLaw(duration_s, std::min(k * fast.value->accel_time(), 0.5 * duration_s)));
}

PathParameter TrapezoidalTimeLaw::at(double t) const {
  const double T = duration_;
  if (!(T > 0.0)) return {t >= 0.0 ? 1.0 : 0.0, 0.0, 0.0, 0.0};
  if (t < 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (t > T) return {1.0, 0.0, 0.0, 0.0};
  // First half directly, second half by symmetry s(t) = 1 - s(T - t).
  const bool mirror = t > 0.5 * T;
  const double u = mirror ? T - t : t;
  PathParameter p;
  if (u < accel_time_) {
    p = {0.5 * acceleration_ * u * u, acceleration_ * u, acceleration_, 0.0};
  } else {
    p = {velocity_ * (u - 0.5 * accel_time_), velocity_, 0.0, 0.0};
  }
  if (mirror) {
    p.s = 1.0 - p.s;
    p.sdd = -p.sdd;
  }
  return p;
}

}  // namespace armstack::trajectory
