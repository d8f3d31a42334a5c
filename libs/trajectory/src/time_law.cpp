#include "armstack/trajectory/time_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "plan_checks.hpp"

namespace armstack::trajectory {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::ok:
      return "ok";
    case PlanStatus::infeasible_duration:
      return "infeasible_duration";
    case PlanStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

QuinticTimeLaw::QuinticTimeLaw(double duration_s) : duration_(duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("quintic time law needs a finite duration > 0, got " +
                                std::to_string(duration_s));
  }
}

PlanResult<QuinticTimeLaw> QuinticTimeLaw::fastest(double distance, const MotionLimits& limits) {
  if (auto why = detail::check_request(distance, limits)) {
    return detail::fail<QuinticTimeLaw>(PlanStatus::invalid_input, *why);
  }
  if (std::isinf(limits.velocity) && std::isinf(limits.acceleration) && std::isinf(limits.jerk)) {
    return detail::fail<QuinticTimeLaw>(PlanStatus::invalid_input,
                                        "quintic law needs at least one finite limit");
  }
  if (distance == 0.0) return detail::success(QuinticTimeLaw());
  // Each term is 0 for an infinite limit.
  const double t = std::max({15.0 * distance / (8.0 * limits.velocity),
                             std::sqrt(10.0 * distance / (std::sqrt(3.0) * limits.acceleration)),
                             std::cbrt(60.0 * distance / limits.jerk)});
  return detail::success(QuinticTimeLaw(t));
}

PlanResult<QuinticTimeLaw> QuinticTimeLaw::with_duration(double distance,
                                                         const MotionLimits& limits,
                                                         double duration_s) {
  auto fast = fastest(distance, limits);
  if (!fast.ok()) return fast;
  PlanStatus status = PlanStatus::ok;
  if (auto why = detail::check_duration(duration_s, fast.value->duration(), status)) {
    return detail::fail<QuinticTimeLaw>(status, *why);
  }
  if (duration_s == 0.0) return fast;
  return detail::success(QuinticTimeLaw(duration_s));
}

PathParameter QuinticTimeLaw::at(double t) const {
  const double T = duration_;
  if (!(T > 0.0)) return {t >= 0.0 ? 1.0 : 0.0, 0.0, 0.0, 0.0};
  if (t <= 0.0) return {0.0, 0.0, 0.0, 60.0 / (T * T * T)};
  if (t >= T) return {1.0, 0.0, 0.0, 60.0 / (T * T * T)};
  const double u = t / T;
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {
      u3 * (10.0 - 15.0 * u + 6.0 * u2),
      30.0 * u2 * (1.0 - 2.0 * u + u2) / T,
      60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (T * T),
      60.0 * (1.0 - 6.0 * u + 6.0 * u2) / (T * T * T),
  };
}

double QuinticTimeLaw::peak_velocity() const {
  return duration_ > 0.0 ? 15.0 / (8.0 * duration_) : 0.0;
}

double QuinticTimeLaw::peak_acceleration() const {
  return duration_ > 0.0 ? 10.0 / (std::sqrt(3.0) * duration_ * duration_) : 0.0;
}

double QuinticTimeLaw::peak_jerk() const {
  return duration_ > 0.0 ? 60.0 / (duration_ * duration_ * duration_) : 0.0;
}

PathParameter evaluate(const TimeLaw& law, double t) {
  return std::visit([t](const auto& l) { return l.at(t); }, law);
}

double duration(const TimeLaw& law) {
  return std::visit([](const auto& l) { return l.duration(); }, law);
}

LawFamily family(const TimeLaw& law) {
  if (std::holds_alternative<QuinticTimeLaw>(law)) return LawFamily::quintic;
  if (std::holds_alternative<TrapezoidalTimeLaw>(law)) return LawFamily::trapezoidal;
  return LawFamily::s_curve;
}

namespace {
template <class Law>
PlanResult<TimeLaw> widen(PlanResult<Law> r) {
  PlanResult<TimeLaw> out;
  out.status = r.status;
  out.message = std::move(r.message);
  if (r.value) out.value = TimeLaw(std::move(*r.value));
  return out;
}
}  // namespace

PlanResult<TimeLaw> plan_fastest(LawFamily family, double distance, const MotionLimits& limits) {
  switch (family) {
    case LawFamily::quintic:
      return widen(QuinticTimeLaw::fastest(distance, limits));
    case LawFamily::trapezoidal:
      return widen(TrapezoidalTimeLaw::fastest(distance, limits));
    case LawFamily::s_curve:
      return widen(SCurveTimeLaw::fastest(distance, limits));
  }
  return detail::fail<TimeLaw>(PlanStatus::invalid_input, "unknown law family");
}

PlanResult<TimeLaw> plan_with_duration(LawFamily family, double distance,
                                       const MotionLimits& limits, double duration_s) {
  switch (family) {
    case LawFamily::quintic:
      return widen(QuinticTimeLaw::with_duration(distance, limits, duration_s));
    case LawFamily::trapezoidal:
      return widen(TrapezoidalTimeLaw::with_duration(distance, limits, duration_s));
    case LawFamily::s_curve:
      return widen(SCurveTimeLaw::with_duration(distance, limits, duration_s));
  }
  return detail::fail<TimeLaw>(PlanStatus::invalid_input, "unknown law family");
}

}  // namespace armstack::trajectory
