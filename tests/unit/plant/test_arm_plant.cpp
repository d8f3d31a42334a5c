// Coupled arm plant: bit-exactness without a load, convergence under step
// halving (open and closed loop), energy balance, agreement with a direct
// high-accuracy integration of the coupled ODE, friction, singularities and the
// per-joint load model.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "armstack/control/joint_controller.hpp"
#include "armstack/kinematics/fivebar.hpp"
#include "armstack/plant/arm_plant.hpp"

namespace armstack::plant {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTick = 1e-3;  // control period, s

// deploy/robots/*.pbtxt drives: the paper's train, motor 4x faster than the joint.
DriveParams deployed_drive() {
  DriveParams p;
  p.j_eq = 0.925;
  p.b_eq = 0.15;
  p.gear_ratio = 0.25;
  p.torque_limit_nm = 30.0;
  return p;
}

Arm3RInertial arm() {
  Arm3RInertial p;
  p.d1 = 0.40;
  p.d2 = 0.35;
  p.d3 = 0.30;
  p.a1 = 0.0;
  p.m2 = 3.0;
  p.m3 = 2.0;
  p.payload_kg = 0.5;
  p.base_inertia_zz = 0.02;
  return p;
}

// deploy/robots/fivebar.pbtxt geometry, the paper's link masses, mounted vertically.
FiveBarInertial fivebar() {
  FiveBarInertial p;
  p.geometry = {0.05, 0.15, 0.20, 0.20, 0.15};
  p.kappa = +1;
  p.m1 = 3.0;
  p.m2 = 2.0;
  p.m3 = 2.5;
  p.m4 = 1.5;
  p.payload_kg = 0.5;
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  return p;
}

std::vector<DriveParams> drives(int n, const DriveParams& p = deployed_drive()) {
  return std::vector<DriveParams>(n, p);
}

// ---- rigid-body inverse dynamics of either robot (M qdd + C qd + g) ----
struct RigidBody {
  Eigen::MatrixXd M;
  Eigen::VectorXd h;  // C qd + g
};

RigidBody rigid_body(const LoadModel& load, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  if (const auto* a = std::get_if<Arm3RInertial>(&load)) {
    const Arm3RDynamicsTerms d = arm3r_dynamics(*a, q, qd);
    return {d.M, d.C * Eigen::Vector3d(qd) + d.gravity};
  }
  auto d = fivebar_dynamics(std::get<FiveBarInertial>(load), q, qd);
  EXPECT_TRUE(d.has_value()) << (d ? "" : d.error().message);
  return {d->M, d->C * Eigen::Vector2d(qd) + d->gravity};
}

// ---- references ----
struct Reference {
  Eigen::VectorXd q, qd, qdd;
};
using ReferenceFn = std::function<Reference(double)>;

// 3R: q0 + a (1 - cos w t) / 2 per joint, starting at rest.
Reference arm_reference(double t) {
  const Eigen::Vector3d q0(0.0, 0.5, -1.0), a(0.8, 0.5, 0.5);
  const Eigen::Vector3d w = 2.0 * kPi * Eigen::Vector3d(0.5, 0.6, 0.6);
  Reference r;
  r.q = r.qd = r.qdd = Eigen::VectorXd::Zero(3);
  for (int j = 0; j < 3; ++j) {
    r.q(j) = q0(j) + 0.5 * a(j) * (1.0 - std::cos(w(j) * t));
    r.qd(j) = 0.5 * a(j) * w(j) * std::sin(w(j) * t);
    r.qdd(j) = 0.5 * a(j) * w(j) * w(j) * std::cos(w(j) * t);
  }
  return r;
}

// Five-bar: the paper's move A(0, 0.25) -> B(0.04, 0.29) on a straight line, quintic
// time law over 1.5 s, then hold; joint references through the elbows-out IK.
Reference fivebar_reference(double t) {
  const Eigen::Vector2d a(0.0, 0.25), b(0.04, 0.29);
  const double T = 1.5;
  const double s = std::clamp(t / T, 0.0, 1.0);
  const double pos = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  const double vel = t < T ? 30.0 * s * s * (1.0 - s) * (1.0 - s) / T : 0.0;
  const double acc = t < T ? 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (T * T) : 0.0;
  kinematics::FiveBarIkRequest req;
  req.position = a + pos * (b - a);
  req.velocity = vel * (b - a);
  req.acceleration = acc * (b - a);
  auto sol = kinematics::fivebar_solve(fivebar().geometry, req, kinematics::kElbowsOut);
  EXPECT_TRUE(sol.has_value());
  return {sol->q, sol->qd, sol->qdd};
}

// Motor torques that make the reference exact for the continuous model:
// T_M = n [ D qdd + (B / n^2) qd + M qdd + C qd + g ] at the reference.
Eigen::VectorXd feedforward(const LoadModel& load, const std::vector<DriveParams>& d,
                            const Reference& r) {
  const RigidBody rb = rigid_body(load, r.q, r.qd);
  const Eigen::VectorXd tw = rb.M * r.qdd + rb.h;
  Eigen::VectorXd cmd(r.q.size());
  for (int j = 0; j < cmd.size(); ++j) {
    const double n = d[j].gear_ratio;
    cmd(j) = n * (d[j].j_eq / (n * n) * r.qdd(j) + d[j].b_eq / (n * n) * r.qd(j) + tw(j));
  }
  return cmd;
}

// ---- simulation harness: one policy call per 1 ms tick, `split` plant steps ----
using Policy = std::function<Eigen::VectorXd(int tick, const ArmPlant&)>;
using PolicyFactory = std::function<Policy()>;

struct Trace {
  std::vector<Eigen::VectorXd> q, qd;
  double peak_command = 0.0;
};

Trace simulate(ArmPlant plant, const Policy& policy, int split, int ticks) {
  Trace tr;
  tr.q.push_back(plant.joint_positions());
  tr.qd.push_back(plant.joint_velocities());
  for (int k = 0; k < ticks; ++k) {
    const Eigen::VectorXd cmd = policy(k, plant);
    tr.peak_command = std::max(tr.peak_command, cmd.cwiseAbs().maxCoeff());
    for (int r = 0; r < split; ++r) {
      const PlantStatus s = plant.step(cmd, CommandMode::torque, kTick / split);
      EXPECT_EQ(s, PlantStatus::ok) << "tick " << k << ": " << plant.last_error();
      if (s != PlantStatus::ok) return tr;
    }
    tr.q.push_back(plant.joint_positions());
    tr.qd.push_back(plant.joint_velocities());
  }
  return tr;
}

double max_difference(const std::vector<Eigen::VectorXd>& a,
                      const std::vector<Eigen::VectorXd>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    worst = std::max(worst, (a[k] - b[k]).cwiseAbs().maxCoeff());
  }
  return worst;
}

