// Five-bar closed-chain dynamics: seeded property tests, closed-form limits and a
// brute-force constrained (Lagrange multiplier) formulation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "armstack/kinematics/fivebar.hpp"
#include "armstack/plant/fivebar_dynamics.hpp"

namespace armstack::plant {
namespace {

using kinematics::ErrorCode;
using kinematics::FiveBarGeometry;
using kinematics::Singularity;

constexpr double kPi = std::numbers::pi;

// deploy/robots/fivebar.pbtxt and an asymmetric variant.
constexpr FiveBarGeometry kDeployed{0.05, 0.15, 0.20, 0.20, 0.15};
constexpr FiveBarGeometry kAsymmetric{0.06, 0.14, 0.22, 0.19, 0.16};
// Elbows out, E at the paper's point A(0, 0.25) (deploy config initial position).
const Eigen::Vector2d kHome(0.867457362, 2.274135291);

FiveBarInertial robot(const FiveBarGeometry& g = kDeployed, int kappa = +1,
                      Eigen::Vector2d gravity = Eigen::Vector2d(0.0, -9.81)) {
  FiveBarInertial p;
  p.geometry = g;
  p.kappa = kappa;
  p.m1 = 0.8;
  p.m2 = 0.6;
  p.m3 = 0.7;
  p.m4 = 0.9;
  p.payload_kg = 0.3;
  p.rotor_inertia_1 = 0.01;
  p.rotor_inertia_4 = 0.02;
  p.gravity = gravity;
  return p;
}

Eigen::Vector2d n_of(double t) {
  return {-std::sin(t), std::cos(t)};
}
Eigen::Vector2d e_of(double t) {
  return {std::cos(t), std::sin(t)};
}

// Uniform q until it assembles with a distal |sin| of at least min_measure.
Eigen::Vector2d random_assemblable(std::mt19937_64& rng, const FiveBarInertial& p,
                                   double min_measure = 1e-3) {
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (;;) {
    const Eigen::Vector2d q(u(rng), u(rng));
    auto d = fivebar_dynamics(p, q, Eigen::Vector2d::Zero());
    if (d && d->type2_measure >= min_measure) return q;
  }
}

Eigen::Vector2d random_vector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng)};
}

FiveBarDynamicsTerms terms(const FiveBarInertial& p, const Eigen::Vector2d& q,
                           const Eigen::Vector2d& qd) {
  auto d = fivebar_dynamics(p, q, qd);
  EXPECT_TRUE(d.has_value()) << (d ? "" : d.error().message);
  return *d;
}

TEST(FiveBarDynamics, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937_64 rng(1234);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    const FiveBarInertial p = robot(i % 2 ? kDeployed : kAsymmetric, i % 3 == 0 ? -1 : +1);
    const Eigen::Vector2d q = random_assemblable(rng, p, 1e-4);
    const FiveBarDynamicsTerms d = terms(p, q, Eigen::Vector2d::Zero());
    ASSERT_TRUE(d.M.allFinite());
    ASSERT_EQ(d.M(0, 1), d.M(1, 0));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(d.M);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << q.transpose();
    // The proximal links alone bound M from below: M >= diag(m1 l1^2/3 + J1, ...).
    const double floor = std::min(p.m1 * p.geometry.l1 * p.geometry.l1 / 3.0 + 0.01,
                                  p.m4 * p.geometry.l4 * p.geometry.l4 / 3.0 + 0.02);
    ASSERT_GE(eig.eigenvalues().minCoeff(), floor * (1.0 - 1e-12));
    ++accepted;
  }
  EXPECT_EQ(accepted, 20000);
}

