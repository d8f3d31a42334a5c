#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "armstack/trajectory/time_law.hpp"
#include "plan_checks.hpp"

namespace armstack::trajectory {

SCurveTimeLaw::SCurveTimeLaw(const SCurvePhases& phases) : phases_(phases) {
  const double tj = phases.jerk_time, ta = phases.accel_time, tv = phases.cruise_time;
  if (!std::isfinite(tj) || !std::isfinite(ta) || !std::isfinite(tv) || !(tj > 0.0) ||
      !(ta >= 2.0 * tj) || !(tv >= 0.0)) {
    throw std::invalid_argument("S-curve needs Tj > 0, Ta >= 2 Tj, Tv >= 0, got Tj " +
                                std::to_string(tj) + " s, Ta " + std::to_string(ta) + " s, Tv " +
                                std::to_string(tv) + " s");
  }
  duration_ = 2.0 * ta + tv;
  // Unit distance: the acceleration phase covers v Ta / 2, the cruise v Tv.
  velocity_ = 1.0 / (ta + tv);
  acceleration_ = velocity_ / (ta - tj);
  jerk_ = acceleration_ / tj;
}

PlanResult<SCurveTimeLaw> SCurveTimeLaw::fastest(double distance, const MotionLimits& limits) {
  if (auto why = detail::check_request(distance, limits)) {
    return detail::fail<SCurveTimeLaw>(PlanStatus::invalid_input, *why);
  }
  if (std::isinf(limits.jerk)) {
    return detail::fail<SCurveTimeLaw>(PlanStatus::invalid_input,
                                       "S-curve needs a finite jerk limit");
  }
  if (distance == 0.0) return detail::success(SCurveTimeLaw());
  const double d = distance, v = limits.velocity, a = limits.acceleration, j = limits.jerk;
  SCurvePhases p;
  // Case 1: the velocity limit is reached (then there may be a cruise).
  if (std::isfinite(v)) {
    if (v * j >= a * a) {  // acceleration saturates on the way to v
      p.jerk_time = a / j;
      p.accel_time = p.jerk_time + v / a;
    } else {  // v reached before a: no constant-acceleration segment
      p.jerk_time = std::sqrt(v / j);
      p.accel_time = 2.0 * p.jerk_time;
    }
    if (v * p.accel_time <= d) {
      p.cruise_time = d / v - p.accel_time;
      return detail::success(SCurveTimeLaw(p));
    }
  }
  // Case 2: no cruise; the peak velocity vp < v follows from the distance.
  p.cruise_time = 0.0;
  const double tj = std::cbrt(0.5 * d / j);  // pure jerk: d = 2 j Tj^3
  if (j * tj <= a) {
    p.jerk_time = tj;
    p.accel_time = 2.0 * tj;
  } else {  // acceleration saturates: vp^2 + vp a^2 / j - a d = 0
    const double b = a * a / j;
    const double vp = 2.0 * a * d / (b + std::sqrt(b * b + 4.0 * a * d));
    p.jerk_time = a / j;
    p.accel_time = std::max(p.jerk_time + vp / a, 2.0 * p.jerk_time);
  }
  return detail::success(SCurveTimeLaw(p));
}

PlanResult<SCurveTimeLaw> SCurveTimeLaw::with_duration(double distance, const MotionLimits& limits,
                                                       double duration_s) {
  auto fast = fastest(distance, limits);
  if (!fast.ok()) return fast;
  PlanStatus status = PlanStatus::ok;
  if (auto why = detail::check_duration(duration_s, fast.value->duration(), status)) {
    return detail::fail<SCurveTimeLaw>(status, *why);
  }
  if (duration_s == 0.0) return fast;
  if (distance == 0.0) {
    return detail::success(SCurveTimeLaw(SCurvePhases{0.25 * duration_s, 0.5 * duration_s, 0.0}));
  }
  const double k = duration_s / fast.value->duration();
  const SCurvePhases& f = fast.value->phases();
  SCurvePhases p{k * f.jerk_time, k * f.accel_time, k * f.cruise_time};
  p.accel_time = std::max(p.accel_time, 2.0 * p.jerk_time);
  return detail::success(SCurveTimeLaw(p));
}

PathParameter SCurveTimeLaw::first_half(double u) const {
  const double tj = phases_.jerk_time, ta = phases_.accel_time;
  const double j = jerk_, a = acceleration_, v = velocity_;
  if (u < tj) return {j * u * u * u / 6.0, 0.5 * j * u * u, j * u, j};
  if (u < ta - tj) {  // constant acceleration
    const double w = u - tj;
    const double v1 = 0.5 * j * tj * tj;
    return {j * tj * tj * tj / 6.0 + v1 * w + 0.5 * a * w * w, v1 + a * w, a, 0.0};
  }
  if (u < ta) {  // ramp down, written from the end of the phase (w = Ta - u)
    const double w = ta - u;
    return {0.5 * v * ta - v * w + j * w * w * w / 6.0, v - 0.5 * j * w * w, j * w, -j};
  }
  return {v * (u - 0.5 * ta), v, 0.0, 0.0};  // cruise
}

PathParameter SCurveTimeLaw::at(double t) const {
  const double T = duration_;
  if (!(T > 0.0)) return {t >= 0.0 ? 1.0 : 0.0, 0.0, 0.0, 0.0};
  if (t < 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (t > T) return {1.0, 0.0, 0.0, 0.0};
  if (t <= 0.5 * T) return first_half(t);
  PathParameter p = first_half(T - t);  // s(t) = 1 - s(T - t)
  p.s = 1.0 - p.s;
  p.sdd = -p.sdd;
  return p;
}

}  // namespace armstack::trajectory