ArmPlant make_plant(const LoadModel& load, int substeps, const Reference& start) {
  ArmPlant plant(drives(load_joint_count(load)), load, ArmPlantOptions{substeps});
  EXPECT_EQ(plant.reset(start.q, start.qd), PlantStatus::ok) << plant.last_error();
  return plant;
}

Policy open_loop(const LoadModel& load, const ReferenceFn& ref) {
  const std::vector<DriveParams> d = drives(load_joint_count(load));
  return [=](int k, const ArmPlant&) { return feedforward(load, d, ref((k + 0.5) * kTick)); };
}

// Per-joint PD at 1 kHz (JointController, no integral) plus the computed-torque
// feed-forward of the rigid body at the reference.
PolicyFactory closed_loop(const LoadModel& load, const ReferenceFn& ref) {
  return [=]() -> Policy {
    const int n = load_joint_count(load);
    control::PidGains gains;
    gains.kp = 3330;
    gains.kd = 221;
    gains.derivative_filter_hz = 100;
    gains.output_limit_nm = 30.0;
    const DriveParams d = deployed_drive();
    std::vector<control::JointController> pid(
        n, control::JointController(gains, {d.j_eq, d.b_eq, d.gear_ratio, 0.0}));
    bool first = true;
    return [=](int k, const ArmPlant& plant) mutable {
      const Eigen::VectorXd& q = plant.joint_positions();
      if (first) {
        for (int j = 0; j < n; ++j) pid[j].reset(q(j));
        first = false;
      }
      const Reference r = ref(k * kTick);
      const RigidBody rb = rigid_body(load, r.q, r.qd);
      const Eigen::VectorXd tw = rb.M * r.qdd + rb.h;
      Eigen::VectorXd cmd(n);
      for (int j = 0; j < n; ++j) {
        cmd(j) = pid[j].update({r.q(j), r.qd(j), r.qdd(j)}, q(j), kTick, tw(j)).command_nm;
      }
      return cmd;
    };
  };
}

