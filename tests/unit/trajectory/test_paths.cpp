// Multi-axis synchronisation, LIN / PTP / blended via-point paths, sampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "armstack/trajectory/path.hpp"
#include "armstack/trajectory/synchronize.hpp"
#include "trajectory_test_support.hpp"

namespace armstack::trajectory {
namespace {

using testing::kSeed;
using testing::log_uniform;
using testing::random_limits;
using testing::within;

constexpr LawFamily kFamilies[] = {LawFamily::quintic, LawFamily::trapezoidal, LawFamily::s_curve};

Eigen::VectorXd random_point(std::mt19937_64& rng, Eigen::Index n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd p(n);
  for (Eigen::Index i = 0; i < n; ++i) p[i] = u(rng);
  return p;
}

double distance_to_segment(const Eigen::VectorXd& q, const Eigen::VectorXd& a,
                           const Eigen::VectorXd& b) {
  const Eigen::VectorXd ab = b - a;
  const double s = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (q - (a + s * ab)).norm();
}

double distance_to_polyline(const Eigen::VectorXd& q, const std::vector<Eigen::VectorXd>& pts) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    best = std::min(best, distance_to_segment(q, pts[i], pts[i + 1]));
  }
  return best;
}

// --------------------------------------------------------------- synchronise

TEST(Synchronize, AllAxesShareTheSlowestMinimumTimeAndKeepTheirLimits) {
  std::mt19937_64 rng(kSeed + 10);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Index n = 1 + static_cast<Eigen::Index>(rng() % 7);
    Eigen::VectorXd d = random_point(rng, n, 3.0);
    if (i % 5 == 0) d[0] = 0.0;  // an axis that does not move
    std::vector<MotionLimits> limits;
    for (Eigen::Index k = 0; k < n; ++k) limits.push_back(random_limits(rng));
    for (LawFamily f : kFamilies) {
      const SyncResult sync = synchronize(f, d, limits);
      ASSERT_TRUE(sync.ok()) << sync.message;
      ASSERT_EQ(static_cast<Eigen::Index>(sync.laws.size()), n);
      double slowest = 0;
      for (Eigen::Index k = 0; k < n; ++k) {
        slowest = std::max(slowest, duration(*plan_fastest(f, std::abs(d[k]), limits[k]).value));
      }
      ASSERT_DOUBLE_EQ(sync.duration, slowest);
      for (Eigen::Index k = 0; k < n; ++k) {
        const TimeLaw& law = sync.laws[static_cast<size_t>(k)];
        ASSERT_EQ(family(law), f);
        ASSERT_NEAR(duration(law), sync.duration, 1e-12 * sync.duration);
        for (int m = 0; m <= 20; ++m) {
          const auto p = evaluate(law, sync.duration * m / 20.0);
          ASSERT_TRUE(within(std::abs(d[k]) * p.sd, limits[k].velocity));
          ASSERT_TRUE(within(std::abs(d[k]) * p.sdd, limits[k].acceleration));
          if (f != LawFamily::trapezoidal) {
            ASSERT_TRUE(within(std::abs(d[k]) * p.sddd, limits[k].jerk));
          }
        }
      }
    }
  }
}

TEST(Synchronize, HonoursALongerRequestedDurationAndRejectsBadInput) {
  const Eigen::Vector2d d(1.0, -0.5);
  const std::vector<MotionLimits> limits(2, MotionLimits{1.0, 1.0, 1.0});
  const SyncResult slow = synchronize(LawFamily::s_curve, d, limits, 30.0);
  ASSERT_TRUE(slow.ok());
  EXPECT_EQ(slow.duration, 30.0);
  EXPECT_EQ(synchronize(LawFamily::s_curve, d, {MotionLimits{}}).status, PlanStatus::invalid_input);
  EXPECT_EQ(synchronize(LawFamily::s_curve, d, limits, -1.0).status, PlanStatus::invalid_input);
  const SyncResult bad = synchronize(LawFamily::s_curve, d, {limits[0], MotionLimits{1, 1, 0}});
  EXPECT_EQ(bad.status, PlanStatus::invalid_input);
  EXPECT_NE(bad.message.find("axis 1"), std::string::npos) << bad.message;
  // Nothing moves: zero duration.
  const SyncResult still = synchronize(LawFamily::trapezoidal, Eigen::Vector2d::Zero(), limits);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still.duration, 0.0);
}