TEST(FiveBarDynamics, PositionsAndPassiveRatesMatchKinematics) {
  std::mt19937_64 rng(17);
  for (int i = 0; i < 3000; ++i) {
    const FiveBarInertial p = robot(i % 2 ? kDeployed : kAsymmetric, i % 2 ? +1 : -1);
    const Eigen::Vector2d q = random_assemblable(rng, p);
    const Eigen::Vector2d qd = random_vector(rng, 2.0);
    const FiveBarDynamicsTerms d = terms(p, q, qd);
    auto fk = kinematics::fivebar_forward(p.geometry, q, p.kappa);
    ASSERT_TRUE(fk.has_value());
    ASSERT_LT((d.end_effector - fk->xy).norm(), 1e-14);
    auto ed = kinematics::fivebar_forward_velocity(p.geometry, q, fk->xy, qd);
    ASSERT_TRUE(ed.has_value());
    const Eigen::Matrix2d P = kinematics::fivebar_elbows(p.geometry, q);
    const double l[2] = {p.geometry.l2, p.geometry.l3};
    const double lp[2] = {p.geometry.l1, p.geometry.l4};
    for (int leg = 0; leg < 2; ++leg) {
      const Eigen::Vector2d r = fk->xy - P.col(leg);
      const Eigen::Vector2d pd = lp[leg] * qd(leg) * n_of(q(leg));
      const Eigen::Vector2d rd = *ed - pd;
      ASSERT_NEAR(d.passive_angles(leg), std::atan2(r.y(), r.x()), 1e-14);
      const double rate = (r.x() * rd.y() - r.y() * rd.x()) / (l[leg] * l[leg]);
      ASSERT_NEAR(d.passive_rates(leg), rate, 1e-9 * (1.0 + std::abs(rate)));
    }
  }
}

TEST(FiveBarDynamics, MassDerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(7);
  const double h = 1e-6;
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const FiveBarInertial p = robot(i % 2 ? kDeployed : kAsymmetric, i % 2 ? +1 : -1);
    const Eigen::Vector2d q = random_assemblable(rng, p, 0.05);
    const FiveBarDynamicsTerms d = terms(p, q, Eigen::Vector2d::Zero());
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(k);
      const Eigen::Matrix2d fd = (terms(p, q + e, Eigen::Vector2d::Zero()).M -
                                  terms(p, q - e, Eigen::Vector2d::Zero()).M) /
                                 (2.0 * h);
      const double err = (d.dM_dq[k] - fd).norm() / (1.0 + d.dM_dq[k].norm());
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-6) << q.transpose();
    }
  }
  std::printf("five-bar dM/dq vs central differences: worst relative %.2e\n", worst);
}

TEST(FiveBarDynamics, MdotMinus2CIsSkewSymmetric) {
  std::mt19937_64 rng(99);
  const double h = 1e-6;
  for (int i = 0; i < 5000; ++i) {
    const FiveBarInertial p = robot(i % 2 ? kDeployed : kAsymmetric, i % 2 ? +1 : -1);
    const Eigen::Vector2d q = random_assemblable(rng, p, 0.01);
    const Eigen::Vector2d qd = random_vector(rng, 3.0);
    const FiveBarDynamicsTerms d = terms(p, q, qd);
    // Chain rule with the exact dM/dq.
    const Eigen::Matrix2d mdot = d.dM_dq[0] * qd(0) + d.dM_dq[1] * qd(1);
    const Eigen::Matrix2d n = mdot - 2.0 * d.C;
    ASSERT_LT((n + n.transpose()).norm(), 1e-12 * (1.0 + mdot.norm())) << q.transpose();
    if (i % 10 != 0) continue;
    // C qd is the Coriolis vector of the Lagrangian: Mdot qd - 1/2 d(qd^T M qd)/dq.
    Eigen::Vector2d dkin;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(k);
      dkin(k) = (*fivebar_kinetic_energy(p, q + e, qd) - *fivebar_kinetic_energy(p, q - e, qd)) /
                (2.0 * h);
    }
    const Eigen::Vector2d cqd = d.C * qd;
    ASSERT_LT((cqd - (mdot * qd - dkin)).norm(), 1e-6 * (1.0 + cqd.norm()));
  }
}

TEST(FiveBarDynamics, GravityIsGradientOfPotential) {
  std::mt19937_64 rng(2024);
  const double h = 1e-6;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d gvec = i % 2 ? Eigen::Vector2d(0.0, -9.81) : Eigen::Vector2d(3.0, -7.5);
    const FiveBarInertial p = robot(i % 3 ? kDeployed : kAsymmetric, i % 2 ? +1 : -1, gvec);
    const Eigen::Vector2d q = random_assemblable(rng, p, 0.01);
    const Eigen::Vector2d g = terms(p, q, Eigen::Vector2d::Zero()).gravity;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(k);
      const double fd =
          (*fivebar_potential_energy(p, q + e) - *fivebar_potential_energy(p, q - e)) / (2.0 * h);
      ASSERT_NEAR(g(k), fd, 1e-7 * (1.0 + std::abs(fd))) << q.transpose();
    }
  }
  // Default: horizontal plane (the paper's V = 0).
  FiveBarInertial flat = robot();
  flat.gravity = FiveBarInertial{}.gravity;
  EXPECT_EQ(terms(flat, kHome, Eigen::Vector2d::Zero()).gravity.norm(), 0.0);
  EXPECT_EQ(*fivebar_potential_energy(flat, kHome), 0.0);
}