// Four runs with the commands on the same 1 ms hold: (dt, substeps) = A (1 ms, 4),
// B (1 ms, 8), C (0.5 ms, 4), D (0.5 ms, 8); sub-step h = 1/4, 1/8, 1/8, 1/16 ms.
struct Halving {
  double substeps;  // |A - B|: substeps 4 -> 8 at 1 ms
  double dt;        // |A - C|: dt 1 -> 0.5 ms at 4 substeps
  double same_h;    // |B - C|: the same sub-steps grouped differently
  double next;      // |B - D|: the next halving (second order: ~ |A - B| / 4)
};

Halving halving(const LoadModel& load, const ReferenceFn& ref, const PolicyFactory& make, int ticks,
                const char* label) {
  const Reference r0 = ref(0.0);
  const Trace a = simulate(make_plant(load, 4, r0), make(), 1, ticks);
  const Trace b = simulate(make_plant(load, 8, r0), make(), 1, ticks);
  const Trace c = simulate(make_plant(load, 4, r0), make(), 2, ticks);
  const Trace d = simulate(make_plant(load, 8, r0), make(), 2, ticks);
  const Halving h{max_difference(a.q, b.q), max_difference(a.q, c.q), max_difference(b.q, c.q),
                  max_difference(b.q, d.q)};
  double excursion = 0.0;
  for (const auto& q : a.q) excursion = std::max(excursion, (q - a.q[0]).cwiseAbs().maxCoeff());
  std::printf(
      "%s, %d ms (excursion %.3f rad, peak |T_M| %.1f N m): max |dq| substeps 4->8 %.3e rad, "
      "dt 1->0.5 ms %.3e rad, same h regrouped %.1e rad, next halving %.3e rad (ratio %.2f)\n",
      label, ticks, excursion, a.peak_command, h.substeps, h.dt, h.same_h, h.next,
      h.substeps / h.next);
  return h;
}

void expect_converged(const Halving& h) {
  EXPECT_LT(h.substeps, 1e-6);
  EXPECT_LT(h.dt, 1e-6);
  EXPECT_LT(h.same_h, 1e-12);
  // Second order: the next halving shrinks the difference about 4x.
  EXPECT_GT(h.substeps / h.next, 3.0);
  EXPECT_LT(h.substeps / h.next, 5.0);
}

// ---- tests ----