// ----------------------------------------------------------------------- LIN

TEST(LinPath, StaysOnTheLine) {
  std::mt19937_64 rng(kSeed + 11);
  const Eigen::Vector3d p0(0.1, -0.3, 0.25), p1(0.45, 0.2, -0.1);
  const auto path = LinPath::plan(p0, p1, LawFamily::s_curve, {0.5, 2.0, 20.0});
  ASSERT_TRUE(path.ok()) << path.message;
  const double T = path.value->duration();
  const Eigen::Vector3d u = (p1 - p0).normalized();
  std::uniform_real_distribution<double> ut(-0.1 * T, 1.1 * T);
  PathState st;
  for (int i = 0; i < 100000; ++i) {
    const double t = ut(rng);
    path.value->evaluate(t, st);
    const Eigen::Vector3d r = st.position - p0;
    ASSERT_LE((r - r.dot(u) * u).norm(), 1e-9) << t;  // on the line
    ASSERT_GE(r.dot(u), -1e-12);                      // between the end points
    ASSERT_LE(r.dot(u), (p1 - p0).norm() + 1e-12);
    ASSERT_LE((st.velocity - st.velocity.dot(u) * u).norm(), 1e-12);
    ASSERT_TRUE(within(st.velocity.norm(), 0.5));
    ASSERT_TRUE(within(st.acceleration.norm(), 2.0));
    ASSERT_TRUE(within(st.jerk.norm(), 20.0));
  }
  path.value->evaluate(T, st);
  EXPECT_EQ(st.position, Eigen::VectorXd(p1));
  EXPECT_EQ(st.velocity.norm(), 0.0);
}

TEST(LinPath, AnyDimensionAnyFamilyAndBadInput) {
  for (LawFamily f : kFamilies) {
    const Eigen::VectorXd a = Eigen::VectorXd::Zero(5), b = Eigen::VectorXd::Ones(5);
    const auto path = LinPath::plan(a, b, f, {1.0, 1.0, 1.0}, 20.0);
    ASSERT_TRUE(path.ok()) << path.message;
    EXPECT_NEAR(path.value->duration(), 20.0, 1e-12);
    EXPECT_EQ(path.value->dimension(), 5);
  }
  EXPECT_EQ(
      LinPath::plan(Eigen::Vector2d::Zero(), Eigen::Vector3d::Zero(), LawFamily::quintic, {1, 1, 1})
          .status,
      PlanStatus::invalid_input);
  EXPECT_EQ(
      LinPath::plan(Eigen::Vector2d(NAN, 0), Eigen::Vector2d::Zero(), LawFamily::quintic, {1, 1, 1})
          .status,
      PlanStatus::invalid_input);
  EXPECT_THROW(LinPath(Eigen::VectorXd(), Eigen::VectorXd(), QuinticTimeLaw(1.0)),
               std::invalid_argument);
  // Start == goal: a zero-length move, already there.
  const auto still =
      LinPath::plan(Eigen::Vector2d(1, 2), Eigen::Vector2d(1, 2), LawFamily::s_curve, {1, 1, 1});
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still.value->duration(), 0.0);
  const Samples s = sample(*still.value, 0.01);
  EXPECT_EQ(s.times.size(), 1u);
  EXPECT_NO_THROW((void)to_sampled_trajectory(s));
}

// ----------------------------------------------------------------------- PTP

TEST(PtpPath, AxesStartAndEndTogether) {
  std::mt19937_64 rng(kSeed + 12);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Index n = 6;
    const Eigen::VectorXd q0 = random_point(rng, n, 3.0), q1 = random_point(rng, n, 3.0);
    std::vector<MotionLimits> limits;
    for (Eigen::Index k = 0; k < n; ++k) limits.push_back(random_limits(rng));
    for (LawFamily f : kFamilies) {
      const auto path = PtpPath::plan(q0, q1, f, limits);
      ASSERT_TRUE(path.ok()) << path.message;
      const double T = path.value->duration();
      PathState st;
      path.value->evaluate(0.0, st);
      ASSERT_EQ(st.position, q0);
      ASSERT_EQ(st.velocity.norm(), 0.0);
      path.value->evaluate(T, st);
      ASSERT_EQ(st.position, q1);
      ASSERT_EQ(st.velocity.norm(), 0.0);
      // Every axis is moving on the whole open interval (0, T): none arrives early.
      for (const double frac : {1e-3, 0.25, 0.5, 0.75, 1 - 1e-3}) {
        path.value->evaluate(frac * T, st);
        for (Eigen::Index k = 0; k < n; ++k) {
          const double progress = (st.position[k] - q0[k]) / (q1[k] - q0[k]);
          ASSERT_GT(progress, 0.0) << k;
          ASSERT_LT(progress, 1.0) << k;
          ASSERT_GT(st.velocity[k] * (q1[k] - q0[k]), 0.0) << k;
          ASSERT_TRUE(within(st.velocity[k], limits[static_cast<size_t>(k)].velocity));
          ASSERT_TRUE(within(st.acceleration[k], limits[static_cast<size_t>(k)].acceleration));
        }
      }
    }
  }
}

