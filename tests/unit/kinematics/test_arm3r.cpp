// 3R arm: the paper's worked examples (corrected), conventions and edge cases.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "kinematics_test_support.hpp"

namespace armstack::kinematics {
namespace {

using test::kDeg;
using test::kPi;

// Realistic arm with d2 != d3 and a shoulder offset.
const Arm3RGeometry kArm{0.40, 0.35, 0.30, 0.05};
// Equal links, no offset (the fold reaches the shoulder).
const Arm3RGeometry kEqualArm{0.30, 0.40, 0.40, 0.0};

Eigen::Vector3d shoulder(const Arm3RGeometry& g, double yaw) {
  return {g.a1 * std::cos(yaw), g.a1 * std::sin(yaw), g.d1};
}

const Arm3RSolution* find_branch(const Arm3RIkResult& r, Arm3RBranch b) {
  for (const auto& s : r.solutions)
    if (s.branch == b) return &s;
  return nullptr;
}

TEST(Arm3RConventions, ForwardKinematicsMatchesEquationsSection1) {
  const Eigen::Vector3d q(0.3, 0.7, -1.1);
  const double phi30 = q[1] + q[2];
  const double rho = kArm.a1 + kArm.d2 * std::cos(q[1]) + kArm.d3 * std::cos(phi30);
  const Eigen::Vector3d p = arm3r_forward(kArm, q);
  EXPECT_NEAR(p.x(), rho * std::cos(q[0]), 1e-15);
  EXPECT_NEAR(p.y(), rho * std::sin(q[0]), 1e-15);
  EXPECT_NEAR(p.z(), kArm.d1 + kArm.d2 * std::sin(q[1]) + kArm.d3 * std::sin(phi30), 1e-15);
}

TEST(Arm3RConventions, ElbowUpLabels) {
  EXPECT_TRUE(kElbowUpFront.elbow_up());
  EXPECT_FALSE(kElbowDownFront.elbow_up());
  EXPECT_TRUE(kElbowUpBack.elbow_up());
  EXPECT_FALSE(kElbowDownBack.elbow_up());
  // Elbow up (front, sigma = +1): the elbow lies above the shoulder-target chord.
  const Eigen::Vector3d target(0.45, 0.0, 0.5);
  auto s = arm3r_solve(kArm, {target}, kElbowUpFront);
  ASSERT_TRUE(s) << s.error().message;
  const Eigen::Vector2d o(kArm.a1, kArm.d1);
  const Eigen::Vector2d elbow = o + kArm.d2 * Eigen::Vector2d(std::cos(s->q[1]), std::sin(s->q[1]));
  const Eigen::Vector2d chord = Eigen::Vector2d(target.x(), target.z()) - o;
  const Eigen::Vector2d to_elbow = elbow - o;
  EXPECT_GT(chord.x() * to_elbow.y() - chord.y() * to_elbow.x(), 0.0);
  EXPECT_LT(s->q[2], 0.0);  // theta = -sigma (O2 + M)
}

TEST(Arm3RConventions, JacobianDeterminantIsMinusRhoD2D3SinTheta) {
  const Eigen::Vector3d q(-0.4, 0.9, 1.3);
  EXPECT_NEAR(arm3r_jacobian(kArm, q).determinant(),
              -arm3r_rho(kArm, q) * kArm.d2 * kArm.d3 * std::sin(q[2]), 1e-14);
}

// Erratum (Al-azzawi 2024, 2-link FK example): unit links at 30 deg and 45 deg (relative)
// end at (1.124844, 1.465926), not the printed (1.249, 1.074).
TEST(Arm3RPaperExamples, Erratum_TwoLinkFkExample_Is1p124844_1p465926_Not1p249_1p074) {
  const Arm3RGeometry unit{0.0, 1.0, 1.0, 0.0};
  const Eigen::Vector3d q(0.0, 30 * kDeg, 45 * kDeg);
  const Eigen::Vector3d p = arm3r_forward(unit, q);
  EXPECT_NEAR(p.x(), 1.124844, 1e-6);
  EXPECT_NEAR(p.y(), 0.0, 1e-15);
  EXPECT_NEAR(p.z(), 1.465926, 1e-6);
  EXPECT_GT(std::hypot(p.x() - 1.249, p.z() - 1.074), 0.3);  // the printed value is far off
  // The inverse recovers the angles on the elbow-down front branch (theta > 0).
  auto s = arm3r_solve(unit, {p}, kElbowDownFront);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->q[1], 30 * kDeg, 1e-12);
  EXPECT_NEAR(s->q[2], 45 * kDeg, 1e-12);
  EXPECT_EQ(arm3r_branch_of(unit, q), kElbowDownFront);
}

// Erratum (Petrescu 2017, eq 1): phi = sign(sin phi) acos(cos phi) gives 0 instead of pi
// when yM = 0 and xM < 0. The back branch of a target level with the shoulder has exactly
// that: the solver uses atan2 and lands on the target.
TEST(Arm3RPaperExamples, Erratum_PhiByAtan2WhenYmIsZeroAndXmNegative) {
  const Arm3RGeometry g{0.5, 0.4, 0.3, 0.0};
  const Eigen::Vector3d target(0.5, 0.0, 0.5);  // back: xM = -0.5, yM = 0
  auto s = arm3r_solve(g, {target}, kElbowUpBack);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_LT((arm3r_forward(g, s->q) - target).norm(), 1e-12);
  // The paper's formula: phi = sign(0) * acos(-1) = 0, i.e. the chord points the wrong way.
  const double xM = -0.5, yM = 0.0, d = 0.5;
  const double sgn = (yM / d > 0) - (yM / d < 0);
  const double phi_paper = sgn * std::acos(xM / d);
  EXPECT_EQ(phi_paper, 0.0);
  const double O2 = std::acos((g.d2 * g.d2 + d * d - g.d3 * g.d3) / (2 * g.d2 * d));
  const double M = std::acos((g.d3 * g.d3 + d * d - g.d2 * g.d2) / (2 * g.d3 * d));
  const Eigen::Vector3d q_paper(kPi, phi_paper - O2, (phi_paper + M) - (phi_paper - O2));
  EXPECT_GT((arm3r_forward(g, q_paper) - target).norm(), 0.9);  // lands 1 m away
}

// The velocity and acceleration closed forms (eqs 39-48) against the Jacobian.
TEST(Arm3RPaperExamples, RatesSatisfyJacobianRelations) {
  const Eigen::Vector3d q(0.6, 0.4, -1.2), qd(0.3, -0.5, 0.8), qdd(-1.0, 0.7, 0.2);
  const Eigen::Vector3d p = arm3r_forward(kArm, q);
  const Eigen::Vector3d v = arm3r_forward_velocity(kArm, q, qd);
  const Eigen::Vector3d a = arm3r_forward_acceleration(kArm, q, qd, qdd);
  auto s = arm3r_solve(kArm, {p, v, a}, arm3r_branch_of(kArm, q));
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_LT((s->q - q).norm(), 1e-12);
  EXPECT_LT((s->qd - qd).norm(), 1e-12);
  EXPECT_LT((s->qdd - qdd).norm(), 1e-11);
}

TEST(Arm3REdgeCases, ExactStretchedReachIsAValidPositionSolution) {
  for (double yaw : {0.0, 0.3, -2.0, kPi}) {
    for (double elev : {-1.0, 0.0, 0.4, kPi / 2}) {
      const Eigen::Vector3d dir(std::cos(elev) * std::cos(yaw), std::cos(elev) * std::sin(yaw),
                                std::sin(elev));
      const Eigen::Vector3d target = shoulder(kArm, yaw) + (kArm.d2 + kArm.d3) * dir;
      auto r = arm3r_solve_all(kArm, {target});
      ASSERT_TRUE(r) << r.error().message;
      ASSERT_GE(r->solutions.size(), 2u);  // both sigma labels on the front (they coincide)
      for (const auto& s : r->solutions) {
        EXPECT_LT((arm3r_forward(kArm, s.q) - target).norm(), 1e-9);
      }
      auto front = arm3r_solve(kArm, {target}, kElbowUpFront);
      ASSERT_TRUE(front);
      EXPECT_NEAR(std::sin(front->q[2]), 0.0, 1e-6);
    }
  }
}

TEST(Arm3REdgeCases, StretchedWithRatesIsSingular) {
  const Eigen::Vector3d q(0.2, 0.5, 0.0);
  const Eigen::Vector3d p = arm3r_forward(kArm, q);
  auto s = arm3r_solve(kArm, {p, Eigen::Vector3d(0.0, 0.0, 0.1)}, kElbowUpFront);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::singular);
  EXPECT_EQ(s.error().singularity, Singularity::arm_stretched);
  EXPECT_NE(s.error().message.find("stretched"), std::string::npos);
  auto all = arm3r_solve_all(kArm, {p, Eigen::Vector3d(0.0, 0.0, 0.1)});
  ASSERT_FALSE(all);  // front stretched; the back branch cannot reach (a1 > 0)
  EXPECT_EQ(all.error().code, ErrorCode::singular);
}