TEST(FiveBarDynamics, ProximalMassesOnlyGiveTheClosedForm) {
  // Massless distal links and no payload: two independent pendulums about B1, B4.
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    FiveBarInertial p = robot(kAsymmetric, i % 2 ? +1 : -1);
    p.m2 = p.m3 = p.payload_kg = 0.0;
    const Eigen::Vector2d q = random_assemblable(rng, p);
    const Eigen::Vector2d qd = random_vector(rng, 3.0);
    const FiveBarDynamicsTerms d = terms(p, q, qd);
    const FiveBarGeometry& g = p.geometry;
    EXPECT_NEAR(d.M(0, 0), p.m1 * g.l1 * g.l1 / 3.0 + p.rotor_inertia_1, 1e-15);
    EXPECT_NEAR(d.M(1, 1), p.m4 * g.l4 * g.l4 / 3.0 + p.rotor_inertia_4, 1e-15);
    EXPECT_NEAR(d.M(0, 1), 0.0, 1e-15);
    EXPECT_LT(d.C.norm(), 1e-14);
    EXPECT_NEAR(d.gravity(0), 9.81 * p.m1 * 0.5 * g.l1 * std::cos(q(0)), 1e-14);
    EXPECT_NEAR(d.gravity(1), 9.81 * p.m4 * 0.5 * g.l4 * std::cos(q(1)), 1e-14);
  }
}

TEST(FiveBarDynamics, PayloadOnlyIsTheKinematicJacobianMetric) {
  // A point mass at E alone: M = m J^T J, g = -m J^T gravity, J = A^-1 B
  // (armstack::kinematics' velocity Jacobians, an independent derivation).
  std::mt19937_64 rng(11);
  for (int i = 0; i < 2000; ++i) {
    FiveBarInertial p = robot(i % 2 ? kDeployed : kAsymmetric, i % 2 ? +1 : -1);
    p.m1 = p.m2 = p.m3 = p.m4 = 0.0;
    p.rotor_inertia_1 = p.rotor_inertia_4 = 0.0;
    p.payload_kg = 1.7;
    const Eigen::Vector2d q = random_assemblable(rng, p, 0.02);
    const FiveBarDynamicsTerms d = terms(p, q, Eigen::Vector2d::Zero());
    const auto jac = kinematics::fivebar_jacobians(p.geometry, q, d.end_effector);
    const Eigen::Matrix2d J = jac.A.inverse() * jac.B;
    const Eigen::Matrix2d m = p.payload_kg * J.transpose() * J;
    ASSERT_LT((d.M - m).norm(), 1e-12 * (1.0 + m.norm())) << q.transpose();
    const Eigen::Vector2d g = -p.payload_kg * J.transpose() * p.gravity;
    ASSERT_LT((d.gravity - g).norm(), 1e-11 * (1.0 + g.norm()));
  }
}

// ---- brute force: all four absolute angles, loop closure by Lagrange multipliers ----
// theta = (t1, t2, t3, t4): t2 = phi2 (link l2 from P1), t3 = phi3 (link l3 from P4).
// Chain B1 -> l1 -> l2 -> E carries the payload; chain B4 -> l4 -> l3 is open at E.
// Closure Phi = B1 + l1 e1 + l2 e2 - B4 - l4 e4 - l3 e3 = 0.
struct FullModel {
  Eigen::Matrix4d M;
  Eigen::Vector4d bias;  // velocity products + gravity
  Eigen::Matrix<double, 2, 4> jac;
  Eigen::Vector2d gamma;  // d(Phi_theta)/dt thetadot
};