TEST(PtpPath, RejectsMismatchedInput) {
  const std::vector<MotionLimits> two(2, MotionLimits{1, 1, 1});
  EXPECT_EQ(PtpPath::plan(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), LawFamily::s_curve, two)
                .status,
            PlanStatus::invalid_input);
  EXPECT_THROW(PtpPath(Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones(),
                       {QuinticTimeLaw(1.0), QuinticTimeLaw(2.0)}),
               std::invalid_argument);
  EXPECT_THROW(PtpPath(Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones(), {QuinticTimeLaw(1.0)}),
               std::invalid_argument);
}

// ------------------------------------------------------------------- blended

// max over blends of |dv| / tau^m. With the bounds of the quintic step's
// derivatives (|sigma'''| <= 60, |sigma''''| <= 360, |sigma'''''| = 720) this
// bounds the derivatives of the path above jerk.
double blend_rate(const BlendedPath& path, double m) {
  const auto& pts = path.points();
  const auto& c = path.segment_speeds();
  const size_t n = c.size();
  double worst = 0.0;
  for (size_t k = 0; k <= n; ++k) {
    const double tau = path.blend_durations()[k];
    if (!(tau > 0.0)) continue;
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(pts.front().size());
    if (k < n) dv += c[k] * (pts[k + 1] - pts[k]).normalized();
    if (k > 0) dv -= c[k - 1] * (pts[k] - pts[k - 1]).normalized();
    worst = std::max(worst, dv.norm() / std::pow(tau, m));
  }
  return worst;
}

struct BlendCase {
  std::vector<Eigen::VectorXd> points;
  double radius;
  MotionLimits limits;
};

BlendCase random_blend_case(std::mt19937_64& rng) {
  BlendCase c;
  const size_t n = 2 + rng() % 6;
  for (size_t i = 0; i < n; ++i) c.points.push_back(random_point(rng, 3, 0.5));
  c.radius = log_uniform(rng, 1e-3, 0.3);
  c.limits = {log_uniform(rng, 0.05, 2.0), log_uniform(rng, 0.1, 10.0),
              log_uniform(rng, 1.0, 200.0)};
  return c;
}

TEST(BlendedPath, StaysInTheCorridorPassesTheViasAndKeepsLimits) {
  std::mt19937_64 rng(kSeed + 13);
  for (int i = 0; i < 200; ++i) {
    const BlendCase c = random_blend_case(rng);
    const auto plan = BlendedPath::plan(c.points, c.radius, c.limits);
    ASSERT_TRUE(plan.ok()) << plan.message;
    const BlendedPath& path = *plan.value;
    const double T = path.duration();
    PathState st;
    path.evaluate(0.0, st);
    ASSERT_EQ(st.position, c.points.front());
    path.evaluate(T, st);
    ASSERT_EQ(st.position, c.points.back());
    ASSERT_EQ(st.velocity.norm(), 0.0);
    const int m = 4000;
    std::vector<double> closest(c.points.size(), std::numeric_limits<double>::infinity());
    for (int k = 0; k <= m; ++k) {
      path.evaluate(T * k / m, st);
      ASSERT_LE(distance_to_polyline(st.position, c.points), c.radius * (1 + 1e-9) + 1e-12);
      ASSERT_TRUE(within(st.velocity.norm(), c.limits.velocity));
      ASSERT_TRUE(within(st.acceleration.norm(), c.limits.acceleration));
      ASSERT_TRUE(within(st.jerk.norm(), c.limits.jerk));
      for (size_t v = 0; v < c.points.size(); ++v) {
        closest[v] = std::min(closest[v], (st.position - c.points[v]).norm());
      }
    }
    // At the end of blend k the path is at most the radius past via point k.
    for (size_t k = 1; k + 1 < c.points.size(); ++k) {
      path.evaluate(path.blend_start_times()[k] + path.blend_durations()[k], st);
      ASSERT_LE((st.position - c.points[k]).norm(), c.radius * (1 + 1e-9)) << k;
      ASSERT_LE(closest[k], c.radius * (1 + 1e-9)) << k;
    }
    // Total time: each segment at its speed, plus half of each rest blend.
    double expected = 0.5 * (path.blend_durations().front() + path.blend_durations().back());
    for (size_t s = 0; s + 1 < c.points.size(); ++s) {
      expected += (c.points[s + 1] - c.points[s]).norm() / path.segment_speeds()[s];
    }
    ASSERT_NEAR(T, expected, 1e-9 * T);
  }
}