TEST(Arm3REdgeCases, JustBeyondReachWithinToleranceIsAccepted) {
  const Eigen::Vector3d dir = Eigen::Vector3d(0.6, 0.0, 0.8);
  const double reach = kArm.d2 + kArm.d3;
  const Eigen::Vector3d target = shoulder(kArm, 0.0) + reach * (1.0 + 2e-13) * dir;
  auto s = arm3r_solve(kArm, {target}, kElbowUpFront);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_LT((arm3r_forward(kArm, s->q) - target).norm(), 1e-12);
}

TEST(Arm3REdgeCases, UnreachableReportsTheDistanceOutOfReach) {
  const double reach = kArm.d2 + kArm.d3;
  const Eigen::Vector3d dir = Eigen::Vector3d(0.6, 0.0, 0.8);
  for (double excess : {1e-9, 1e-3, 0.25}) {
    const Eigen::Vector3d target = shoulder(kArm, 0.0) + (reach + excess) * dir;
    auto s = arm3r_solve(kArm, {target}, kElbowUpFront);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::unreachable);
    EXPECT_NEAR(s.error().out_of_reach_m, excess, 1e-12);
    EXPECT_NE(s.error().message.find("beyond the reach"), std::string::npos) << s.error().message;
    // All branches: the back is further away (a1 > 0); the front's miss is reported.
    auto all = arm3r_solve_all(kArm, {target});
    ASSERT_FALSE(all);
    EXPECT_EQ(all.error().code, ErrorCode::unreachable);
    EXPECT_NEAR(all.error().out_of_reach_m, excess, 1e-12);
  }
  auto far = arm3r_solve(kArm, {Eigen::Vector3d(0.812 + kArm.a1, 0.0, kArm.d1)}, kElbowUpFront);
  ASSERT_FALSE(far);
  EXPECT_EQ(far.error().message,
            "target 0.812 m from the shoulder (front branch) is 0.162 m beyond the reach 0.65 m");
}