FullModel full_model(const FiveBarInertial& p, const Eigen::Vector4d& th,
                     const Eigen::Vector4d& thd) {
  const FiveBarGeometry& g = p.geometry;
  const double mp = p.payload_kg;
  const double k12 = (0.5 * p.m2 + mp) * g.l1 * g.l2;
  const double k43 = 0.5 * p.m3 * g.l4 * g.l3;
  FullModel f;
  f.M.setZero();
  f.M(0, 0) = p.m1 * g.l1 * g.l1 / 3.0 + (p.m2 + mp) * g.l1 * g.l1 + p.rotor_inertia_1;
  f.M(1, 1) = p.m2 * g.l2 * g.l2 / 3.0 + mp * g.l2 * g.l2;
  f.M(0, 1) = f.M(1, 0) = k12 * std::cos(th(0) - th(1));
  f.M(3, 3) = p.m4 * g.l4 * g.l4 / 3.0 + p.m3 * g.l4 * g.l4 + p.rotor_inertia_4;
  f.M(2, 2) = p.m3 * g.l3 * g.l3 / 3.0;
  f.M(3, 2) = f.M(2, 3) = k43 * std::cos(th(3) - th(2));
  const double s12 = std::sin(th(0) - th(1)), s43 = std::sin(th(3) - th(2));
  const Eigen::Vector2d G = p.gravity;
  f.bias(0) = k12 * s12 * thd(1) * thd(1) - (0.5 * p.m1 + p.m2 + mp) * g.l1 * G.dot(n_of(th(0)));
  f.bias(1) = -k12 * s12 * thd(0) * thd(0) - (0.5 * p.m2 + mp) * g.l2 * G.dot(n_of(th(1)));
  f.bias(2) = -k43 * s43 * thd(3) * thd(3) - 0.5 * p.m3 * g.l3 * G.dot(n_of(th(2)));
  f.bias(3) = k43 * s43 * thd(2) * thd(2) - (0.5 * p.m4 + p.m3) * g.l4 * G.dot(n_of(th(3)));
  f.jac.col(0) = g.l1 * n_of(th(0));
  f.jac.col(1) = g.l2 * n_of(th(1));
  f.jac.col(2) = -g.l3 * n_of(th(2));
  f.jac.col(3) = -g.l4 * n_of(th(3));
  f.gamma = -g.l1 * thd(0) * thd(0) * e_of(th(0)) - g.l2 * thd(1) * thd(1) * e_of(th(1)) +
            g.l3 * thd(2) * thd(2) * e_of(th(2)) + g.l4 * thd(3) * thd(3) * e_of(th(3));
  return f;
}

TEST(FiveBarDynamics, MatchesConstrainedLagrangeMultiplierFormulation) {
  std::mt19937_64 rng(31337);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d gvec = i % 2 ? Eigen::Vector2d(0.0, -9.81) : Eigen::Vector2d(2.0, -9.0);
    const FiveBarInertial p = robot(i % 2 ? kDeployed : kAsymmetric, i % 4 < 2 ? +1 : -1, gvec);
    const Eigen::Vector2d q = random_assemblable(rng, p, 0.05);
    const Eigen::Vector2d qd = random_vector(rng, 3.0);
    const Eigen::Vector2d tau = random_vector(rng, 2.0);

    // Passive state from the kinematics library and the velocity-level closure.
    auto fk = kinematics::fivebar_forward(p.geometry, q, p.kappa);
    ASSERT_TRUE(fk.has_value());
    const Eigen::Matrix2d P = kinematics::fivebar_elbows(p.geometry, q);
    const Eigen::Vector2d r1 = fk->xy - P.col(0), r4 = fk->xy - P.col(1);
    Eigen::Vector4d th(q(0), std::atan2(r1.y(), r1.x()), std::atan2(r4.y(), r4.x()), q(1));
    Eigen::Vector4d thd(qd(0), 0.0, 0.0, qd(1));
    const FullModel f0 = full_model(p, th, thd);
    Eigen::Matrix2d passive;
    passive << f0.jac.col(1), f0.jac.col(2);
    const Eigen::Vector2d pr =
        passive.fullPivLu().solve(-(f0.jac.col(0) * qd(0) + f0.jac.col(3) * qd(1)));
    thd(1) = pr(0);
    thd(2) = pr(1);

    const FullModel f = full_model(p, th, thd);
    ASSERT_LT((f.jac * thd).norm(), 1e-12);
    Eigen::Matrix<double, 6, 6> kkt = Eigen::Matrix<double, 6, 6>::Zero();
    kkt.topLeftCorner<4, 4>() = f.M;
    kkt.topRightCorner<4, 2>() = f.jac.transpose();
    kkt.bottomLeftCorner<2, 4>() = f.jac;
    Eigen::Matrix<double, 6, 1> rhs;
    rhs.head<4>() = Eigen::Vector4d(tau(0), 0.0, 0.0, tau(1)) - f.bias;
    rhs.tail<2>() = -f.gamma;
    const Eigen::Matrix<double, 6, 1> sol = kkt.fullPivLu().solve(rhs);

    auto qdd = fivebar_forward_dynamics(p, q, qd, tau);
    ASSERT_TRUE(qdd.has_value());
    const Eigen::Vector2d ref(sol(0), sol(3));
    const double err = (*qdd - ref).norm() / (1.0 + ref.norm());
    worst = std::max(worst, err);
    ASSERT_LT(err, 1e-9) << "q " << q.transpose() << " qd " << qd.transpose();
    // Passive rates agree with the reduced model's.
    const FiveBarDynamicsTerms d = terms(p, q, qd);
    ASSERT_LT((d.passive_rates - pr).norm(), 1e-10 * (1.0 + pr.norm()));
    // Kinetic energy of the full model equals the reduced one.
    ASSERT_NEAR(0.5 * thd.dot(f.M * thd), *fivebar_kinetic_energy(p, q, qd),
                1e-12 * (1.0 + 0.5 * thd.dot(f.M * thd)));
  }
  std::printf("five-bar reduced vs Lagrange-multiplier accelerations: worst relative %.2e\n",
              worst);
}

