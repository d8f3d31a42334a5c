// Five-bar robot: the paper's examples (corrected), conventions and edge cases.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "kinematics_test_support.hpp"

namespace armstack::kinematics {
namespace {

using test::kDeg;
using test::kPi;

const FiveBarGeometry kSym{0.1, 0.2, 0.3, 0.3, 0.2};

const FiveBarSolution* find_mode(const FiveBarSolutions& v, FiveBarMode m) {
  for (const auto& s : v)
    if (s.mode == m) return &s;
  return nullptr;
}

void expect_closes(const FiveBarGeometry& g, const Eigen::Vector2d& q, const Eigen::Vector2d& E,
                   double tol) {
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  EXPECT_NEAR((E - P.col(0)).norm(), g.l2, tol);
  EXPECT_NEAR((E - P.col(1)).norm(), g.l3, tol);
  auto fk = fivebar_forward(g, q, fivebar_assembly_mode(g, q, E));
  ASSERT_TRUE(fk) << fk.error().message;
  EXPECT_LT((fk->xy - E).norm(), tol);
}

TEST(FiveBarForward, BothAssemblyModes) {
  const Eigen::Vector2d q(60 * kDeg, 120 * kDeg);
  auto all = fivebar_forward_all(kSym, q);
  ASSERT_TRUE(all) << all.error().message;
  ASSERT_EQ(all->size(), 2u);
  const double y_elbow = 0.2 * std::sin(60 * kDeg), h = std::sqrt(0.09 - 0.04);
  EXPECT_EQ((*all)[0].kappa, +1);
  EXPECT_NEAR((*all)[0].xy.x(), 0.0, 1e-15);
  EXPECT_NEAR((*all)[0].xy.y(), y_elbow + h, 1e-15);  // left of P4 -> P1 (which points +x)
  EXPECT_EQ((*all)[1].kappa, -1);
  EXPECT_NEAR((*all)[1].xy.y(), y_elbow - h, 1e-15);
  for (const auto& s : *all) {
    EXPECT_EQ(s.singular, Singularity::none);
    EXPECT_EQ(fivebar_assembly_mode(kSym, q, s.xy), s.kappa);
    expect_closes(kSym, q, s.xy, 1e-15);
  }
}

TEST(FiveBarForward, NoAssemblyReportsHowFarApartTheElbowsAre) {
  // Elbows pointing away from each other: 2 * 0.1 + 2 * 0.2 = 0.6 = l2 + l3 plus a bit.
  const FiveBarGeometry g{0.11, 0.2, 0.3, 0.3, 0.2};
  auto fk = fivebar_forward(g, Eigen::Vector2d(0.0, kPi), +1);
  ASSERT_FALSE(fk);
  EXPECT_EQ(fk.error().code, ErrorCode::unreachable);
  EXPECT_NEAR(fk.error().out_of_reach_m, 0.02, 1e-12);
  EXPECT_NE(fk.error().message.find("more than l2 + l3"), std::string::npos) << fk.error().message;
}

TEST(FiveBarInverse, AllFourWorkingModesRoundTrip) {
  const Eigen::Vector2d q(60 * kDeg, 120 * kDeg);
  const Eigen::Vector2d E = fivebar_forward(kSym, q, +1)->xy;
  auto all = fivebar_solve_all(kSym, {E});
  ASSERT_TRUE(all) << all.error().message;
  ASSERT_EQ(all->size(), 4u);
  for (const auto& s : *all) {
    expect_closes(kSym, s.q, E, 1e-14);
    EXPECT_EQ(fivebar_mode_of(kSym, s.q, E), s.mode);
  }
  // Elbows out (-1, +1) is the configuration we started from.
  const FiveBarSolution* out = find_mode(*all, kElbowsOut);
  ASSERT_NE(out, nullptr);
  EXPECT_NEAR(out->q[0], q[0], 1e-14);
  EXPECT_NEAR(out->q[1], q[1], 1e-14);
  EXPECT_EQ(fivebar_mode_of(kSym, q, E), kElbowsOut);
}

TEST(FiveBarInverse, ElbowsOutModeBelowTheBaseLine) {
  // The paper's eqs (12)/(15) only hold for y > 0; the corrected form works for y < 0.
  const Eigen::Vector2d E(0.05, -0.3);
  auto s = fivebar_solve(kSym, {E}, kElbowsOut);
  ASSERT_TRUE(s) << s.error().message;
  expect_closes(kSym, s->q, E, 1e-14);
  EXPECT_EQ(fivebar_mode_of(kSym, s->q, E), kElbowsOut);
}

TEST(FiveBarInverse, UnreachableReportsLegAndDistance) {
  auto s = fivebar_solve(kSym, {Eigen::Vector2d(0.5, 0.35)}, kElbowsOut);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::unreachable);
  EXPECT_EQ(s.error().joint, 0);
  EXPECT_NEAR(s.error().out_of_reach_m, std::hypot(0.4, 0.35) - 0.5, 1e-12);
  // Exactly at the reach of leg 1 (r1 = l1 + l2) positions are fine...
  const Eigen::Vector2d E = Eigen::Vector2d(kSym.l0, 0.0) +
                            0.5 * Eigen::Vector2d(std::cos(120 * kDeg), std::sin(120 * kDeg));
  auto edge = fivebar_solve(kSym, {E}, kElbowsOut);
  ASSERT_TRUE(edge) << edge.error().message;
  // ... but the rates are not (type-1: leg 1 stretched).
  auto rates = fivebar_solve(kSym, {E, Eigen::Vector2d(0.0, 0.1)}, kElbowsOut);
  ASSERT_FALSE(rates);
  EXPECT_EQ(rates.error().code, ErrorCode::singular);
  EXPECT_EQ(rates.error().singularity, Singularity::type1);
  EXPECT_EQ(rates.error().joint, 0);
  // Inside the inner limit of leg 4 (|l4 - l3| = 0.1 around B4 = (-0.1, 0)).
  auto inner = fivebar_solve(kSym, {Eigen::Vector2d(-0.1, 0.05)}, kElbowsOut);
  ASSERT_FALSE(inner);
  EXPECT_EQ(inner.error().code, ErrorCode::unreachable);
  EXPECT_NEAR(inner.error().out_of_reach_m, 0.05, 1e-12);
}

TEST(FiveBarJacobians, MatchFiniteDifferencesOfTheForwardKinematics) {
  for (const Eigen::Vector2d& q :
       {Eigen::Vector2d(60 * kDeg, 100 * kDeg), Eigen::Vector2d(-20 * kDeg, 150 * kDeg),
        Eigen::Vector2d(80 * kDeg, 170 * kDeg)}) {
    for (int kappa : {+1, -1}) {
      auto fk = fivebar_forward(kSym, q, kappa);
      ASSERT_TRUE(fk);
      const auto j = fivebar_jacobians(kSym, q, fk->xy);
      const Eigen::Matrix2d analytic = j.A.inverse() * j.B;
      const double h = 1e-6;
      Eigen::Matrix2d fd;
      for (int i = 0; i < 2; ++i) {
        Eigen::Vector2d dq = Eigen::Vector2d::Zero();
        dq[i] = h;
        fd.col(i) =
            (fivebar_forward(kSym, q + dq, kappa)->xy - fivebar_forward(kSym, q - dq, kappa)->xy) /
            (2 * h);
      }
      EXPECT_LT((analytic - fd).norm(), 1e-8) << "q " << test::str(q) << " kappa " << kappa;
      auto v = fivebar_forward_velocity(kSym, q, fk->xy, Eigen::Vector2d(0.3, -0.2));
      ASSERT_TRUE(v);
      EXPECT_LT((*v - analytic * Eigen::Vector2d(0.3, -0.2)).norm(), 1e-14);
    }
  }
}

TEST(FiveBarSingularities, Type1AtAStretchedLeg) {
  const FiveBarGeometry g{0.1, 0.2, 0.25, 0.35, 0.25};
  const double t1 = 110 * kDeg;
  const Eigen::Vector2d e1(std::cos(t1), std::sin(t1));
  const Eigen::Vector2d E = Eigen::Vector2d(g.l0, 0.0) + (g.l1 + g.l2) * e1;
  auto s = fivebar_solve(g, {E}, kElbowsOut);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->q[0], t1, 1e-7);
  EXPECT_EQ(fivebar_singularity(g, Eigen::Vector2d(t1, s->q[1]), E), Singularity::type1);
  EXPECT_NEAR(fivebar_jacobians(g, Eigen::Vector2d(t1, s->q[1]), E).B.determinant(), 0.0, 1e-15);
  auto rates = fivebar_solve(g, {E, Eigen::Vector2d(0.01, 0.0)}, kElbowsOut);
  ASSERT_FALSE(rates);
  EXPECT_EQ(rates.error().code, ErrorCode::singular);
  EXPECT_EQ(rates.error().singularity, Singularity::type1);
  EXPECT_EQ(rates.error().joint, 0);
  EXPECT_NE(rates.error().message.find("stretched"), std::string::npos);
}