TEST(Arm3REdgeCases, FoldedInnerLimitIsValidAndSingularWithRates) {
  // d2 != d3: fully folded, the target is |d2 - d3| from the shoulder.
  const Eigen::Vector3d q(0.2, 0.5, kPi);
  const Eigen::Vector3d p = arm3r_forward(kArm, q);
  auto r = arm3r_solve_all(kArm, {p});
  ASSERT_TRUE(r) << r.error().message;
  for (const auto& s : r->solutions) EXPECT_LT((arm3r_forward(kArm, s.q) - p).norm(), 1e-9);
  auto s = arm3r_solve(kArm, {p, Eigen::Vector3d(0.01, 0.0, 0.0)}, kElbowUpFront);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::singular);
  EXPECT_EQ(s.error().singularity, Singularity::arm_folded);
}

TEST(Arm3REdgeCases, InsideTheInnerReachLimitIsUnreachable) {
  const double inner = kArm.d2 - kArm.d3;  // 0.05
  const Eigen::Vector3d target = shoulder(kArm, 0.0) + Eigen::Vector3d(0.0, 0.0, 0.02);
  auto s = arm3r_solve(kArm, {target}, kElbowUpFront);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::unreachable);
  EXPECT_NEAR(s.error().out_of_reach_m, inner - 0.02, 1e-12);
  EXPECT_NE(s.error().message.find("inside the inner reach limit"), std::string::npos);
}

