#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "armstack/planning/motion_planner.hpp"

namespace armstack::planning {
namespace {

config::RobotConfig robot(const std::string& name) {
  return config::load_robot(std::filesystem::path(ARMSTACK_SOURCE_DIR) / "deploy" / "robots" /
                            (name + ".pbtxt"));
}

// Independent limit check from the config (not MotionPlanner::check).
void expect_within_limits(const config::RobotConfig& r, const PlannedMotion& m) {
  const auto& p = r.proto.planner();
  for (Eigen::Index i = 0; i < m.q.rows(); ++i) {
    for (int j = 0; j < r.proto.joints_size(); ++j) {
      const auto& l = r.proto.joints(j).limits();
      ASSERT_GE(m.q(i, j), l.min_rad() - 1e-9);
      ASSERT_LE(m.q(i, j), l.max_rad() + 1e-9);
      ASSERT_LE(std::abs(m.qd(i, j)), l.max_velocity() * (1 + 1e-6))
          << "joint " << j << " t " << m.times[i];
      ASSERT_LE(std::abs(m.qdd(i, j)), l.max_acceleration() * (1 + 1e-6)) << "joint " << j;
    }
    ASSERT_LE(m.v.row(i).norm(), p.max_speed_m_s() * (1 + 1e-6));
    ASSERT_LE(m.a.row(i).norm(), p.max_acceleration_m_s2() * (1 + 1e-6));
  }
}

class Arm3RPlanning : public ::testing::Test {
 protected:
  config::RobotConfig robot_ = robot("arm3r");
  MotionPlanner planner_{robot_};
  Eigen::VectorXd home_ = config::initial_positions(robot_);
};

TEST_F(Arm3RPlanning, LinFromRestStaysOnTheLineAndEndsExactly) {
  MotionRequest r;
  r.start = StartState::at_rest(home_);
  r.target = {0.35, 0.25, 0.55};
  r.duration = 2.0;
  const auto m = planner_.plan(r);
  ASSERT_TRUE(m) << m.error().message;
  const Eigen::Vector3d a = m->p.row(0).transpose(), b = r.target;
  const Eigen::Vector3d u = (b - a).normalized();
  for (Eigen::Index i = 0; i < m->p.rows(); ++i) {
    const Eigen::Vector3d p = m->p.row(i).transpose();
    const Eigen::Vector3d off = (p - a) - u * u.dot(p - a);
    EXPECT_LT(off.norm(), 1e-9);
    // The joint samples put the arm on that point (FK independent of the plan).
    const auto fk = planner_.kinematics().forward(m->q.row(i).transpose());
    EXPECT_LT((*fk - p).norm(), 1e-9);
  }
  EXPECT_EQ(m->p.row(m->p.rows() - 1).transpose(), b);
  EXPECT_DOUBLE_EQ(m->duration, 2.0);
  EXPECT_NEAR(m->qd.row(m->qd.rows() - 1).norm(), 0.0, 1e-12);
}

TEST_F(Arm3RPlanning, NoLimitExceededOverSeededRandomGoals) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> yaw(-2.5, 2.5), radius(0.2, 0.6), height(0.2, 0.8),
      duration(0.0, 2.0);
  int planned = 0;
  for (int k = 0; k < 200; ++k) {
    for (const Law law : {Law::quintic, Law::trapezoidal, Law::scurve}) {
      for (const Motion motion : {Motion::lin, Motion::ptp}) {
        MotionRequest r;
        r.start = StartState::at_rest(home_);
        const double a = yaw(rng), rad = radius(rng);
        r.target = {rad * std::cos(a), rad * std::sin(a), height(rng)};
        r.law = law;
        r.motion = motion;
        r.duration = duration(rng) < 0.5 ? 0.0 : duration(rng);
        const auto m = planner_.plan(r);
        if (!m) {
          // Only workspace or position-limit reasons may refuse a goal.
          EXPECT_NE(m.error().code, kinematics::ErrorCode::invalid_input) << m.error().message;
          continue;
        }
        ++planned;
        expect_within_limits(robot_, *m);
        EXPECT_LT((m->p.row(m->p.rows() - 1).transpose() - r.target).norm(), 1e-9);
      }
    }
  }
  EXPECT_GT(planned, 600);
}

TEST_F(Arm3RPlanning, TooShortDurationIsStretchedOrRejectedNamingTheLimit) {
  MotionRequest r;
  r.start = StartState::at_rest(home_);
  r.target = {-0.3, 0.35, 0.5};
  r.duration = 0.2;
  const auto stretched = planner_.plan(r);
  ASSERT_TRUE(stretched) << stretched.error().message;
  EXPECT_GT(stretched->duration, 0.2);
  EXPECT_NE(stretched->summary.find("stretched from 0.200 s"), std::string::npos)
      << stretched->summary;
  r.on_limit = OnLimit::reject;
  const auto rejected = planner_.plan(r);
  ASSERT_FALSE(rejected);
  EXPECT_EQ(rejected.error().code, kinematics::ErrorCode::out_of_limits);
  EXPECT_NE(rejected.error().message.find("0.200 s"), std::string::npos)
      << rejected.error().message;
}

TEST_F(Arm3RPlanning, FastestMoveTouchesALimit) {
  MotionRequest r;
  r.start = StartState::at_rest(home_);
  r.target = {0.2, 0.4, 0.6};
  r.law = Law::trapezoidal;
  const auto m = planner_.plan(r);
  ASSERT_TRUE(m) << m.error().message;
  expect_within_limits(robot_, *m);
  MotionRequest faster = r;
  faster.duration = m->duration * 0.97;
  faster.on_limit = OnLimit::reject;
  EXPECT_FALSE(planner_.plan(faster)) << "a 3% faster move should break a limit";
}

TEST_F(Arm3RPlanning, UnreachableAndOutOfWorkspacePathsAreRefusedBeforeMotion) {
  MotionRequest r;
  r.start = StartState::at_rest(home_);
  r.target = {2.0, 0.0, 0.4};
  auto m = planner_.plan(r);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, kinematics::ErrorCode::unreachable);
  EXPECT_NE(m.error().message.find("goal (2.0000"), std::string::npos) << m.error().message;
  // Both ends reachable, but the straight line passes through the hole
  // around the shoulder (closer than |d2 - d3| = 0.05 m).
  model::CartesianState a;
  a.position = {0.001, 0.6, 0.4};
  const auto q_a = planner_.kinematics().inverse(a, home_);
  ASSERT_TRUE(q_a) << q_a.error().message;
  r.start = StartState::at_rest(q_a->position);
  r.target = {0.001, -0.6, 0.4};
  m = planner_.plan(r);
  ASSERT_FALSE(m);
  // The elbow folds into its joint limit just before the hole: either way
  // the refusal names the path point, and nothing was published.
  EXPECT_TRUE(m.error().code == kinematics::ErrorCode::unreachable ||
              m.error().code == kinematics::ErrorCode::out_of_limits)
      << m.error().message;
  EXPECT_NE(m.error().message.find("path point at t ="), std::string::npos) << m.error().message;
  r.target = {0.3, NAN, 0.5};
  EXPECT_EQ(planner_.plan(r).error().code, kinematics::ErrorCode::invalid_input);
}