// Builds a geometry around a chosen type-2 pose: E on the line of both distal links.
struct Type2Pose {
  FiveBarGeometry g;
  Eigen::Vector2d q, E;
};
Type2Pose make_type2(bool same_side) {
  const double l0 = 0.1, l2 = 0.3, l3 = 0.25;
  const Eigen::Vector2d E(0.02, 0.3), w(std::cos(20 * kDeg), std::sin(20 * kDeg));
  const Eigen::Vector2d P1 = E + l2 * w,
                        P4 = same_side ? Eigen::Vector2d(E + l3 * w) : Eigen::Vector2d(E - l3 * w);
  const Eigen::Vector2d B1(l0, 0.0), B4(-l0, 0.0);
  Type2Pose t{{l0, (P1 - B1).norm(), l2, l3, (P4 - B4).norm()}, {}, E};
  t.q = {std::atan2((P1 - B1).y(), (P1 - B1).x()), std::atan2((P4 - B4).y(), (P4 - B4).x())};
  return t;
}

TEST(FiveBarSingularities, Type2WhenTheDistalLinksAreCollinear) {
  for (bool same_side : {false, true}) {
    const Type2Pose t = make_type2(same_side);
    EXPECT_EQ(fivebar_singularity(t.g, t.q, t.E), Singularity::type2);
    EXPECT_NEAR(fivebar_jacobians(t.g, t.q, t.E).A.determinant(), 0.0, 1e-15);
    auto v = fivebar_forward_velocity(t.g, t.q, t.E, Eigen::Vector2d(0.1, 0.1));
    ASSERT_FALSE(v);
    EXPECT_EQ(v.error().code, ErrorCode::singular);
    EXPECT_EQ(v.error().singularity, Singularity::type2);
    auto a = fivebar_forward_acceleration(t.g, t.q, t.E, Eigen::Vector2d(0.1, 0.1),
                                          Eigen::Vector2d::Zero());
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().singularity, Singularity::type2);
    // FK: both assembly modes coincide at E and are flagged.
    auto fk = fivebar_forward_all(t.g, t.q);
    ASSERT_TRUE(fk) << fk.error().message;
    for (const auto& s : *fk) {
      EXPECT_LT((s.xy - t.E).norm(), 1e-7);
      EXPECT_EQ(s.singular, Singularity::type2);
    }
    // IK is not singular there (B is regular): rates come back.
    auto ik =
        fivebar_solve(t.g, {t.E, Eigen::Vector2d(0.01, 0.02)}, fivebar_mode_of(t.g, t.q, t.E));
    ASSERT_TRUE(ik) << ik.error().message;
    EXPECT_NEAR(angle_distance(ik->q[0], t.q[0]), 0.0, 1e-12);
    EXPECT_NEAR(angle_distance(ik->q[1], t.q[1]), 0.0, 1e-12);
  }
}