TEST(Arm3REdgeCases, TargetAtTheShoulderWithEqualLinksIsSingular) {
  auto s = arm3r_solve(kEqualArm, {Eigen::Vector3d(0.0, 0.0, kEqualArm.d1)}, kElbowUpFront);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::singular);
  EXPECT_EQ(s.error().singularity, Singularity::arm_folded);
  // Just off the shoulder is fine.
  const Eigen::Vector3d near(0.0, 0.0, kEqualArm.d1 + 1e-6);
  auto ok = arm3r_solve_all(kEqualArm, {near});
  ASSERT_TRUE(ok) << ok.error().message;
  for (const auto& sol : ok->solutions)
    EXPECT_LT((arm3r_forward(kEqualArm, sol.q) - near).norm(), 1e-12);
}

TEST(Arm3REdgeCases, BaseAxisTargetHasFreeYawAndUsesTheSeed) {
  for (const Arm3RGeometry& g : {kEqualArm, kArm}) {
    const Eigen::Vector3d target(0.0, 0.0, g.d1 + 0.5);
    Arm3RIkRequest req{target};
    req.seed_yaw = 0.7;
    auto r = arm3r_solve_all(g, req);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_TRUE(r->base_yaw_free);
    for (const auto& s : r->solutions) {
      const double expected = s.branch.base == Base::front ? 0.7 : wrap_angle(0.7 + kPi);
      EXPECT_NEAR(s.q[0], expected, 1e-15);
      EXPECT_LT((arm3r_forward(g, s.q) - target).norm(), 1e-12);
    }
  }
  // Off the axis the yaw is not free.
  auto off = arm3r_solve_all(kArm, {Eigen::Vector3d(1e-6, 0.0, 0.8)});
  ASSERT_TRUE(off);
  EXPECT_FALSE(off->base_yaw_free);
}

TEST(Arm3REdgeCases, BaseAxisRatesAreDefinedOnlyWithoutVelocityAcrossTheArmPlane) {
  const Eigen::Vector3d target(0.0, 0.0, kEqualArm.d1 + 0.5);
  const double yaw = 0.7;
  const Eigen::Vector3d u(std::cos(yaw), std::sin(yaw), 0.0),
      u_perp(-std::sin(yaw), std::cos(yaw), 0.0);
  // Vertical velocity: fine, yaw rate 0.
  {
    Arm3RIkRequest req{target, Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0, 0, -0.1), yaw};
    auto s = arm3r_solve(kEqualArm, req, kElbowUpFront);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->qd[0], 0.0);
    EXPECT_LT((arm3r_jacobian(kEqualArm, s->q) * s->qd - *req.velocity).norm(), 1e-12);
    EXPECT_LT(
        (arm3r_forward_acceleration(kEqualArm, s->q, s->qd, s->qdd) - *req.acceleration).norm(),
        1e-12);
  }
  // Horizontal velocity along the arm plane: fine (a radial rate), for both bases.
  for (Arm3RBranch b : kArm3RBranches) {
    const Eigen::Vector3d v = 0.1 * u + Eigen::Vector3d(0, 0, 0.05);
    const Eigen::Vector3d a = -0.3 * u;
    Arm3RIkRequest req{target, v, a, yaw};
    auto s = arm3r_solve(kEqualArm, req, b);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_LT((arm3r_jacobian(kEqualArm, s->q) * s->qd - v).norm(), 1e-12);
    EXPECT_LT((arm3r_forward_acceleration(kEqualArm, s->q, s->qd, s->qdd) - a).norm(), 1e-12);
  }
  // Across the arm plane: the yaw rate would be infinite.
  {
    Arm3RIkRequest req{target, 0.1 * u_perp, std::nullopt, yaw};
    auto s = arm3r_solve(kEqualArm, req, kElbowUpFront);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::singular);
    EXPECT_EQ(s.error().singularity, Singularity::base_axis);
  }
  {
    Arm3RIkRequest req{target, Eigen::Vector3d(0, 0, 0.1), 0.2 * u_perp, yaw};
    auto s = arm3r_solve(kEqualArm, req, kElbowUpFront);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().singularity, Singularity::base_axis);
  }
}