TEST_F(Arm3RPlanning, AHugeCoordinateStaysReadableInTheError) {
  MotionRequest r;
  r.start = StartState::at_rest(home_);
  r.target = {1e308, 0.0, 0.4};
  const auto m = planner_.plan(r);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("1e+308"), std::string::npos) << m.error().message;
  EXPECT_LT(m.error().message.size(), 200u) << m.error().message;
  // A huge requested duration too (it printed 309 digits).
  r.target = {0.3, 0.2, 0.5};
  r.duration = 1e308;
  const auto slow = planner_.plan(r);
  ASSERT_FALSE(slow);
  EXPECT_NE(slow.error().message.find("duration 1e+308 s exceeds"), std::string::npos)
      << slow.error().message;
}

TEST_F(Arm3RPlanning, PreemptionStartsFromTheMovingReferenceContinuously) {
  MotionRequest first;
  first.start = StartState::at_rest(home_);
  first.target = {0.35, 0.25, 0.55};
  first.duration = 2.0;
  const auto a = planner_.plan(first);
  ASSERT_TRUE(a);
  // Take over half way, where the arm moves fastest.
  const Eigen::Index mid = a->q.rows() / 2;
  StartState moving{a->q.row(mid).transpose(), a->qd.row(mid).transpose(),
                    a->qdd.row(mid).transpose()};
  ASSERT_TRUE(moving.moving());
  for (const Motion motion : {Motion::lin, Motion::ptp}) {
    MotionRequest second;
    second.start = moving;
    second.target = {0.1, 0.45, 0.6};
    second.motion = motion;
    const auto b = planner_.plan(second);
    ASSERT_TRUE(b) << b.error().message;
    EXPECT_LT((b->q.row(0).transpose() - moving.q).norm(), 1e-9);
    EXPECT_LT((b->qd.row(0).transpose() - moving.qd).norm(), 1e-9);
    EXPECT_LT((b->qdd.row(0).transpose() - moving.qdd).norm(), 1e-7);
    EXPECT_LT((b->p.row(b->p.rows() - 1).transpose() - second.target).norm(), 1e-9);
    EXPECT_NEAR(b->qd.row(b->qd.rows() - 1).norm(), 0.0, 1e-9);
    expect_within_limits(robot_, *b);
  }
}