TEST(ArmPlant, NoLoadEqualsIndependentDrivesBitForBit) {
  std::vector<DriveParams> params = drives(3);
  params[0].coulomb_friction_nm = 0.3;
  params[0].backlash_rad = 0.002;
  params[0].encoder_counts_per_rev = 4096;
  params[0].noise_stddev_rad = 1e-4;
  params[0].noise_seed = 7;
  params[1].motor = {0.5, 0.5, 1.2, 24.0};
  params[1].torque_limit_nm = 6.0;
  params[2].coulomb_friction_nm = 1.0;
  params[2].velocity_noise_stddev_rad_per_s = 1e-3;
  for (CommandMode mode : {CommandMode::torque, CommandMode::voltage}) {
    if (mode == CommandMode::voltage) {
      for (auto& p : params) p.motor = {0.5, 0.5, 1.2, 24.0};
    }
    ArmPlant plant(params);
    std::vector<Drive> ref;
    for (const auto& p : params) ref.emplace_back(p);
    const Eigen::Vector3d q0(0.1, -0.2, 0.3);
    ASSERT_EQ(plant.reset(q0), PlantStatus::ok);
    for (int j = 0; j < 3; ++j) ref[j].reset(q0(j));
    for (int k = 0; k < 3000; ++k) {
      const double t = k * kTick;
      const Eigen::Vector3d cmd(3.0 * std::sin(3.0 * t), 8.0 * std::cos(2.0 * t) - 1.0,
                                k % 700 < 350 ? 2.5 : -0.5);
      ASSERT_TRUE(advanced(plant.step(cmd, mode, kTick)));
      for (int j = 0; j < 3; ++j) {
        ASSERT_TRUE(advanced(ref[j].step(cmd(j), mode, 0.0, kTick)));
        const DriveState& a = plant.drive(j).state();
        const DriveState& b = ref[j].state();
        ASSERT_EQ(a.motor_position, b.motor_position);
        ASSERT_EQ(a.motor_velocity, b.motor_velocity);
        ASSERT_EQ(a.joint_position, b.joint_position);
        ASSERT_EQ(a.joint_velocity, b.joint_velocity);
        ASSERT_EQ(a.motor_torque, b.motor_torque);
        ASSERT_EQ(plant.joint_positions()(j), b.joint_position);
        ASSERT_EQ(plant.motor_torques()(j), b.motor_torque);
        ASSERT_EQ(plant.load_torques()(j), 0.0);
        const DriveMeasurement ma = plant.measure(j), mb = ref[j].measure();
        ASSERT_EQ(ma.joint_position, mb.joint_position);
        ASSERT_EQ(ma.joint_velocity, mb.joint_velocity);
      }
    }
  }
}

TEST(ArmPlant, Arm3ROpenLoopHalvingConverges) {
  const LoadModel load = arm();
  expect_converged(halving(
      load, arm_reference, [&] { return open_loop(load, arm_reference); }, 2000, "3R open loop"));
}

TEST(ArmPlant, Arm3RClosedLoopHalvingConverges) {
  const LoadModel load = arm();
  expect_converged(halving(load, arm_reference, closed_loop(load, arm_reference), 2000,
                           "3R closed loop (PD 1 kHz)"));
}

TEST(ArmPlant, FiveBarOpenAndClosedLoopHalvingConverges) {
  const LoadModel load = fivebar();
  expect_converged(halving(
      load, fivebar_reference, [&] { return open_loop(load, fivebar_reference); }, 2000,
      "five-bar open loop"));
  expect_converged(halving(load, fivebar_reference, closed_loop(load, fivebar_reference), 2000,
                           "five-bar closed loop (PD 1 kHz)"));
}