TEST(Arm3REdgeCases, NonFiniteInputsAreInvalidNeverNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d p(0.3, 0.1, 0.5);
  std::vector<Arm3RIkRequest> bad;
  bad.push_back({Eigen::Vector3d(nan, 0.1, 0.5)});
  bad.push_back({Eigen::Vector3d(0.3, inf, 0.5)});
  bad.push_back({p, Eigen::Vector3d(0, nan, 0)});
  bad.push_back({p, Eigen::Vector3d::Zero(), Eigen::Vector3d(inf, 0, 0)});
  bad.push_back({p, std::nullopt, Eigen::Vector3d::Zero()});  // acceleration without velocity
  bad.push_back({p, std::nullopt, std::nullopt, nan});
  for (const auto& req : bad) {
    auto s = arm3r_solve(kArm, req, kElbowUpFront);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::invalid_input) << s.error().message;
    auto all = arm3r_solve_all(kArm, req);
    ASSERT_FALSE(all);
    EXPECT_EQ(all.error().code, ErrorCode::invalid_input);
    auto n = arm3r_solve_nearest(kArm, req, Eigen::Vector3d::Zero());
    ASSERT_FALSE(n);
    EXPECT_EQ(n.error().code, ErrorCode::invalid_input);
  }
  for (Arm3RGeometry g : {Arm3RGeometry{nan, 0.3, 0.3, 0}, Arm3RGeometry{0, 0.0, 0.3, 0},
                          Arm3RGeometry{0, 0.3, -1.0, 0}, Arm3RGeometry{0, 0.3, 0.3, inf}}) {
    EXPECT_THROW(g.validate(), std::invalid_argument);
    auto s = arm3r_solve(g, {p}, kElbowUpFront);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::invalid_input);
  }
  EXPECT_NO_THROW(kArm.validate());
  JointLimits3 lim{Eigen::Vector3d::Constant(-1), Eigen::Vector3d(1, nan, 1)};
  auto s = arm3r_solve(kArm, {p}, kElbowUpFront, &lim);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::invalid_input);
  auto nn = arm3r_solve_nearest(kArm, {p}, Eigen::Vector3d(nan, 0, 0));
  ASSERT_FALSE(nn);
  EXPECT_EQ(nn.error().code, ErrorCode::invalid_input);
}