TEST(BlendedPath, ContinuousInPositionVelocityAccelerationAndJerk) {
  std::mt19937_64 rng(kSeed + 14);
  for (int i = 0; i < 200; ++i) {
    const BlendCase c = random_blend_case(rng);
    const BlendedPath path = *BlendedPath::plan(c.points, c.radius, c.limits).value;
    std::vector<double> bounds;
    for (size_t k = 0; k < path.blend_durations().size(); ++k) {
      bounds.push_back(path.blend_start_times()[k]);
      bounds.push_back(path.blend_start_times()[k] + path.blend_durations()[k]);
    }
    const double eps = 1e-9 * path.duration();
    const MotionLimits& l = c.limits;
    const double snap = 60.0 * blend_rate(path, 3);
    PathState lo, hi;
    for (double b : bounds) {
      if (b <= eps || b >= path.duration() - eps) continue;
      path.evaluate(b - eps, lo);
      path.evaluate(b + eps, hi);
      ASSERT_LE((lo.position - hi.position).norm(), 2.000001 * eps * l.velocity + 1e-14);
      ASSERT_LE((lo.velocity - hi.velocity).norm(), 2.000001 * eps * l.acceleration + 1e-12);
      ASSERT_LE((lo.acceleration - hi.acceleration).norm(), 2.000001 * eps * l.jerk + 1e-10);
      // Jerk: the quintic step has zero second derivative at both ends; near a
      // boundary it changes at most by the snap 60 |dv| / tau^3 over eps.
      ASSERT_LE((lo.jerk - hi.jerk).norm(), 2.000001 * eps * snap + 1e-9 * l.jerk);
    }
  }
}

TEST(BlendedPath, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(kSeed + 15);
  for (int i = 0; i < 50; ++i) {
    const BlendCase c = random_blend_case(rng);
    const BlendedPath path = *BlendedPath::plan(c.points, c.radius, c.limits).value;
    const double T = path.duration(), h = 1e-6 * T;
    // Central-difference truncation error h^2 / 6 * |third derivative| (from
    // the step's bounds |sigma''| <= 10/sqrt(3), |sigma'''| <= 60,
    // |sigma''''| <= 360), plus rounding.
    const double tol_v = h * h / 6 * 5.8 * blend_rate(path, 2) + 1e-9 * c.limits.velocity;
    const double tol_a = h * h / 6 * 60 * blend_rate(path, 3) + 1e-9 * c.limits.acceleration;
    const double tol_j = h * h / 6 * 360 * blend_rate(path, 4) + 1e-7 * c.limits.jerk;
    std::vector<double> bounds;  // the snap jumps there: keep differences off them
    for (size_t k = 0; k < path.blend_durations().size(); ++k) {
      bounds.push_back(path.blend_start_times()[k]);
      bounds.push_back(path.blend_start_times()[k] + path.blend_durations()[k]);
    }
    PathState st, lo, hi;
    for (int k = 1; k < 200; ++k) {
      const double t = T * k / 200.0;
      if (std::any_of(bounds.begin(), bounds.end(),
                      [&](double b) { return std::abs(b - t) < 2 * h; })) {
        continue;
      }
      path.evaluate(t, st);
      path.evaluate(t - h, lo);
      path.evaluate(t + h, hi);
      EXPECT_LE((st.velocity - (hi.position - lo.position) / (2 * h)).norm(), tol_v);
      EXPECT_LE((st.acceleration - (hi.velocity - lo.velocity) / (2 * h)).norm(), tol_a);
      EXPECT_LE((st.jerk - (hi.acceleration - lo.acceleration) / (2 * h)).norm(), tol_j);
    }
  }
}