TEST(FiveBarEdgeCases, NonFiniteInputsAreInvalid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d E(0.0, 0.35);
  for (const FiveBarIkRequest& req :
       {FiveBarIkRequest{Eigen::Vector2d(nan, 0.3)}, FiveBarIkRequest{E, Eigen::Vector2d(inf, 0)},
        FiveBarIkRequest{E, Eigen::Vector2d::Zero(), Eigen::Vector2d(0, nan)},
        FiveBarIkRequest{E, std::nullopt, Eigen::Vector2d::Zero()}}) {
    auto s = fivebar_solve(kSym, req, kElbowsOut);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::invalid_input) << s.error().message;
    auto all = fivebar_solve_all(kSym, req);
    ASSERT_FALSE(all);
    EXPECT_EQ(all.error().code, ErrorCode::invalid_input);
  }
  for (FiveBarGeometry g :
       {FiveBarGeometry{nan, 0.2, 0.3, 0.3, 0.2}, FiveBarGeometry{0.1, 0.0, 0.3, 0.3, 0.2},
        FiveBarGeometry{-0.1, 0.2, 0.3, 0.3, 0.2}, FiveBarGeometry{0.1, 0.2, 0.3, inf, 0.2}}) {
    EXPECT_THROW(g.validate(), std::invalid_argument);
    auto s = fivebar_solve(g, {E}, kElbowsOut);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::invalid_input);
    auto fk = fivebar_forward(g, Eigen::Vector2d(1.0, 2.0), 1);
    ASSERT_FALSE(fk);
    EXPECT_EQ(fk.error().code, ErrorCode::invalid_input);
  }
  EXPECT_NO_THROW(kSym.validate());
  auto fk = fivebar_forward(kSym, Eigen::Vector2d(nan, 1.0), 1);
  ASSERT_FALSE(fk);
  EXPECT_EQ(fk.error().code, ErrorCode::invalid_input);
  auto bad_kappa = fivebar_forward(kSym, Eigen::Vector2d(1.0, 2.0), 0);
  ASSERT_FALSE(bad_kappa);
  EXPECT_EQ(bad_kappa.error().code, ErrorCode::invalid_input);
  auto v = fivebar_forward_velocity(kSym, Eigen::Vector2d(1.0, 2.0), E, Eigen::Vector2d(inf, 0));
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().code, ErrorCode::invalid_input);
}