TEST(Arm3RLimits, FilteringReportsTheJoint) {
  const Eigen::Vector3d target(0.45, 0.1, 0.6);
  auto all = arm3r_solve_all(kArm, {target});
  ASSERT_TRUE(all);
  const Arm3RSolution* up = find_branch(*all, kElbowUpFront);
  const Arm3RSolution* down = find_branch(*all, kElbowDownFront);
  ASSERT_TRUE(up && down);
  ASSERT_GT(up->q[1], down->q[1]);
  // An upper limit on phi20 between the two elbow configurations.
  const double cut = 0.5 * (up->q[1] + down->q[1]);
  JointLimits3 lim{Eigen::Vector3d(-kPi, -kPi, -kPi), Eigen::Vector3d(kPi, cut, kPi)};

  auto s = arm3r_solve(kArm, {target}, kElbowUpFront, &lim);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::out_of_limits);
  EXPECT_EQ(s.error().joint, 1);
  EXPECT_NE(s.error().message.find("phi20"), std::string::npos);
  EXPECT_NE(s.error().message.find("above the upper limit"), std::string::npos)
      << s.error().message;

  auto flagged = arm3r_solve_all(kArm, {target}, &lim);
  ASSERT_TRUE(flagged);
  EXPECT_EQ(flagged->solutions.size(), all->solutions.size());
  EXPECT_FALSE(find_branch(*flagged, kElbowUpFront)->within_limits);
  EXPECT_TRUE(find_branch(*flagged, kElbowDownFront)->within_limits);

  auto dropped = arm3r_solve_all(kArm, {target}, &lim, Arm3RSolveOptions{true});
  ASSERT_TRUE(dropped);
  EXPECT_EQ(find_branch(*dropped, kElbowUpFront), nullptr);
  for (const auto& sol : dropped->solutions) {
    EXPECT_TRUE(sol.within_limits);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(sol.q[i], lim.lower[i]);
      EXPECT_LE(sol.q[i], lim.upper[i]);
    }
  }
  auto nearest = arm3r_solve_nearest(kArm, {target}, up->q, &lim);
  ASSERT_TRUE(nearest);
  EXPECT_LE(nearest->q[1], cut);

  // Nothing within limits: out_of_limits with the joint index.
  JointLimits3 tight{Eigen::Vector3d(-kPi, 3.0, -kPi), Eigen::Vector3d(kPi, 3.1, kPi)};
  auto none = arm3r_solve_all(kArm, {target}, &tight, Arm3RSolveOptions{true});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::out_of_limits);
  EXPECT_EQ(none.error().joint, 1);
}

TEST(Arm3RLimits, LimitsBeyondPiUseTheTwoPiRepresentative) {
  const Eigen::Vector3d target(-0.4, -0.06, 0.5);  // yaw about -2.99 rad, i.e. 3.29 rad
  JointLimits3 lim{Eigen::Vector3d(3.0, -kPi, -kPi), Eigen::Vector3d(3.5, kPi, kPi)};
  auto s = arm3r_solve(kArm, {target}, kElbowUpFront, &lim);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_GT(s->q[0], 3.0);
  EXPECT_LT(s->q[0], 3.5);
  EXPECT_LT((arm3r_forward(kArm, s->q) - target).norm(), 1e-12);
}

// A straight line through the base axis at constant speed. The nearest solution keeps the
// yaw (seeded from the current configuration on the axis), hands over from the front to
// the back base, and the joint path stays continuous; the rates stay defined because the
// velocity on the axis lies in the arm plane.
TEST(Arm3RNearest, ContinuityAlongALineThroughTheBaseAxis) {
  const Eigen::Vector3d a(0.3, 0.1, 0.55), b(-0.3, -0.1, 0.55);
  const int steps = 400;
  const Eigen::Vector3d v = (b - a) / 2.0;  // traversed in 2 s
  auto start = arm3r_solve(kEqualArm, {a}, kElbowUpFront);
  ASSERT_TRUE(start);
  Eigen::Vector3d current = start->q;
  bool saw_axis = false;
  double max_step = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / steps);
    Arm3RIkRequest req{p, v, Eigen::Vector3d::Zero()};
    auto s = arm3r_solve_nearest(kEqualArm, req, current);
    ASSERT_TRUE(s) << "step " << i << ": " << s.error().message;
    EXPECT_LT((arm3r_forward(kEqualArm, s->q) - p).norm(), 1e-12);
    EXPECT_LT((arm3r_jacobian(kEqualArm, s->q) * s->qd - v).norm(), 1e-9);
    max_step = std::max(max_step, (s->q - current).cwiseAbs().maxCoeff());
    if (i == steps / 2) {
      saw_axis = std::hypot(p.x(), p.y()) < 1e-15;
      EXPECT_NEAR(s->q[0], current[0], 1e-15);  // yaw kept on the axis
    }
    current = s->q;
  }
  EXPECT_TRUE(saw_axis);
  EXPECT_LT(max_step, 0.02);
  EXPECT_EQ(arm3r_branch_of(kEqualArm, current).base, Base::back);
}