TEST_F(Arm3RPlanning, ControlledStopEndsAtRestWithinAccelerationLimits) {
  MotionRequest first;
  first.start = StartState::at_rest(home_);
  first.target = {0.35, 0.25, 0.55};
  first.duration = 1.0;
  const auto a = planner_.plan(first);
  ASSERT_TRUE(a);
  const Eigen::Index mid = a->q.rows() / 2;
  const StartState moving{a->q.row(mid).transpose(), a->qd.row(mid).transpose(),
                          a->qdd.row(mid).transpose()};
  const auto stop = planner_.plan_stop(moving);
  ASSERT_TRUE(stop) << stop.error().message;
  EXPECT_LT((stop->qd.row(0).transpose() - moving.qd).norm(), 1e-9);
  EXPECT_NEAR(stop->qd.row(stop->qd.rows() - 1).norm(), 0.0, 1e-12);
  for (Eigen::Index i = 0; i < stop->qdd.rows(); ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(std::abs(stop->qdd(i, j)),
                robot_.proto.joints(j).limits().max_acceleration() * (1 + 1e-6));
    }
  }
  EXPECT_TRUE(planner_.plan_stop(StartState::at_rest(home_)));  // stopping at rest is a no-op
}

TEST_F(Arm3RPlanning, PtpJointsStartAndEndTogether) {
  MotionRequest r;
  r.start = StartState::at_rest(home_);
  r.target = {-0.2, 0.4, 0.45};
  r.motion = Motion::ptp;
  r.law = Law::scurve;
  const auto m = planner_.plan(r);
  ASSERT_TRUE(m) << m.error().message;
  const Eigen::Index last = m->q.rows() - 1;
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(m->qd(0, j), 0.0);
    EXPECT_NEAR(m->qd(last, j), 0.0, 1e-12);
    // Every joint that moves still moves one sample before the end.
    if (std::abs(m->q(last, j) - m->q(0, j)) > 1e-6) {
      EXPECT_NE(m->qd(last - 1, j), 0.0);
    }
  }
  EXPECT_LT((m->p.row(last).transpose() - r.target).norm(), 1e-9);
}

TEST(FiveBarPlanning, PaperMoveAtoBWithEveryLaw) {
  const auto r = robot("fivebar");
  const MotionPlanner planner(r);
  for (const Law law : {Law::quintic, Law::trapezoidal, Law::scurve}) {
    MotionRequest m;
    m.start = StartState::at_rest(config::initial_positions(r));
    m.target = {0.04, 0.29, 0.0};
    m.duration = 5.0;
    m.law = law;
    const auto plan = planner.plan(m);
    ASSERT_TRUE(plan) << plan.error().message;
    EXPECT_DOUBLE_EQ(plan->duration, 5.0);
    EXPECT_LT((plan->p.row(0).transpose() - Eigen::Vector3d(0.0, 0.25, 0.0)).norm(), 1e-8);
    expect_within_limits(r, *plan);
  }
}

}  // namespace
}  // namespace armstack::planning