// Direct integration of (D + M) qdd = T_M / n - (B / n^2) qd - C qd - g (no
// friction, no backlash) with classic RK4 at 10 us, commands on the 1 ms ZOH.
std::vector<Eigen::VectorXd> direct_reference(const LoadModel& load, const Policy& policy,
                                              const Reference& start, int ticks) {
  const int n = load_joint_count(load);
  const DriveParams d = deployed_drive();
  const double gear = d.gear_ratio;
  const double dj = d.j_eq / (gear * gear), bj = d.b_eq / (gear * gear);
  Eigen::VectorXd x(2 * n);
  x << start.q, start.qd;
  // The policy only reads joint positions of a plant; feed it through a shadow plant.
  ArmPlant shadow(drives(n), load);
  std::vector<Eigen::VectorXd> out{start.q};
  for (int k = 0; k < ticks; ++k) {
    EXPECT_EQ(shadow.reset(x.head(n), x.tail(n)), PlantStatus::ok);
    const Eigen::VectorXd cmd = policy(k, shadow);
    const auto f = [&](const Eigen::VectorXd& s) {
      const RigidBody rb = rigid_body(load, s.head(n), s.tail(n));
      Eigen::MatrixXd a = rb.M;
      a.diagonal().array() += dj;
      const Eigen::VectorXd rhs = cmd.cwiseMax(-30.0).cwiseMin(30.0) / gear - bj * s.tail(n) - rb.h;
      Eigen::VectorXd ds(2 * n);
      ds << s.tail(n), a.llt().solve(rhs);
      return ds;
    };
    const int sub = 100;
    const double h = kTick / sub;
    for (int i = 0; i < sub; ++i) {
      const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                            k4 = f(x + h * k3);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    out.push_back(x.head(n));
  }
  return out;
}

TEST(ArmPlant, MatchesDirectIntegrationOfTheCoupledSystem) {
  for (int robot = 0; robot < 2; ++robot) {
    const LoadModel load = robot == 0 ? LoadModel(arm()) : LoadModel(fivebar());
    const ReferenceFn ref =
        robot == 0 ? ReferenceFn(arm_reference) : ReferenceFn(fivebar_reference);
    const int ticks = 1000;
    const Policy policy = open_loop(load, ref);
    const Trace plant = simulate(make_plant(load, 4, ref(0.0)), policy, 1, ticks);
    const std::vector<Eigen::VectorXd> direct = direct_reference(load, policy, ref(0.0), ticks);
    const double diff = max_difference(plant.q, direct);
    std::printf(
        "%s: ArmPlant (1 ms, 4 substeps) vs RK4 10 us of the coupled ODE over 1 s: %.3e rad\n",
        robot == 0 ? "3R" : "five-bar", diff);
    EXPECT_LT(diff, 1e-7);
  }
}

TEST(ArmPlant, EnergyBalanceWithoutFriction) {
  for (int robot = 0; robot < 2; ++robot) {
    for (double b_eq : {0.0, 0.15}) {
      const LoadModel load = robot == 0 ? LoadModel(arm()) : LoadModel(fivebar());
      const ReferenceFn ref =
          robot == 0 ? ReferenceFn(arm_reference) : ReferenceFn(fivebar_reference);
      const int n = load_joint_count(load);
      DriveParams dp = deployed_drive();
      dp.b_eq = b_eq;
      ArmPlant plant(drives(n, dp), load);
      ASSERT_EQ(plant.reset(ref(0.0).q, ref(0.0).qd), PlantStatus::ok);
      const Policy policy = open_loop(load, ref);
      const auto energy = [&] {
        return plant.load_kinetic_energy() + plant.load_potential_energy() +
               plant.drive_kinetic_energy();
      };
      const double e0 = energy();
      double work = 0.0, dissipated = 0.0, worst = 0.0, scale = 0.0;
      // Dissipation B w^2 by Simpson's rule on 4 plant steps per tick.
      for (int k = 0; k < 2000; ++k) {
        const Eigen::VectorXd cmd = policy(k, plant);
        const int split = 4;
        Eigen::VectorXd w_prev(n);
        for (int j = 0; j < n; ++j) w_prev(j) = plant.drive(j).state().motor_velocity;
        for (int r = 0; r < split; r += 2) {
          Eigen::VectorXd w[3];
          w[0] = w_prev;
          for (int s = 1; s <= 2; ++s) {
            Eigen::VectorXd x0(n);
            for (int j = 0; j < n; ++j) x0(j) = plant.drive(j).state().motor_position;
            ASSERT_EQ(plant.step(cmd, CommandMode::torque, kTick / split), PlantStatus::ok);
            w[s].resize(n);
            for (int j = 0; j < n; ++j) {
              const Drive& d = plant.drive(j);
              w[s](j) = d.state().motor_velocity;
              work += d.state().motor_torque * (d.state().motor_position - x0(j));
            }
          }
          const double hs = kTick / split;
          dissipated += b_eq * hs / 3.0 *
                        (w[0].squaredNorm() + 4.0 * w[1].squaredNorm() + w[2].squaredNorm());
          w_prev = w[2];
        }
        const double err = energy() - e0 - (work - dissipated);
        worst = std::max(worst, std::abs(err));
        scale = std::max({scale, std::abs(work), std::abs(energy() - e0)});
      }
      std::printf(
          "%s energy balance, B_eq %.2f, 2 s: max |dE - (W_in - W_diss)| = %.3e J of %.3e J "
          "(relative %.2e)\n",
          robot == 0 ? "3R" : "five-bar", b_eq, worst, scale, worst / scale);
      EXPECT_LT(worst / scale, b_eq == 0.0 ? 1e-8 : 1e-6);
    }
  }
}

TEST(ArmPlant, CoulombFrictionHoldsTheArmAndTheYawStaysStuck) {
  // Friction (40 N m at the joint) above every gravity torque: nothing moves.
  {
    DriveParams dp = deployed_drive();
    dp.coulomb_friction_nm = 10.0;
    ArmPlant plant(drives(3, dp), arm());
    const Eigen::Vector3d q0(0.2, 0.5, -1.0);
    ASSERT_EQ(plant.reset(q0), PlantStatus::ok);
    const Eigen::Vector3d g = arm3r_dynamics(arm(), q0, Eigen::Vector3d::Zero()).gravity;
    for (int k = 0; k < 500; ++k) {
      ASSERT_EQ(plant.step(Eigen::Vector3d::Zero(), CommandMode::torque, kTick), PlantStatus::ok);
    }
    EXPECT_EQ(plant.joint_positions(), Eigen::VectorXd(q0));
    EXPECT_EQ(plant.joint_velocities().norm(), 0.0);
    EXPECT_LT((plant.load_torques() - g).norm(), 1e-12);
  }
  // Friction (8 N m) below the shoulder's gravity torque: the shoulder falls; the
  // yaw, with no gravity and no coupling from rest, stays exactly where it was.
  {
    DriveParams dp = deployed_drive();
    dp.coulomb_friction_nm = 2.0;
    ArmPlant plant(drives(3, dp), arm());
    const Eigen::Vector3d q0(0.2, 0.5, -1.0);
    ASSERT_EQ(plant.reset(q0), PlantStatus::ok);
    const auto energy = [&] {
      return plant.load_kinetic_energy() + plant.load_potential_energy() +
             plant.drive_kinetic_energy();
    };
    double previous = energy();
    for (int k = 0; k < 500; ++k) {
      ASSERT_EQ(plant.step(Eigen::Vector3d::Zero(), CommandMode::torque, kTick), PlantStatus::ok);
      // Unforced with friction: the energy never increases.
      ASSERT_LE(energy(), previous + 1e-9) << k;
      previous = energy();
    }
    EXPECT_EQ(plant.joint_positions()(0), 0.2);
    EXPECT_EQ(plant.joint_velocities()(0), 0.0);
    EXPECT_LT(plant.joint_positions()(1), 0.5 - 0.01);
  }
}

TEST(ArmPlant, ClosedLoopWithFrictionAndBacklashTracks) {
  // Coulomb friction and gear backlash on every joint of the coupled 3R plant,
  // PD at 1 kHz with the computed-torque feed-forward.
  DriveParams dp = deployed_drive();
  dp.coulomb_friction_nm = 0.5;
  dp.backlash_rad = 1e-3;
  const LoadModel load = arm();
  ArmPlant plant(drives(3, dp), load);
  ASSERT_EQ(plant.reset(arm_reference(0.0).q), PlantStatus::ok);
  Policy policy = closed_loop(load, arm_reference)();
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd cmd = policy(k, plant);
    ASSERT_TRUE(advanced(plant.step(cmd, CommandMode::torque, kTick))) << plant.last_error();
    worst = std::max(
        worst, (plant.joint_positions() - arm_reference((k + 1) * kTick).q).cwiseAbs().maxCoeff());
  }
  std::printf(
      "3R closed loop with friction 0.5 N m and backlash 1 mrad: max tracking error %.2e rad\n",
      worst);
  EXPECT_LT(worst, 5e-3);
}