// A radial path out to 1e-4 below full reach and back: the branch (elbow up) is kept and
// the joint path is continuous, even though the two elbow branches come within ~0.03 rad.
TEST(Arm3RNearest, ContinuityNearTheStretchedSingularity) {
  const double reach = kArm.d2 + kArm.d3;
  const Eigen::Vector3d dir(0.6, 0.0, 0.8);
  const Eigen::Vector3d o = shoulder(kArm, 0.0);
  auto start = arm3r_solve(kArm, {o + 0.8 * reach * dir}, kElbowUpFront);
  ASSERT_TRUE(start);
  Eigen::Vector3d current = start->q;
  const int steps = 2000;
  double max_step = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double s01 = static_cast<double>(i) / steps;
    const double frac = 0.8 + (0.2 - 1e-4) * std::sin(kPi * s01);  // out and back
    auto s = arm3r_solve_nearest(kArm, {o + frac * reach * dir}, current);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->branch, kElbowUpFront) << "step " << i;
    max_step = std::max(max_step, (s->q - current).cwiseAbs().maxCoeff());
    current = s->q;
  }
  EXPECT_LT(max_step, 0.02);
  EXPECT_LT((current - start->q).norm(), 1e-12);
}

TEST(Arm3RNearest, UnwrapsAnglesTowardsTheCurrentConfiguration) {
  // Current yaw 3.1 rad; the target sits at yaw -3.13 rad (= 3.153 rad).
  const double yaw = 3.153;
  const Eigen::Vector3d target(0.5 * std::cos(yaw), 0.5 * std::sin(yaw), 0.5);
  auto s = arm3r_solve_nearest(kArm, {target}, Eigen::Vector3d(3.1, 0.5, -1.0));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->q[0], yaw, 1e-12);
}

TEST(Arm3RErrors, ToStringNamesEveryCode) {
  EXPECT_EQ(to_string(ErrorCode::unreachable), "unreachable");
  EXPECT_EQ(to_string(ErrorCode::singular), "singular");
  EXPECT_EQ(to_string(ErrorCode::out_of_limits), "out_of_limits");
  EXPECT_EQ(to_string(ErrorCode::invalid_input), "invalid_input");
  EXPECT_EQ(to_string(Singularity::base_axis), "base_axis");
  Expected<int> e = Error{ErrorCode::singular, "x"};
  EXPECT_THROW((void)e.value(), BadExpectedAccess);
  EXPECT_EQ(e.value_or(3), 3);
}

// wrap_angle's one-turn shortcut must give the very number std::remainder
// does: every joint angle of every solve goes through it.
TEST(Angles, WrapAngleIsBitIdenticalToRemainder) {
  const auto reference = [](double a) {
    if (a > -kPi && a <= kPi) return a;
    double w = std::remainder(a, 2.0 * kPi);
    if (w <= -kPi) w += 2.0 * kPi;
    return w;
  };
  std::vector<double> angles;
  for (const double edge : {kPi, 2 * kPi, 3 * kPi, 4 * kPi, 5 * kPi}) {
    for (const double sign : {1.0, -1.0}) {
      double a = sign * edge;
      for (int step = 0; step < 4; ++step) a = std::nextafter(a, 0.0);
      for (int step = 0; step < 9; ++step, a = std::nextafter(a, sign * 100.0)) {
        angles.push_back(a);
      }
    }
  }
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> turns(-12.0, 12.0);
  for (int i = 0; i < 1000000; ++i) angles.push_back(turns(rng));
  for (const double a : angles) {
    const double got = wrap_angle(a);
    ASSERT_EQ(std::bit_cast<uint64_t>(got), std::bit_cast<uint64_t>(reference(a)))
        << std::hexfloat << a;
    ASSERT_TRUE(got > -kPi && got <= kPi) << std::hexfloat << a;
  }
}

