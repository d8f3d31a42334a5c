// Joint-limit checks on sampled trajectories and the time scaling that fixes them.
#include <gtest/gtest.h>

#include <cmath>

#include "armstack/trajectory/limit_check.hpp"

namespace armstack::trajectory {
namespace {

Samples three_joint_move() {
  const auto path =
      PtpPath::plan(Eigen::Vector3d(0.0, 0.5, -1.0), Eigen::Vector3d(1.0, -0.2, 0.3),
                    LawFamily::s_curve, std::vector<MotionLimits>(3, MotionLimits{1.0, 3.0, 30.0}));
  EXPECT_TRUE(path.ok()) << path.message;
  return sample(*path.value, 0.001);
}

JointLimits generous() {
  JointLimits l;
  l.position_min = Eigen::Vector3d::Constant(-3.0);
  l.position_max = Eigen::Vector3d::Constant(3.0);
  l.velocity = Eigen::Vector3d::Constant(1.0);
  l.acceleration = Eigen::Vector3d::Constant(3.0);
  return l;
}

TEST(LimitCheck, APlannedMoveIsWithinItsOwnLimits) {
  EXPECT_FALSE(first_violation(three_joint_move(), generous()).has_value());
}

TEST(LimitCheck, FindsAnInjectedViolation) {
  Samples s = three_joint_move();
  s.velocities(150, 1) = -2.5;  // joint 1, 0.15 s
  s.accelerations(300, 2) = 9.0;
  const auto v = first_violation(s, generous());
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, LimitKind::velocity);
  EXPECT_EQ(v->joint, 1);
  EXPECT_EQ(v->sample, 150);
  EXPECT_DOUBLE_EQ(v->time, s.times[150]);
  EXPECT_EQ(v->value, -2.5);
  EXPECT_EQ(v->allowed, 1.0);
  EXPECT_STREQ(to_string(v->kind), "velocity");
  // An earlier position violation wins.
  s.positions(40, 0) = 3.5;
  const auto p = first_violation(s, generous());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->kind, LimitKind::position_max);
  EXPECT_EQ(p->joint, 0);
  EXPECT_EQ(p->sample, 40);
  EXPECT_EQ(p->allowed, 3.0);
  s.positions(40, 0) = 0.0;
  s.positions(10, 2) = -3.1;
  EXPECT_EQ(first_violation(s, generous())->kind, LimitKind::position_min);
  // Sizes must agree.
  JointLimits two = generous();
  two.velocity = Eigen::Vector2d::Ones();
  EXPECT_THROW((void)first_violation(s, two), std::invalid_argument);
}

TEST(LimitCheck, TimeScalingFixesVelocityAndAccelerationViolations) {
  const Samples s = three_joint_move();
  JointLimits tight = generous();
  tight.velocity = Eigen::Vector3d(0.6, 0.9, 0.4);
  tight.acceleration = Eigen::Vector3d(1.0, 3.0, 2.0);
  const auto before = first_violation(s, tight);
  ASSERT_TRUE(before.has_value());
  const LimitRatios r = worst_ratios(s, tight);
  EXPECT_GT(std::max(r.velocity, r.acceleration), 1.0);
  const double k = time_scaling_factor(r);
  EXPECT_GT(k, 1.0);
  const Samples slow = time_scaled(s, k);
  EXPECT_FALSE(first_violation(slow, tight).has_value());
  EXPECT_DOUBLE_EQ(slow.times.back(), k * s.times.back());
  // And the factor is the smallest one: 1 % less still violates.
  EXPECT_TRUE(first_violation(time_scaled(s, 0.99 * k), tight).has_value());
  // The rescaled samples still make a valid SampledTrajectory.
  EXPECT_NO_THROW((void)to_sampled_trajectory(slow));
}

TEST(LimitCheck, ScalingFactorFormula) {
  EXPECT_EQ(time_scaling_factor(0.5, 0.25), 1.0);  // already feasible: unchanged
  EXPECT_EQ(time_scaling_factor(2.0, 1.0), 2.0);   // v / k
  EXPECT_EQ(time_scaling_factor(1.0, 9.0), 3.0);   // a / k^2
  EXPECT_THROW((void)time_scaling_factor(-1.0, 1.0), std::invalid_argument);
  EXPECT_THROW((void)time_scaling_factor(NAN, 1.0), std::invalid_argument);
  EXPECT_THROW((void)time_scaled(Samples{}, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace armstack::trajectory