TEST(ArmPlant, FiveBarSingularityIsAnErrorAndLeavesTheStateUnchanged) {
  // Distal links shorter than 2 l0 + l1 + l4 (0.36 < 0.40): the stretched type-2
  // poses form a curve. A plant should stop well before the singularity, where M
  // ~ 1 / |sin|^2 makes the load stiff: type2_tolerance 0.05.
  FiveBarInertial p = fivebar();
  p.geometry.l2 = p.geometry.l3 = 0.18;
  p.gravity.setZero();
  p.type2_tolerance = 0.05;
  ArmPlant plant(drives(2), p);
  // No assembly: the elbows are too far apart.
  EXPECT_EQ(plant.reset(Eigen::Vector2d(0.3, kPi - 0.3)), PlantStatus::load_error);
  EXPECT_NE(plant.last_error().find("no assembly"), std::string::npos) << plant.last_error();
  // Run the elbows apart towards the stretched pose.
  ASSERT_EQ(plant.reset(Eigen::Vector2d(0.8, kPi - 0.8), Eigen::Vector2d(-2.0, 2.0)),
            PlantStatus::ok);
  PlantStatus s = PlantStatus::ok;
  int k = 0;
  for (; k < 1000 && s == PlantStatus::ok; ++k) {
    const Eigen::VectorXd before = plant.joint_positions();
    const Eigen::VectorXd before_v = plant.joint_velocities();
    s = plant.step(Eigen::Vector2d(-2.0, 2.0), CommandMode::torque, kTick);
    if (s != PlantStatus::ok) {
      EXPECT_EQ(plant.joint_positions(), before);
      EXPECT_EQ(plant.joint_velocities(), before_v);
    }
  }
  EXPECT_EQ(s, PlantStatus::load_error);
  EXPECT_NE(plant.last_error().find("type-2"), std::string::npos) << plant.last_error();
  std::printf("five-bar run into the stretched pose: load_error after %d ms: %s\n", k,
              plant.last_error().c_str());
  // Still usable: step away.
  EXPECT_EQ(plant.reset(Eigen::Vector2d(0.8, kPi - 0.8)), PlantStatus::ok);
  EXPECT_TRUE(advanced(plant.step(Eigen::Vector2d::Zero(), CommandMode::torque, kTick)));
}