TEST(BlendedPath, SpecialCorners) {
  const MotionLimits l{1.0, 2.0, 20.0};
  // Collinear via point: no speed change, no blend, full speed throughout.
  const auto straight = BlendedPath::plan(
      {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(3, 0)}, 0.1, l);
  ASSERT_TRUE(straight.ok());
  EXPECT_EQ(straight.value->blend_durations()[1], 0.0);
  EXPECT_EQ(straight.value->segment_speeds()[0], 1.0);
  // A full reversal stays on the line.
  const std::vector<Eigen::VectorXd> back{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0),
                                          Eigen::Vector2d(0.5, 0)};
  const auto rev = BlendedPath::plan(back, 0.05, l);
  ASSERT_TRUE(rev.ok());
  const Samples s = sample(*rev.value, 1e-3);
  EXPECT_LE(s.positions.col(1).cwiseAbs().maxCoeff(), 1e-15);
  // A tighter radius slows the corner down.
  const std::vector<Eigen::VectorXd> corner{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0),
                                            Eigen::Vector2d(1, 1)};
  const auto wide = BlendedPath::plan(corner, 0.2, l), tight = BlendedPath::plan(corner, 0.01, l);
  EXPECT_GT(tight.value->duration(), wide.value->duration());
  // Bad input.
  EXPECT_EQ(BlendedPath::plan({Eigen::Vector2d(0, 0)}, 0.1, l).status, PlanStatus::invalid_input);
  EXPECT_EQ(BlendedPath::plan(corner, 0.0, l).status, PlanStatus::invalid_input);
  EXPECT_EQ(BlendedPath::plan({corner[0], corner[0], corner[1]}, 0.1, l).status,
            PlanStatus::invalid_input);
  EXPECT_EQ(
      BlendedPath::plan(corner, 0.1, {1.0, 1.0, std::numeric_limits<double>::infinity()}).status,
      PlanStatus::invalid_input);
  EXPECT_EQ(BlendedPath::plan({corner[0], Eigen::Vector3d::Ones()}, 0.1, l).status,
            PlanStatus::invalid_input);
}

// ------------------------------------------------------------------ sampling

TEST(Sample, FeedsSampledTrajectory) {
  const auto path =
      PtpPath::plan(Eigen::Vector3d(0, 0.5, -1), Eigen::Vector3d(1, -0.2, 0.3), LawFamily::s_curve,
                    std::vector<MotionLimits>(3, MotionLimits{1.0, 3.0, 30.0}));
  ASSERT_TRUE(path.ok());
  const double dt = 0.004;
  const Samples s = sample(*path.value, dt);
  ASSERT_EQ(s.times.front(), 0.0);
  ASSERT_EQ(s.times.back(), path.value->duration());
  for (size_t i = 1; i < s.times.size(); ++i) {
    ASSERT_GT(s.times[i] - s.times[i - 1], 1e-9 * dt);
    ASSERT_LE(s.times[i] - s.times[i - 1], dt * (1 + 1e-12));
  }
  ASSERT_EQ(s.positions.rows(), static_cast<Eigen::Index>(s.times.size()));
  ASSERT_EQ(s.positions.cols(), 3);
  const SampledTrajectory traj = to_sampled_trajectory(s);
  EXPECT_EQ(traj.duration(), path.value->duration());
  // Between samples the Hermite interpolation follows the path closely (not
  // exactly: the S-curve's jerk jumps inside some sample intervals).
  JointSample out;
  PathState st;
  for (double t = 0.0; t < path.value->duration(); t += 0.0013) {
    traj.evaluate(t, out);
    path.value->evaluate(t, st);
    EXPECT_LE((out.position - st.position).norm(), 1e-8);
    EXPECT_LE((out.velocity - st.velocity).norm(), 1e-5);
  }
  EXPECT_THROW((void)sample(*path.value, 0.0), std::invalid_argument);
  EXPECT_THROW((void)sample(*path.value, NAN), std::invalid_argument);
}

}  // namespace
}  // namespace armstack::trajectory
