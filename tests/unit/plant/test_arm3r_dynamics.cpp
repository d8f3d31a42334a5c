// 3R arm rigid-body dynamics: seeded property tests.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "armstack/plant/arm3r_dynamics.hpp"

namespace armstack::plant {
namespace {

Arm3RInertial arm(double payload = 0.5, double a1 = 0.0) {
  Arm3RInertial p;
  p.d1 = 0.4;
  p.d2 = 0.35;
  p.d3 = 0.30;
  p.m2 = 2.0;
  p.m3 = 1.2;
  p.payload_kg = payload;
  p.base_inertia_zz = 0.02;
  p.a1 = a1;
  return p;
}

Eigen::Vector3d random_vector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(Arm3RDynamics, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937_64 rng(1234);
  for (int i = 0; i < 20000; ++i) {
    const Arm3RInertial p = arm(i % 3 == 0 ? 0.0 : 0.5, i % 2 == 0 ? 0.0 : 0.05);
    const Eigen::Vector3d q = random_vector(rng, std::numbers::pi);
    const Arm3RDynamicsTerms d = arm3r_dynamics(p, q, Eigen::Vector3d::Zero());
    ASSERT_LT((d.M - d.M.transpose()).norm(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d.M);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << q.transpose();
    ASSERT_TRUE(d.M.allFinite());
  }
}

TEST(Arm3RDynamics, MatchesPlanarDoublePendulumAndKnownPose) {
  // Arm stretched horizontally (phi20 = 0, theta = 0), no payload, a1 = 0:
  // I_zz = Ib + m2 d2^2/3 + m3 (d2^2 + d2 d3 + d3^2/3).
  const Arm3RInertial p = arm(0.0);
  const Arm3RDynamicsTerms d = arm3r_dynamics(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double izz =
      0.02 + 2.0 * 0.35 * 0.35 / 3.0 + 1.2 * (0.35 * 0.35 + 0.35 * 0.30 + 0.30 * 0.30 / 3.0);
  EXPECT_NEAR(d.M(0, 0), izz, 1e-15);
  // Elbow: forearm about the elbow, m3 d3^2 / 3.
  EXPECT_NEAR(d.M(2, 2), 1.2 * 0.09 / 3.0, 1e-15);
  // Whole arm about the shoulder: I_zz minus the base equals M(1,1) when stretched.
  EXPECT_NEAR(d.M(1, 1), izz - 0.02, 1e-15);
  // Gravity: moment of the horizontal links about the shoulder.
  EXPECT_NEAR(d.gravity(1), 9.81 * (2.0 * 0.175 + 1.2 * (0.35 + 0.15)), 1e-12);
  EXPECT_NEAR(d.gravity(2), 9.81 * 1.2 * 0.15, 1e-12);
  EXPECT_EQ(d.gravity(0), 0.0);
  // Pointing straight up: no gravity torque.
  const Arm3RDynamicsTerms up =
      arm3r_dynamics(p, Eigen::Vector3d(0.3, std::numbers::pi / 2, 0.0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(up.gravity.norm(), 0.0, 1e-14);
}

TEST(Arm3RDynamics, MdotMinus2CIsSkewSymmetric) {
  std::mt19937_64 rng(99);
  const double h = 1e-6;
  for (int i = 0; i < 2000; ++i) {
    const Arm3RInertial p = arm(0.5, i % 2 == 0 ? 0.0 : 0.08);
    const Eigen::Vector3d q = random_vector(rng, std::numbers::pi);
    const Eigen::Vector3d qd = random_vector(rng, 3.0);
    const Arm3RDynamicsTerms d = arm3r_dynamics(p, q, qd);
    const Eigen::Matrix3d mdot =
        (arm3r_dynamics(p, q + h * qd, qd).M - arm3r_dynamics(p, q - h * qd, qd).M) / (2.0 * h);
    const Eigen::Matrix3d n = mdot - 2.0 * d.C;
    ASSERT_LT((n + n.transpose()).norm(), 1e-7) << q.transpose();
    // And C qd is the usual Coriolis vector: Mdot qd - 1/2 d(qd^T M qd)/dq.
    Eigen::Vector3d dkin;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(k) = h;
      dkin(k) =
          (arm3r_kinetic_energy(p, q + e, qd) - arm3r_kinetic_energy(p, q - e, qd)) / (2.0 * h);
    }
    ASSERT_LT((d.C * qd - (mdot * qd - dkin)).norm(), 1e-7);
  }
}

TEST(Arm3RDynamics, AnalyticMassDerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(7);
  const double h = 1e-6;
  for (int i = 0; i < 500; ++i) {
    const Arm3RInertial p = arm(0.3, 0.04);
    const Eigen::Vector3d q = random_vector(rng, std::numbers::pi);
    Eigen::Matrix3d d1, d2;
    arm3r_mass_matrix_derivatives(p, q, d1, d2);
    const Eigen::Vector3d e1(0, h, 0), e2(0, 0, h), e0(h, 0, 0);
    const auto m = [&](const Eigen::Vector3d& x) {
      return arm3r_dynamics(p, x, Eigen::Vector3d::Zero()).M;
    };
    ASSERT_LT((d1 - (m(q + e1) - m(q - e1)) / (2 * h)).norm(), 1e-8);
    ASSERT_LT((d2 - (m(q + e2) - m(q - e2)) / (2 * h)).norm(), 1e-8);
    ASSERT_LT(((m(q + e0) - m(q - e0)) / (2 * h)).norm(), 1e-8);
  }
}

TEST(Arm3RDynamics, GravityIsGradientOfPotential) {
  std::mt19937_64 rng(2024);
  const double h = 1e-6;
  for (int i = 0; i < 5000; ++i) {
    const Arm3RInertial p = arm(i % 2 == 0 ? 0.0 : 0.7);
    const Eigen::Vector3d q = random_vector(rng, std::numbers::pi);
    const Eigen::Vector3d g = arm3r_dynamics(p, q, Eigen::Vector3d::Zero()).gravity;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(k) = h;
      const double fd =
          (arm3r_potential_energy(p, q + e) - arm3r_potential_energy(p, q - e)) / (2.0 * h);
      ASSERT_NEAR(g(k), fd, 1e-7);
    }
  }
}

Eigen::Matrix<double, 6, 1> rhs(const Arm3RInertial& p, const Eigen::Matrix<double, 6, 1>& x) {
  Eigen::Matrix<double, 6, 1> out;
  out.head<3>() = x.tail<3>();
  out.tail<3>() = arm3r_forward_dynamics(p, x.head<3>(), x.tail<3>(), Eigen::Vector3d::Zero());
  return out;
}

TEST(Arm3RDynamics, UnforcedArmConservesEnergy) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const Arm3RInertial p = arm(0.5, trial == 2 ? 0.06 : 0.0);
    Eigen::Matrix<double, 6, 1> x;
    x.head<3>() = random_vector(rng, 1.5);
    x.tail<3>() = random_vector(rng, 2.0);
    const auto energy = [&](const Eigen::Matrix<double, 6, 1>& s) {
      return arm3r_kinetic_energy(p, s.head<3>(), s.tail<3>()) +
             arm3r_potential_energy(p, s.head<3>());
    };
    const double e0 = energy(x);
    const double dt = 2e-4;
    double worst = 0.0;
    for (int k = 0; k < 10000; ++k) {  // 2 s, classic RK4
      const auto k1 = rhs(p, x);
      const auto k2 = rhs(p, x + 0.5 * dt * k1);
      const auto k3 = rhs(p, x + 0.5 * dt * k2);
      const auto k4 = rhs(p, x + dt * k3);
      x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      worst = std::max(worst, std::abs(energy(x) - e0));
    }
    const double scale = std::abs(e0) + arm3r_kinetic_energy(p, x.head<3>(), x.tail<3>());
    EXPECT_LT(worst / scale, 1e-8) << "trial " << trial;
  }
}

TEST(Arm3RDynamics, YawMomentumIsConserved) {
  const Arm3RInertial p = arm();
  Eigen::Matrix<double, 6, 1> x;
  x << 0.0, 0.3, -0.8, 1.5, 0.5, -1.0;
  const auto momentum = [&](const Eigen::Matrix<double, 6, 1>& s) {
    return (arm3r_dynamics(p, s.head<3>(), s.tail<3>()).M * s.tail<3>())(0);
  };
  const double l0 = momentum(x);
  const double dt = 2e-4;
  for (int k = 0; k < 5000; ++k) {
    const auto k1 = rhs(p, x);
    const auto k2 = rhs(p, x + 0.5 * dt * k1);
    const auto k3 = rhs(p, x + 0.5 * dt * k2);
    const auto k4 = rhs(p, x + dt * k3);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  EXPECT_NEAR(momentum(x), l0, 1e-9 * std::abs(l0));
}

TEST(Arm3RDynamics, ValidateNamesTheField) {
  Arm3RInertial p = arm();
  EXPECT_NO_THROW(validate(p));
  p.d2 = 0.0;
  try {
    validate(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d2"), std::string::npos);
  }
  p = arm();
  p.m3 = -1.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

}  // namespace
}  // namespace armstack::plant