TEST(ArmPlant, RejectsBadParametersAndInputs) {
  EXPECT_THROW(ArmPlant(drives(2), arm()), std::invalid_argument);
  EXPECT_THROW(ArmPlant(drives(3), fivebar()), std::invalid_argument);
  EXPECT_THROW(ArmPlant(drives(3), arm(), ArmPlantOptions{0}), std::invalid_argument);
  EXPECT_THROW(ArmPlant(std::vector<DriveParams>{}), std::invalid_argument);
  Arm3RInertial bad = arm();
  bad.d2 = -1.0;
  EXPECT_THROW(ArmPlant(drives(3), bad), std::invalid_argument);
  DriveParams bad_drive = deployed_drive();
  bad_drive.j_eq = 0.0;
  EXPECT_THROW(ArmPlant(drives(3, bad_drive), arm()), std::invalid_argument);

  ArmPlant plant(drives(3), arm());
  ASSERT_EQ(plant.reset(Eigen::Vector3d(0.0, 0.5, -1.0)), PlantStatus::ok);
  const Eigen::VectorXd q = plant.joint_positions();
  EXPECT_EQ(plant.step(Eigen::Vector2d::Zero(), CommandMode::torque, kTick),
            PlantStatus::invalid_input);
  EXPECT_EQ(plant.step(Eigen::Vector3d(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0),
                       CommandMode::torque, kTick),
            PlantStatus::invalid_input);
  EXPECT_EQ(plant.step(Eigen::Vector3d::Zero(), CommandMode::torque, 0.0), PlantStatus::invalid_dt);
  EXPECT_EQ(plant.step(Eigen::Vector3d::Zero(), CommandMode::voltage, kTick),
            PlantStatus::mode_unavailable);
  EXPECT_EQ(plant.reset(Eigen::Vector2d::Zero()), PlantStatus::invalid_input);
  EXPECT_EQ(plant.joint_positions(), q);
  // Saturation is reported.
  EXPECT_EQ(plant.step(Eigen::Vector3d(0.0, 50.0, 0.0), CommandMode::torque, kTick),
            PlantStatus::saturated);
  EXPECT_EQ(plant.joint_status()[1], StepStatus::saturated);
  EXPECT_EQ(plant.joint_status()[0], StepStatus::ok);
}