// ---- unforced motion: energy conservation under classic RK4 ----
using State = Eigen::Vector4d;  // (q, qd)

State rhs(const FiveBarInertial& p, const State& x) {
  auto qdd = fivebar_forward_dynamics(p, x.head<2>(), x.tail<2>(), Eigen::Vector2d::Zero());
  EXPECT_TRUE(qdd.has_value()) << (qdd ? "" : qdd.error().message);
  State out;
  out << x.tail<2>(), qdd.value_or(Eigen::Vector2d::Zero());
  return out;
}

double energy(const FiveBarInertial& p, const State& x) {
  return *fivebar_kinetic_energy(p, x.head<2>(), x.tail<2>()) +
         *fivebar_potential_energy(p, x.head<2>());
}

double rk4_energy_drift(const FiveBarInertial& p, State x, double dt, int steps,
                        double* kinetic_scale) {
  const double e0 = energy(p, x);
  double worst = 0.0, tmax = 0.0;
  for (int k = 0; k < steps; ++k) {
    const State k1 = rhs(p, x);
    const State k2 = rhs(p, x + 0.5 * dt * k1);
    const State k3 = rhs(p, x + 0.5 * dt * k2);
    const State k4 = rhs(p, x + dt * k3);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    worst = std::max(worst, std::abs(energy(p, x) - e0));
    tmax = std::max(tmax, *fivebar_kinetic_energy(p, x.head<2>(), x.tail<2>()));
  }
  *kinetic_scale = tmax;
  return worst;
}

TEST(FiveBarDynamics, UnforcedMechanismConservesEnergy) {
  // Horizontal plane, free motion from the home pose.
  {
    FiveBarInertial p = robot();
    p.gravity.setZero();
    State x;
    x << kHome, 1.5, -1.0;
    double scale = 0.0;
    const double drift = rk4_energy_drift(p, x, 1e-4, 10000, &scale);  // 1 s
    std::printf("five-bar free motion (1 s, RK4 1e-4 s): relative energy drift %.2e\n",
                drift / scale);
    EXPECT_LT(drift / scale, 1e-10);
  }
  // Vertical plane, hanging (kappa = -1: E below the elbows), released off equilibrium.
  // Most hanging swings run into the folded type-2 pose (the distal links want to
  // hang parallel): this one keeps |sin| >= 0.014 for 2 s.
  {
    const FiveBarInertial p = robot(kAsymmetric, -1);
    State x;
    x << -1.2, -kPi + 1.5, 0.5, 0.0;
    double scale = 0.0;
    const double drift = rk4_energy_drift(p, x, 1e-4, 20000, &scale);  // 2 s
    std::printf("five-bar hanging pendulum (2 s, RK4 1e-4 s): relative energy drift %.2e\n",
                drift / scale);
    EXPECT_LT(drift / scale, 1e-10);
  }
}

