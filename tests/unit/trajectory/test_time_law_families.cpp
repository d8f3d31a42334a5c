// Properties of the three time-law families: boundary conditions, continuity
// at every segment boundary, limits over seeded random requests, minimum time,
// derivatives against finite differences, stretching and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "armstack/trajectory/time_law.hpp"
#include "trajectory_test_support.hpp"

namespace armstack::trajectory {
namespace {

using testing::kSeed;
using testing::log_uniform;
using testing::random_distance;
using testing::random_limits;
using testing::within;

constexpr int kRandomCases = 10000;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr LawFamily kFamilies[] = {LawFamily::quintic, LawFamily::trapezoidal, LawFamily::s_curve};

// Segment boundaries of a law (where a derivative may jump).
std::vector<double> breakpoints(const TimeLaw& law) {
  const double T = duration(law);
  std::vector<double> b{0.0, 0.5 * T, T};
  if (const auto* tr = std::get_if<TrapezoidalTimeLaw>(&law)) {
    b.insert(b.end(), {tr->accel_time(), T - tr->accel_time()});
  } else if (const auto* sc = std::get_if<SCurveTimeLaw>(&law)) {
    const SCurvePhases& p = sc->phases();
    b.insert(b.end(), {p.jerk_time, p.accel_time - p.jerk_time, p.accel_time, T - p.accel_time,
                       T - p.accel_time + p.jerk_time, T - p.jerk_time});
  }
  std::sort(b.begin(), b.end());
  return b;
}

// Analytic peaks of the unit law: |sd|, |sdd|, |sddd| (jerk 0 for trapezoid).
struct Peaks {
  double v, a, j;
};
Peaks peaks(const TimeLaw& law) {
  return std::visit(
      [](const auto& l) -> Peaks {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, TrapezoidalTimeLaw>) {
          return {l.peak_velocity(), l.peak_acceleration(), 0.0};
        } else {
          return {l.peak_velocity(), l.peak_acceleration(), l.peak_jerk()};
        }
      },
      law);
}

TimeLaw fastest_or_die(LawFamily f, double d, const MotionLimits& l) {
  auto r = plan_fastest(f, d, l);
  EXPECT_TRUE(r.ok()) << r.message;
  return *r.value;
}

// Checks boundary conditions, 0 <= s <= 1, monotonicity and the limits at
// the breakpoints and at `random_times` random times.
void check_law(const TimeLaw& law, double d, const MotionLimits& l, std::mt19937_64& rng,
               int random_times, bool check_jerk) {
  const double T = duration(law);
  const auto start = evaluate(law, 0.0), end = evaluate(law, T);
  ASSERT_EQ(start.s, 0.0);
  ASSERT_EQ(end.s, 1.0);
  ASSERT_EQ(start.sd, 0.0);
  ASSERT_EQ(end.sd, 0.0);
  std::vector<double> times = breakpoints(law);
  std::uniform_real_distribution<double> ut(0.0, T);
  for (int i = 0; i < random_times; ++i) times.push_back(ut(rng));
  for (double t : times) {
    const auto p = evaluate(law, t);
    ASSERT_GE(p.s, -1e-15) << t;
    ASSERT_LE(p.s, 1.0 + 1e-15) << t;
    ASSERT_GE(p.sd, 0.0) << t;
    ASSERT_TRUE(within(d * p.sd, l.velocity)) << "t " << t << " v " << d * p.sd;
    ASSERT_TRUE(within(d * p.sdd, l.acceleration)) << "t " << t << " a " << d * p.sdd;
    if (check_jerk) {
      ASSERT_TRUE(within(d * p.sddd, l.jerk)) << "t " << t << " j " << d * p.sddd;
    }
  }
  const Peaks pk = peaks(law);
  ASSERT_TRUE(within(d * pk.v, l.velocity));
  ASSERT_TRUE(within(d * pk.a, l.acceleration));
  if (check_jerk) {
    ASSERT_TRUE(within(d * pk.j, l.jerk));
  }
}

// ---------------------------------------------------------------- boundaries

TEST(TimeLawFamilies, BoundaryConditionsAndClamping) {
  const MotionLimits l{1.0, 2.0, 10.0};
  for (LawFamily f : kFamilies) {
    const TimeLaw law = fastest_or_die(f, 0.8, l);
    const double T = duration(law);
    const auto a = evaluate(law, 0.0), b = evaluate(law, T);
    EXPECT_EQ(a.s, 0.0);
    EXPECT_EQ(a.sd, 0.0);
    EXPECT_EQ(b.s, 1.0);
    EXPECT_EQ(b.sd, 0.0);
    if (f != LawFamily::trapezoidal) {  // C2 laws start and stop with zero acceleration
      EXPECT_EQ(a.sdd, 0.0);
      EXPECT_NEAR(b.sdd, 0.0, 1e-12);
    }
    const auto before = evaluate(law, -3.0), after = evaluate(law, T + 3.0);
    EXPECT_EQ(before.s, 0.0);
    EXPECT_EQ(before.sd, 0.0);
    EXPECT_EQ(before.sdd, 0.0);
    EXPECT_EQ(after.s, 1.0);
    EXPECT_EQ(after.sd, 0.0);
    EXPECT_EQ(after.sdd, 0.0);
    // Symmetric: s(T - t) = 1 - s(t).
    for (double t = 0.0; t <= T; t += T / 37) {
      EXPECT_NEAR(evaluate(law, T - t).s, 1.0 - evaluate(law, t).s, 1e-14);
    }
  }
}

// ---------------------------------------------------------------- continuity

// Left and right limits at every breakpoint agree to what the next derivative
// allows over 2 eps (plus rounding).
void expect_continuous(const TimeLaw& law, int order_of_continuity) {
  const double T = duration(law);
  const double eps = 1e-9 * T;
  const Peaks pk = peaks(law);
  for (double b : breakpoints(law)) {
    if (b <= 0.0 || b >= T) continue;
    const auto lo = evaluate(law, b - eps), hi = evaluate(law, b + eps);
    EXPECT_NEAR(lo.s, hi.s, 2.000001 * eps * pk.v + 1e-15) << b;
    if (order_of_continuity >= 1) {
      EXPECT_NEAR(lo.sd, hi.sd, 2.000001 * eps * pk.a + 1e-13 * pk.v) << b;
    }
    if (order_of_continuity >= 2) {
      EXPECT_NEAR(lo.sdd, hi.sdd, 2.000001 * eps * pk.j + 1e-12 * pk.a) << b;
    }
  }
}

TEST(TimeLawFamilies, QuinticAndSCurveAreC2TrapezoidIsC1) {
  std::mt19937_64 rng(kSeed);
  for (int i = 0; i < 500; ++i) {
    const double d = random_distance(rng);
    const MotionLimits l = random_limits(rng);
    expect_continuous(fastest_or_die(LawFamily::quintic, d, l), 2);
    expect_continuous(fastest_or_die(LawFamily::s_curve, d, l), 2);
    expect_continuous(fastest_or_die(LawFamily::trapezoidal, d, l), 1);
  }
  // And the trapezoid really is only C1: its acceleration jumps at Ta.
  const auto tr = *TrapezoidalTimeLaw::fastest(1.0, {1.0, 2.0, kInf}).value;
  EXPECT_NEAR(tr.at(tr.accel_time() - 1e-9).sdd - tr.at(tr.accel_time() + 1e-9).sdd,
              tr.peak_acceleration(), 1e-9);
}

TEST(TimeLawFamilies, SCurveDegenerateCasesStayC2) {
  // No constant-acceleration segment (v reached before a), no cruise, neither.
  const SCurveTimeLaw no_const_acc(SCurvePhases{0.3, 0.6, 0.5});
  const SCurveTimeLaw no_cruise(SCurvePhases{0.2, 0.9, 0.0});
  const SCurveTimeLaw pure_jerk(SCurvePhases{0.25, 0.5, 0.0});
  for (const auto& law : {no_const_acc, no_cruise, pure_jerk}) {
    expect_continuous(TimeLaw(law), 2);
    EXPECT_NEAR(law.at(law.duration()).s, 1.0, 0.0);
    EXPECT_NEAR(law.at(0.5 * law.duration()).s, 0.5, 1e-15);
  }
  // The planner picks each case (v j >= a^2 here: a is reached on the way to v).
  const MotionLimits l{2.0, 1.0, 1.0};
  const auto long_move = *SCurveTimeLaw::fastest(10.0, l).value;  // all seven segments
  EXPECT_GT(long_move.phases().cruise_time, 0.0);
  EXPECT_GT(long_move.phases().accel_time, 2 * long_move.phases().jerk_time);
  const auto mid = *SCurveTimeLaw::fastest(4.0, l).value;  // a reached, v not
  EXPECT_EQ(mid.phases().cruise_time, 0.0);
  EXPECT_GT(mid.phases().accel_time, 2 * mid.phases().jerk_time);
  EXPECT_NEAR(mid.peak_acceleration() * 4.0, 1.0, 1e-12);
  EXPECT_LT(mid.peak_velocity() * 4.0, 2.0);
  const auto short_move = *SCurveTimeLaw::fastest(0.1, l).value;  // neither
  EXPECT_EQ(short_move.phases().cruise_time, 0.0);
  EXPECT_DOUBLE_EQ(short_move.phases().accel_time, 2 * short_move.phases().jerk_time);
  const auto low_v = *SCurveTimeLaw::fastest(10.0, {0.5, 1.0, 1.0}).value;  // v*j < a^2
  EXPECT_DOUBLE_EQ(low_v.phases().accel_time, 2 * low_v.phases().jerk_time);
  EXPECT_GT(low_v.phases().cruise_time, 0.0);
}

// ------------------------------------------------------ limits, random goals

TEST(TimeLawFamilies, TrapezoidRespectsLimitsAndIsMinimumTime) {
  std::mt19937_64 rng(kSeed);
  int triangles = 0;
  for (int i = 0; i < kRandomCases; ++i) {
    const double d = random_distance(rng);
    const MotionLimits l = random_limits(rng);
    const auto law = TrapezoidalTimeLaw::fastest(d, l);
    ASSERT_TRUE(law.ok()) << law.message;
    check_law(*law.value, d, l, rng, 20, false);
    // Analytic minimum time of a rest-to-rest move under v and a.
    const double expected = d >= l.velocity * l.velocity / l.acceleration
                                ? d / l.velocity + l.velocity / l.acceleration
                                : 2.0 * std::sqrt(d / l.acceleration);
    ASSERT_NEAR(law.value->duration(), expected, 1e-12 * expected) << i;
    // The limits that bind are reached.
    ASSERT_NEAR(d * law.value->peak_acceleration(), l.acceleration, 1e-9 * l.acceleration);
    if (law.value->triangular()) {
      ++triangles;
    } else {
      ASSERT_NEAR(d * law.value->peak_velocity(), l.velocity, 1e-9 * l.velocity);
    }
  }
  EXPECT_GT(triangles, kRandomCases / 10);
  EXPECT_LT(triangles, kRandomCases * 9 / 10);
}

// Duration of the symmetric S-curve that peaks at velocity vp (<= v) over d,
// or +inf when its acceleration and deceleration alone exceed d.
double s_curve_time_at_peak(double d, const MotionLimits& l, double vp) {
  const double ta = vp * l.jerk >= l.acceleration * l.acceleration
                        ? l.acceleration / l.jerk + vp / l.acceleration
                        : 2.0 * std::sqrt(vp / l.jerk);
  if (vp * ta > d) return kInf;
  return ta + d / vp;
}

TEST(TimeLawFamilies, SCurveRespectsLimitsAndIsMinimumTime) {
  std::mt19937_64 rng(kSeed + 1);
  int cruise = 0, acc_limited = 0, pure_jerk = 0;
  for (int i = 0; i < kRandomCases; ++i) {
    const double d = random_distance(rng);
    const MotionLimits l = random_limits(rng);
    const auto law = SCurveTimeLaw::fastest(d, l);
    ASSERT_TRUE(law.ok()) << law.message;
    const SCurveTimeLaw& s = *law.value;
    check_law(s, d, l, rng, 20, true);
    // Time-optimal: the jerk is always at its limit, and the velocity is at
    // its limit, or else the acceleration is, or else the pure-jerk profile
    // (no constant segment at all) already covers the whole distance.
    ASSERT_NEAR(d * s.peak_jerk(), l.jerk, 1e-9 * l.jerk);
    const bool v_reached = std::abs(d * s.peak_velocity() - l.velocity) <= 1e-9 * l.velocity;
    const bool a_reached =
        std::abs(d * s.peak_acceleration() - l.acceleration) <= 1e-9 * l.acceleration;
    const bool jerk_only =
        s.phases().cruise_time == 0.0 &&
        std::abs(s.phases().accel_time - 2 * s.phases().jerk_time) <= 1e-12 * s.phases().accel_time;
    ASSERT_TRUE(v_reached || (s.phases().cruise_time == 0.0 && (a_reached || jerk_only))) << i;
    cruise += v_reached;
    acc_limited += !v_reached && a_reached;
    pure_jerk += !v_reached && !a_reached;
    // No symmetric S-curve with a lower peak velocity is faster, and the jerk
    // limit never makes the move faster than the trapezoid.
    const double peak = d * s.peak_velocity();
    for (int k = 0; k < 3; ++k) {
      const double vp = peak * std::uniform_real_distribution<double>(0.01, 1.0)(rng);
      ASSERT_GE(s_curve_time_at_peak(d, l, vp), s.duration() * (1 - 1e-12)) << i;
    }
    ASSERT_GE(s.duration(), TrapezoidalTimeLaw::fastest(d, l).value->duration() * (1 - 1e-12));
  }
  // Every regime was exercised.
  EXPECT_GT(cruise, 500);
  EXPECT_GT(acc_limited, 500);
  EXPECT_GT(pure_jerk, 500);
}

TEST(TimeLawFamilies, QuinticRespectsLimitsAndReachesOne) {
  std::mt19937_64 rng(kSeed + 2);
  for (int i = 0; i < kRandomCases; ++i) {
    const double d = random_distance(rng);
    const MotionLimits l = random_limits(rng);
    const auto law = QuinticTimeLaw::fastest(d, l);
    ASSERT_TRUE(law.ok()) << law.message;
    check_law(*law.value, d, l, rng, 20, true);
    const auto& q = *law.value;
    const bool reached =
        std::abs(d * q.peak_velocity() - l.velocity) <= 1e-9 * l.velocity ||
        std::abs(d * q.peak_acceleration() - l.acceleration) <= 1e-9 * l.acceleration ||
        std::abs(d * q.peak_jerk() - l.jerk) <= 1e-9 * l.jerk;
    ASSERT_TRUE(reached) << i;
  }
}

// ------------------------------------------------------- finite differences

TEST(TimeLawFamilies, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(kSeed + 3);
  for (int i = 0; i < 300; ++i) {
    const double d = random_distance(rng);
    const MotionLimits l = random_limits(rng);
    for (LawFamily f : kFamilies) {
      const TimeLaw law = fastest_or_die(f, d, l);
      const double T = duration(law);
      const double h = 1e-6 * T;
      const Peaks pk = peaks(law);
      const auto b = breakpoints(law);
      std::uniform_real_distribution<double> ut(0.0, T);
      for (int k = 0; k < 10; ++k) {
        const double t = ut(rng);
        // Stay away from the breakpoints: a central difference across a jump
        // measures the jump.
        if (std::any_of(b.begin(), b.end(), [&](double x) { return std::abs(x - t) < 2 * h; })) {
          continue;
        }
        const auto p = evaluate(law, t), lo = evaluate(law, t - h), hi = evaluate(law, t + h);
        EXPECT_NEAR(p.sd, (hi.s - lo.s) / (2 * h), 1e-6 * pk.v) << t;
        EXPECT_NEAR(p.sdd, (hi.sd - lo.sd) / (2 * h), 1e-6 * pk.a) << t;
        if (f != LawFamily::trapezoidal) {
          EXPECT_NEAR(p.sddd, (hi.sdd - lo.sdd) / (2 * h), 1e-5 * pk.j) << t;
        }
      }
    }
  }
}

// --------------------------------------------------------------- stretching

TEST(TimeLawFamilies, WithDurationStretchesAndStaysFeasible) {
  std::mt19937_64 rng(kSeed + 4);
  for (int i = 0; i < 2000; ++i) {
    const double d = random_distance(rng);
    const MotionLimits l = random_limits(rng);
    const double k = log_uniform(rng, 1.0, 20.0);
    for (LawFamily f : kFamilies) {
      const double T = duration(fastest_or_die(f, d, l));
      const auto law = plan_with_duration(f, d, l, k * T);
      ASSERT_TRUE(law.ok()) << law.message;
      ASSERT_EQ(family(*law.value), f);
      ASSERT_NEAR(duration(*law.value), k * T, 1e-12 * k * T);
      check_law(*law.value, d, l, rng, 5, f != LawFamily::trapezoidal);
      // The same shape, slowed: peaks divided by k, k^2, k^3.
      const Peaks fast = peaks(fastest_or_die(f, d, l)), slow = peaks(*law.value);
      ASSERT_NEAR(slow.v, fast.v / k, 1e-12 * fast.v);
      ASSERT_NEAR(slow.a, fast.a / (k * k), 1e-12 * fast.a);
      // Shorter than the minimum time is refused, not clamped.
      const auto too_short = plan_with_duration(f, d, l, T * (1 - 1e-6));
      ASSERT_EQ(too_short.status, PlanStatus::infeasible_duration);
      ASSERT_FALSE(too_short.value.has_value());
      ASSERT_FALSE(too_short.message.empty());
    }
  }
}

TEST(TimeLawFamilies, ZeroDistance) {
  const MotionLimits l{1.0, 1.0, 1.0};
  for (LawFamily f : kFamilies) {
    const auto fast = plan_fastest(f, 0.0, l);
    ASSERT_TRUE(fast.ok());
    EXPECT_EQ(duration(*fast.value), 0.0);
    EXPECT_EQ(evaluate(*fast.value, 0.0).s, 1.0);
    EXPECT_EQ(evaluate(*fast.value, 1.0).sd, 0.0);
    const auto slow = plan_with_duration(f, 0.0, l, 2.0);
    ASSERT_TRUE(slow.ok());
    EXPECT_EQ(duration(*slow.value), 2.0);
    EXPECT_EQ(evaluate(*slow.value, 2.0).s, 1.0);
    EXPECT_NEAR(evaluate(*slow.value, 1.0).s, 0.5, 1e-15);
  }
}

// ----------------------------------------------------------------- bad input

TEST(TimeLawFamilies, BadRequestsReturnAStatus) {
  const MotionLimits ok{1.0, 1.0, 1.0};
  for (LawFamily f : kFamilies) {
    EXPECT_EQ(plan_fastest(f, -1.0, ok).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_fastest(f, NAN, ok).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_fastest(f, kInf, ok).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_fastest(f, 1.0, {0.0, 1.0, 1.0}).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_fastest(f, 1.0, {1.0, -1.0, 1.0}).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_fastest(f, 1.0, {1.0, 1.0, NAN}).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_with_duration(f, 1.0, ok, -1.0).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_with_duration(f, 1.0, ok, NAN).status, PlanStatus::invalid_input);
    EXPECT_EQ(plan_with_duration(f, 1.0, ok, 0.0).status, PlanStatus::infeasible_duration);
    const auto r = plan_fastest(f, -1.0, ok);
    EXPECT_FALSE(r.message.empty());
    EXPECT_STREQ(to_string(r.status), "invalid_input");
  }
  // Which limits each family needs finite.
  EXPECT_EQ(plan_fastest(LawFamily::quintic, 1.0, {}).status, PlanStatus::invalid_input);
  EXPECT_TRUE(plan_fastest(LawFamily::quintic, 1.0, {kInf, kInf, 2.0}).ok());
  EXPECT_EQ(plan_fastest(LawFamily::trapezoidal, 1.0, {1.0, kInf, 1.0}).status,
            PlanStatus::invalid_input);
  EXPECT_TRUE(plan_fastest(LawFamily::trapezoidal, 1.0, {kInf, 1.0, kInf}).ok());
  EXPECT_EQ(plan_fastest(LawFamily::s_curve, 1.0, {1.0, 1.0, kInf}).status,
            PlanStatus::invalid_input);
  EXPECT_TRUE(plan_fastest(LawFamily::s_curve, 1.0, {kInf, kInf, 1.0}).ok());
  EXPECT_TRUE(plan_fastest(LawFamily::s_curve, 1.0, {kInf, 0.5, 1.0}).ok());
}

TEST(TimeLawFamilies, ConstructorsRejectInvalidShapes) {
  EXPECT_THROW(TrapezoidalTimeLaw(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(TrapezoidalTimeLaw(1.0, 0.6), std::invalid_argument);
  EXPECT_THROW(TrapezoidalTimeLaw(NAN, 0.1), std::invalid_argument);
  EXPECT_NO_THROW(TrapezoidalTimeLaw(1.0, 0.5));
  EXPECT_THROW(SCurveTimeLaw(SCurvePhases{0.0, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(SCurveTimeLaw(SCurvePhases{0.3, 0.5, 0.0}), std::invalid_argument);
  EXPECT_THROW(SCurveTimeLaw(SCurvePhases{0.1, 0.5, -1.0}), std::invalid_argument);
  EXPECT_NO_THROW(SCurveTimeLaw(SCurvePhases{0.25, 0.5, 0.0}));
  // A fixed-duration trapezoid from its shape alone.
  const TrapezoidalTimeLaw law(4.0, 1.0);
  EXPECT_DOUBLE_EQ(law.peak_velocity(), 1.0 / 3.0);
  EXPECT_EQ(law.at(4.0).s, 1.0);
  EXPECT_NEAR(law.at(2.0).s, 0.5, 1e-15);
}

}  // namespace
}  // namespace armstack::trajectory