TEST(JointLoadModel, ExactAccelerationsReproduceThePlantLoad) {
  for (int robot = 0; robot < 2; ++robot) {
    const LoadModel load = robot == 0 ? LoadModel(arm()) : LoadModel(fivebar());
    const ReferenceFn ref =
        robot == 0 ? ReferenceFn(arm_reference) : ReferenceFn(fivebar_reference);
    const int n = load_joint_count(load);
    ArmPlant plant = make_plant(load, 4, ref(0.0));
    std::vector<JointLoadModel> models;
    for (int j = 0; j < n; ++j) models.emplace_back(load, j);
    const Policy policy = open_loop(load, ref);
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
      const Eigen::VectorXd cmd = policy(k, plant);
      ASSERT_EQ(plant.step(cmd, CommandMode::torque, kTick), PlantStatus::ok);
      for (int j = 0; j < n; ++j) {
        auto full = models[j].load_torque(plant.joint_positions(), plant.joint_velocities(),
                                          plant.joint_accelerations());
        auto own = models[j].load_torque(plant.joint_positions(), plant.joint_velocities(),
                                         plant.joint_accelerations(), plant.drive(j), cmd(j),
                                         CommandMode::torque);
        ASSERT_TRUE(full.has_value() && own.has_value());
        const double tw = plant.load_torques()(j);
        worst = std::max({worst, std::abs(*full - tw), std::abs(*own - tw)});
      }
    }
    EXPECT_LT(worst, 1e-11);
  }
  EXPECT_THROW(JointLoadModel(arm(), 3), std::invalid_argument);
  EXPECT_THROW(JointLoadModel(fivebar(), -1), std::invalid_argument);
}

TEST(JointLoadModel, DistributedJointsTrackTheCoupledPlant) {
  // One Drive per "process", exchanging (q, qd) every 1 ms; each holds its load
  // torque for the tick, computed from the others' latest state and acceleration
  // estimate (backward velocity difference, or zero).
  const LoadModel load = arm();
  const int n = 3, ticks = 2000;
  const Policy policy = open_loop(load, arm_reference);
  const Reference r0 = arm_reference(0.0);
  const Trace coupled = simulate(make_plant(load, 4, r0), policy, 1, ticks);
  ArmPlant shadow(drives(n), load);  // only to hand the policy its (unused) plant
  for (int estimate = 0; estimate < 2; ++estimate) {
    std::vector<Drive> joint;
    std::vector<JointLoadModel> model;
    for (int j = 0; j < n; ++j) {
      joint.emplace_back(deployed_drive());
      joint.back().reset(r0.q(j), r0.qd(j));
      model.emplace_back(load, j);
    }
    Eigen::VectorXd q = r0.q, qd = r0.qd, qd_prev = r0.qd;
    std::vector<Eigen::VectorXd> trace{q};
    for (int k = 0; k < ticks; ++k) {
      const Eigen::VectorXd cmd = policy(k, shadow);
      const Eigen::VectorXd qdd_est =
          estimate == 0 ? Eigen::VectorXd((qd - qd_prev) / kTick) : Eigen::VectorXd::Zero(n);
      for (int j = 0; j < n; ++j) {
        auto tw = model[j].load_torque(q, qd, qdd_est, joint[j], cmd(j), CommandMode::torque);
        ASSERT_TRUE(tw.has_value());
        ASSERT_TRUE(advanced(joint[j].step(cmd(j), CommandMode::torque, *tw, kTick)));
      }
      qd_prev = qd;
      for (int j = 0; j < n; ++j) {
        q(j) = joint[j].state().joint_position;
        qd(j) = joint[j].state().joint_velocity;
      }
      trace.push_back(q);
    }
    const double diff = max_difference(trace, coupled.q);
    std::printf(
        "3R distributed joints (%s acceleration estimate) vs coupled plant, 2 s: %.3e rad\n",
        estimate == 0 ? "velocity-difference" : "zero", diff);
    EXPECT_LT(diff, estimate == 0 ? 1e-3 : 1e-2);
  }
}

}  // namespace
}  // namespace armstack::plant
