#pragma once
// Point-to-point time laws: s(t) from 0 to 1 over [0, duration], at rest at
// both ends. Every law can be evaluated at any t: outside [0, T] the value at
// the nearest end is returned (t clamped), so s = 0 before and s = 1 after.
//
// Families (all symmetric: s(T - t) = 1 - s(t)):
//   QuinticTimeLaw      minimum jerk, C-infinity inside, jerk jumps at the ends.
//   TrapezoidalTimeLaw  bang-coast-bang acceleration: C1 (acceleration jumps,
//                       jerk is reported as 0: it is a Dirac at the switches).
//   SCurveTimeLaw       seven segments of constant jerk (+J, 0, -J, 0, -J, 0, +J):
//                       C2, jerk piecewise constant.
//
// Each family has `fastest(distance, limits)`, the minimum-time law moving a
// distance under the limits, and `with_duration(distance, limits, T)`, the
// fastest law uniformly stretched in time to T >= minimum time (same phase
// proportions; velocity / k, acceleration / k^2, jerk / k^3, so the limits
// still hold). Limits apply to distance * s(t) and its derivatives.
//
// A zero distance gives a law of duration 0 from `fastest` (s = 1 for t >= 0,
// s = 0 before, all derivatives 0); `with_duration(0, limits, T)` gives the
// family's limit shape (quintic, triangle, pure-jerk S) of duration T.
#include <variant>

#include "armstack/trajectory/plan_status.hpp"

namespace armstack::trajectory {

struct PathParameter {
  double s = 0;     // 0..1
  double sd = 0;    // ds/dt, 1/s
  double sdd = 0;   // d2s/dt2, 1/s^2
  double sddd = 0;  // jerk, 1/s^3
};

// Quintic (minimum-jerk) law: s = 10 u^3 - 15 u^4 + 6 u^5, u = t / T.
// Zero velocity and acceleration at both ends; clamps t to [0, T].
class QuinticTimeLaw {
 public:
  explicit QuinticTimeLaw(double duration_s);  // throws std::invalid_argument unless > 0
  // T = max(15 d / (8 v), sqrt(10 d / (sqrt(3) a)), cbrt(60 d / j)); at least one
  // limit must be finite.
  [[nodiscard]] static PlanResult<QuinticTimeLaw> fastest(double distance,
                                                          const MotionLimits& limits);
  [[nodiscard]] static PlanResult<QuinticTimeLaw> with_duration(double distance,
                                                                const MotionLimits& limits,
                                                                double duration_s);
  [[nodiscard]] PathParameter at(double t) const;
  [[nodiscard]] double duration() const { return duration_; }
  // Peak |sd|, |sdd| and |sddd| over the move: 15/(8T), 10/(sqrt(3) T^2), 60/T^3.
  [[nodiscard]] double peak_velocity() const;
  [[nodiscard]] double peak_acceleration() const;
  [[nodiscard]] double peak_jerk() const;

 private:
  QuinticTimeLaw() = default;  // zero duration (zero distance)
  double duration_ = 0;
};

// Trapezoidal velocity: accelerate for `accel_time`, cruise, decelerate for
// `accel_time`. accel_time == duration / 2 is the triangular profile.
class TrapezoidalTimeLaw {
 public:
  // Throws std::invalid_argument unless 0 < accel_time_s <= duration_s / 2 (finite).
  TrapezoidalTimeLaw(double duration_s, double accel_time_s);
  // Minimum time: cruise at v when d >= v^2 / a (T = d/v + v/a), otherwise a
  // triangle with T = 2 sqrt(d / a). Needs finite a; v may be infinite.
  [[nodiscard]] static PlanResult<TrapezoidalTimeLaw> fastest(double distance,
                                                              const MotionLimits& limits);
  [[nodiscard]] static PlanResult<TrapezoidalTimeLaw> with_duration(double distance,
                                                                    const MotionLimits& limits,
                                                                    double duration_s);
  [[nodiscard]] PathParameter at(double t) const;
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] double accel_time() const { return accel_time_; }
  [[nodiscard]] double cruise_time() const { return duration_ - 2 * accel_time_; }
  [[nodiscard]] bool triangular() const { return !(cruise_time() > 0); }
  [[nodiscard]] double peak_velocity() const { return velocity_; }
  [[nodiscard]] double peak_acceleration() const { return acceleration_; }

 private:
  TrapezoidalTimeLaw() = default;  // zero duration (zero distance)
  double duration_ = 0, accel_time_ = 0, velocity_ = 0, acceleration_ = 0;
};

// Durations of the phases of a symmetric seven-segment S-curve.
struct SCurvePhases {
  double jerk_time = 0;    // Tj: each ramp of acceleration (segments 1, 3, 5, 7)
  double accel_time = 0;   // Ta: whole acceleration phase (segments 1-3), >= 2 Tj
  double cruise_time = 0;  // Tv: constant velocity (segment 4), >= 0
};

// Jerk-limited seven-segment S-curve in exact closed form (cubic pieces).
// Degenerate cases: Ta == 2 Tj (no constant-acceleration segment), Tv == 0
// (no cruise), both.
class SCurveTimeLaw {
 public:
  // Throws std::invalid_argument unless Tj > 0, Ta >= 2 Tj, Tv >= 0 (finite).
  explicit SCurveTimeLaw(const SCurvePhases& phases);
  // Minimum time (Biagiotti & Melchiorri, "Trajectory Planning for Automatic
  // Machines and Robots", sec. 3.4): jerk always at j; the acceleration
  // reaches a unless the move is too short; the velocity reaches v unless the
  // move is too short. Needs finite j; v and a may be infinite.
  [[nodiscard]] static PlanResult<SCurveTimeLaw> fastest(double distance,
                                                         const MotionLimits& limits);
  [[nodiscard]] static PlanResult<SCurveTimeLaw> with_duration(double distance,
                                                               const MotionLimits& limits,
                                                               double duration_s);
  [[nodiscard]] PathParameter at(double t) const;
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] const SCurvePhases& phases() const { return phases_; }
  [[nodiscard]] double peak_velocity() const { return velocity_; }
  [[nodiscard]] double peak_acceleration() const { return acceleration_; }
  [[nodiscard]] double peak_jerk() const { return jerk_; }

 private:
  SCurveTimeLaw() = default;  // zero duration (zero distance)
  [[nodiscard]] PathParameter first_half(double t) const;
  SCurvePhases phases_;
  double duration_ = 0, velocity_ = 0, acceleration_ = 0, jerk_ = 0;
};

// Any of the three, for paths that do not care which.
using TimeLaw = std::variant<QuinticTimeLaw, TrapezoidalTimeLaw, SCurveTimeLaw>;
enum class LawFamily { quintic, trapezoidal, s_curve };

[[nodiscard]] PathParameter evaluate(const TimeLaw& law, double t);
[[nodiscard]] double duration(const TimeLaw& law);
[[nodiscard]] LawFamily family(const TimeLaw& law);
[[nodiscard]] PlanResult<TimeLaw> plan_fastest(LawFamily family, double distance,
                                               const MotionLimits& limits);
[[nodiscard]] PlanResult<TimeLaw> plan_with_duration(LawFamily family, double distance,
                                                     const MotionLimits& limits, double duration_s);

}  // namespace armstack::trajectory