TEST(FiveBarDynamics, SingularAndInvalidConfigurationsAreErrors) {
  const FiveBarInertial p = robot();
  // Elbows too far apart: no assembly (the deployed geometry assembles everywhere
  // but at isolated points: 2 l0 + l1 + l4 = l2 + l3; shorter distal links do not).
  FiveBarInertial short_distal = p;
  short_distal.geometry.l2 = short_distal.geometry.l3 = 0.15;
  auto far =
      fivebar_dynamics(short_distal, Eigen::Vector2d(-0.3, kPi + 0.3), Eigen::Vector2d::Zero());
  ASSERT_FALSE(far.has_value());
  EXPECT_EQ(far.error().code, ErrorCode::unreachable);
  // Fully stretched along x (c = l2 + l3 exactly): type 2.
  auto stretched = fivebar_dynamics(p, Eigen::Vector2d(0.0, kPi), Eigen::Vector2d::Zero());
  ASSERT_FALSE(stretched.has_value());
  EXPECT_EQ(stretched.error().code, ErrorCode::singular);
  EXPECT_EQ(stretched.error().singularity, Singularity::type2);
  // Just off it, but within the tolerance: still reported, never a huge M.
  auto near = fivebar_dynamics(p, Eigen::Vector2d(1e-7, kPi - 1e-7), Eigen::Vector2d::Zero());
  ASSERT_FALSE(near.has_value());
  EXPECT_EQ(near.error().singularity, Singularity::type2);
  // Coinciding elbows (l2 = l3): E undetermined.
  const double y = std::sqrt(0.15 * 0.15 - 0.05 * 0.05);
  auto same = fivebar_dynamics(p, Eigen::Vector2d(std::atan2(y, -0.05), std::atan2(y, 0.05)),
                               Eigen::Vector2d::Zero());
  ASSERT_FALSE(same.has_value());
  EXPECT_EQ(same.error().code, ErrorCode::singular);
  // Inertia grows without bound towards a type-2 curve: with l2 = l3 = 0.18 the
  // symmetric pose (e, pi - e) stretches the distal links at cos e = 13/15, and M ~
  // 1 / distance. (For the deployed geometry the stretched pose is an isolated point
  // that M stays bounded around.)
  FiveBarInertial curve = p;
  curve.geometry.l2 = curve.geometry.l3 = 0.18;
  double previous = 0.0;
  for (double delta : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const double e = std::acos(13.0 / 15.0) + delta;
    auto d = fivebar_dynamics(curve, Eigen::Vector2d(e, kPi - e), Eigen::Vector2d::Zero());
    ASSERT_TRUE(d.has_value()) << delta;
    EXPECT_GT(d->M.norm(), 5.0 * previous) << delta;
    previous = d->M.norm();
  }
  auto beyond = fivebar_dynamics(
      curve, Eigen::Vector2d(std::acos(13.0 / 15.0) - 1e-6, kPi - std::acos(13.0 / 15.0) + 1e-6),
      Eigen::Vector2d::Zero());
  ASSERT_FALSE(beyond.has_value());
  EXPECT_EQ(beyond.error().code, ErrorCode::unreachable);
  // Non-finite input.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fivebar_dynamics(p, Eigen::Vector2d(nan, 0.0), Eigen::Vector2d::Zero()).error().code,
            ErrorCode::invalid_input);
  EXPECT_EQ(fivebar_dynamics(p, kHome, Eigen::Vector2d(0.0, nan)).error().code,
            ErrorCode::invalid_input);
  EXPECT_FALSE(fivebar_potential_energy(p, Eigen::Vector2d(0.0, kPi)).has_value());
  // No mass anywhere: forward dynamics has no answer.
  FiveBarInertial empty;
  empty.geometry = kDeployed;
  auto qdd =
      fivebar_forward_dynamics(empty, kHome, Eigen::Vector2d::Zero(), Eigen::Vector2d(1.0, 0.0));
  ASSERT_FALSE(qdd.has_value());
  EXPECT_EQ(qdd.error().code, ErrorCode::invalid_input);
}

TEST(FiveBarDynamics, ValidateNamesTheField) {
  FiveBarInertial p = robot();
  EXPECT_NO_THROW(validate(p));
  const auto expect_field = [](const FiveBarInertial& bad, const char* field) {
    try {
      validate(bad);
      ADD_FAILURE() << "expected std::invalid_argument for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  p.m3 = -1.0;
  expect_field(p, "m3");
  p = robot();
  p.kappa = 0;
  expect_field(p, "kappa");
  p = robot();
  p.geometry.l2 = 0.0;
  expect_field(p, "geometry");
  p = robot();
  p.type2_tolerance = 0.0;
  expect_field(p, "type2_tolerance");
  p = robot();
  p.gravity.x() = std::numeric_limits<double>::infinity();
  expect_field(p, "gravity");
}

}  // namespace
}  // namespace armstack::plant