TEST(FiveBarLimits, FilteringReportsTheJoint) {
  const Eigen::Vector2d E(0.0, 0.35);
  auto all = fivebar_solve_all(kSym, {E});
  ASSERT_TRUE(all);
  const FiveBarSolution* out = find_mode(*all, kElbowsOut);
  ASSERT_NE(out, nullptr);
  // theta4 limited to below the elbows-out value.
  JointLimits2 lim{Eigen::Vector2d(-kPi, -kPi), Eigen::Vector2d(kPi, out->q[1] - 0.1)};
  auto s = fivebar_solve(kSym, {E}, kElbowsOut, &lim);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::out_of_limits);
  EXPECT_EQ(s.error().joint, 1);
  EXPECT_NE(s.error().message.find("theta4"), std::string::npos) << s.error().message;
  auto flagged = fivebar_solve_all(kSym, {E}, &lim);
  ASSERT_TRUE(flagged);
  EXPECT_FALSE(find_mode(*flagged, kElbowsOut)->within_limits);
  auto dropped = fivebar_solve_all(kSym, {E}, &lim, FiveBarSolveOptions{true});
  ASSERT_TRUE(dropped);
  EXPECT_EQ(find_mode(*dropped, kElbowsOut), nullptr);
  for (const auto& d : *dropped) EXPECT_TRUE(d.within_limits);
}

// Al-azzawi 2024 IK example: "l1 = 5, l1 = 7, l1 = 6" (read as l1 = 5, l2 = 7, l3 = 6;
// its beta2 line uses l4 = 6), x = 3, y = 4, with the "10" of eqs (10)/(13) being l0.
// Erratum: the example is arithmetically wrong throughout and its printed angles
// (97.83 deg, 98.54 deg) admit no assembly. With the correct math:
TEST(FiveBarPaperExamples, Erratum_L5_7_6_X3_Y4_TargetIsOutOfReachOfLeg4WithL0Is10) {
  const FiveBarGeometry g{10.0, 5.0, 7.0, 6.0, 6.0};
  const Eigen::Vector2d E(3.0, 4.0);
  auto all = fivebar_solve_all(g, {E});
  ASSERT_FALSE(all);
  EXPECT_EQ(all.error().code, ErrorCode::unreachable);
  EXPECT_EQ(all.error().joint, 1);  // leg 4: |E - B4| = sqrt(185) > l4 + l3 = 12
  EXPECT_NEAR(all.error().out_of_reach_m, std::sqrt(185.0) - 12.0, 1e-12);
  // The printed intermediate values: atan(4/7) = 29.74 deg is right, but
  // acos(-0.76) is 139.46 deg, not 141.04 deg, and -0.76 is not the right argument.
  EXPECT_NEAR(std::atan(4.0 / 7.0) / kDeg, 29.74, 0.005);
  EXPECT_NEAR(std::acos(-0.76) / kDeg, 139.46, 0.005);
  // Leg 1 on its own (give leg 4 enough length): theta1 = atan2(4, -7) -+ acos(41 / (10 sqrt 65)).
  const FiveBarGeometry long4{10.0, 5.0, 7.0, 6.0, 10.0};
  auto s = fivebar_solve(long4, {E}, kElbowsOut);
  ASSERT_TRUE(s) << s.error().message;
  const double beta1 = std::acos(41.0 / (10.0 * std::sqrt(65.0)));
  EXPECT_NEAR(s->q[0], std::atan2(4.0, -7.0) - beta1, 1e-12);
  EXPECT_NEAR(s->q[0] / kDeg, 90.8219, 1e-4);  // not 97.83
  // The printed angles: the elbows are 20.23 m apart, 7.23 m more than l2 + l3 = 13.
  auto fk = fivebar_forward(g, Eigen::Vector2d(97.83 * kDeg, 98.54 * kDeg), 1);
  ASSERT_FALSE(fk);
  EXPECT_EQ(fk.error().code, ErrorCode::unreachable);
  EXPECT_NEAR(fk.error().out_of_reach_m, 7.2336, 1e-3);
}