// The nearest-branch solve takes a shortcut on a path (the branch `current`
// is on, alone, when it is provably nearest). Its answers must be the full
// search's to the last bit: nearest of arm3r_solve_all's branches after
// fitting, rates from arm3r_solve on that branch, as the header documents.
TEST(Arm3RNearest, PathShortcutGivesTheFullSearchAnswerBitForBit) {
  const auto bits = [](const Eigen::Vector3d& v) {
    return std::array<uint64_t, 3>{std::bit_cast<uint64_t>(v[0]), std::bit_cast<uint64_t>(v[1]),
                                   std::bit_cast<uint64_t>(v[2])};
  };
  const JointLimits3 limits{{-2.9, -1.2, -2.8}, {2.9, 2.2, 2.8}};
  test::Rng rng(20261224);
  long compared = 0, with_limits = 0;
  for (long n = 0; n < 200000; ++n) {
    const Arm3RGeometry& g = n % 2 == 0 ? kArm : kEqualArm;
    const JointLimits3* lim = n % 3 == 0 ? &limits : nullptr;
    const Eigen::Vector3d q_true(rng.angle(), rng.angle(), rng.angle());
    // Mostly a path step away (the shortcut's case), sometimes anywhere.
    const double step = n % 5 == 0 ? kPi : 0.02;
    Eigen::Vector3d current = q_true + rng.vec3(-step, step);
    if (n % 7 == 0) current[0] += n % 2 == 0 ? 1e17 : 2e3;  // many turns round: no shortcut
    Arm3RIkRequest req{arm3r_forward(g, q_true)};
    req.velocity = rng.vec3(-0.5, 0.5);
    req.acceleration = rng.vec3(-2.0, 2.0);
    req.seed_yaw = current[0];
    Arm3RIkRequest positions = req;
    positions.velocity.reset();
    positions.acceleration.reset();
    const auto all = arm3r_solve_all(g, positions);
    const auto got = arm3r_solve_nearest(g, req, current, lim);
    if (!all) {
      ASSERT_FALSE(got.has_value());
      continue;
    }
    std::optional<Arm3RSolution> best;
    double best_dist = std::numeric_limits<double>::infinity();
    for (const Arm3RSolution& s : all->solutions) {
      Eigen::Vector3d q = s.q;
      bool fits = true;
      for (int i = 0; i < 3; ++i) {
        if (lim) {
          fits = fits && fit_angle_into_limits(q[i], lim->lower[i], lim->upper[i], current[i]);
        } else {
          q[i] = current[i] + wrap_angle(q[i] - current[i]);
        }
      }
      if (!fits) continue;
      if (const double d = (q - current).norm(); d < best_dist) {
        best_dist = d;
        best = s;
        best->q = q;
      }
    }
    if (!best) continue;  // the full search then reports the limits
    const auto rates = arm3r_solve(g, req, best->branch);
    if (!rates) continue;  // the full search then looks further: not the shortcut's case
    ASSERT_TRUE(got.has_value()) << got.error().message;
    ASSERT_EQ(got->branch, best->branch) << n;
    ASSERT_EQ(bits(got->q), bits(best->q)) << n;
    ASSERT_EQ(bits(got->qd), bits(rates->qd)) << n;
    ASSERT_EQ(bits(got->qdd), bits(rates->qdd)) << n;
    ++compared;
    if (lim) ++with_limits;
  }
  EXPECT_GT(compared, 150000);
  EXPECT_GT(with_limits, 30000);
}

}  // namespace
}  // namespace armstack::kinematics