// The same example read the way eqs (11)/(14) measure distances (from the origin, l0 = 0):
// reachable in all four modes; elbows out is (-35.72 deg, 118.51 deg). The printed angles
// do assemble in this reading, but nowhere near (3, 4).
TEST(FiveBarPaperExamples, Erratum_L5_7_6_X3_Y4_WithL0Is0AllModesAndPrintedAnglesMissTheTarget) {
  const FiveBarGeometry g{0.0, 5.0, 7.0, 6.0, 6.0};
  const Eigen::Vector2d E(3.0, 4.0);
  auto all = fivebar_solve_all(g, {E});
  ASSERT_TRUE(all) << all.error().message;
  ASSERT_EQ(all->size(), 4u);
  for (const auto& s : *all) expect_closes(g, s.q, E, 1e-12);
  const FiveBarSolution* out = find_mode(*all, kElbowsOut);
  ASSERT_NE(out, nullptr);
  EXPECT_NEAR(out->q[0] / kDeg, std::atan2(4.0, 3.0) / kDeg - std::acos(0.02) / kDeg, 1e-10);
  EXPECT_NEAR(out->q[0] / kDeg, -35.7239, 1e-4);
  EXPECT_NEAR(out->q[1] / kDeg, 118.5058, 1e-4);
  auto fk = fivebar_forward_all(g, Eigen::Vector2d(97.83 * kDeg, 98.54 * kDeg));
  ASSERT_TRUE(fk) << fk.error().message;
  for (const auto& s : *fk) EXPECT_GT((s.xy - E).norm(), 1.0) << test::str(s.xy);
}

// The paper's trajectory example moves A(0, 0.25 m) -> B(0.04, 0.29 m) in 5 s but gives no
// link lengths, so its angles (84.4595 deg, 83.0809 deg) cannot be checked. With a project
// geometry and a quintic time law, the IK path is continuous, closes the loop at every
// step, and its rates match finite differences.
TEST(FiveBarPaperExamples, TrajectoryAToBInFiveSecondsRoundTripsWithConsistentRates) {
  const FiveBarGeometry g{0.05, 0.15, 0.25, 0.25, 0.15};
  const Eigen::Vector2d A(0.0, 0.25), B(0.04, 0.29);
  const double T = 5.0, dt = 1e-3;
  auto p = [&](double t, int k) -> Eigen::Vector2d {  // k-th derivative of the path
    const double s = t / T;
    const double pos = 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5);
    const double vel = (30 * s * s - 60 * s * s * s + 30 * std::pow(s, 4)) / T;
    const double acc = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
    return (B - A) * (k == 0 ? pos : (k == 1 ? vel : acc)) + (k == 0 ? A : Eigen::Vector2d::Zero());
  };
  Eigen::Vector2d prev;
  std::vector<FiveBarSolution> path;
  for (int i = 0; i <= 5000; ++i) {
    const double t = i * dt;
    auto s = fivebar_solve(g, {p(t, 0), p(t, 1), p(t, 2)}, kElbowsOut);
    ASSERT_TRUE(s) << "t = " << t << ": " << s.error().message;
    expect_closes(g, s->q, p(t, 0), 1e-12);
    if (i > 0) {
      EXPECT_LT((s->q - prev).cwiseAbs().maxCoeff(), 1e-3);
    }
    prev = s->q;
    path.push_back(*s);
  }
  EXPECT_LT(path.front().qd.norm() + path.back().qd.norm(), 1e-15);
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d fd_v = (path[i + 1].q - path[i - 1].q) / (2 * dt);
    const Eigen::Vector2d fd_a = (path[i + 1].q - 2 * path[i].q + path[i - 1].q) / (dt * dt);
    EXPECT_LT((fd_v - path[i].qd).norm(), 1e-6);
    EXPECT_LT((fd_a - path[i].qdd).norm(), 1e-4);
  }
  std::printf(
      "five-bar A->B with l = (0.05, 0.15, 0.25, 0.25, 0.15): theta at B = (%.4f, %.4f) deg\n",
      path.back().q[0] / kDeg, path.back().q[1] / kDeg);
}

}  // namespace
}  // namespace armstack::kinematics
