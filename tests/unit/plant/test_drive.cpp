// Geared drive model vs closed forms (EQUATIONS.md section 3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "armstack/plant/drive.hpp"

namespace armstack::plant {
namespace {

// The paper's example (Al-azzawi 2.4): J1 0.8, B1 0.1, J2 0.5, B2 0.2, N1 20,
// N2 40, T_M = 5 N m, T_w = 1 N m.
constexpr GearTrain kPaperTrain{0.8, 0.1, 0.5, 0.2, 20.0, 40.0};

DriveParams paper_params() {
  const ReflectedDrive r = reflect_to_motor(kPaperTrain);
  DriveParams p;
  p.j_eq = r.j_eq;
  p.b_eq = r.b_eq;
  p.gear_ratio = r.gear_ratio;
  return p;
}

TEST(DrivePaperExample, ReflectedParameters) {
  const ReflectedDrive r = reflect_to_motor(kPaperTrain);
  EXPECT_DOUBLE_EQ(r.gear_ratio, 0.5);
  EXPECT_DOUBLE_EQ(r.j_eq, 0.925);
  EXPECT_DOUBLE_EQ(r.b_eq, 0.15);
  EXPECT_DOUBLE_EQ(r.gear_ratio * 1.0, 0.5);  // T_weq = n T_w
  // Steady state of eq 41: (T_M - T_weq) / B_eq.
  EXPECT_NEAR((5.0 - 0.5) / r.b_eq, 30.0, 1e-12);
  EXPECT_NEAR(r.j_eq / r.b_eq, 6.1666666666666667, 1e-12);
}

TEST(DrivePaperExample, StepResponseMatchesClosedForm) {
  Drive drive(paper_params());
  const double t_m = 5.0, t_w = 1.0, dt = 0.01;
  const double tau = 0.925 / 0.15, w_ss = 30.0;
  double max_err_w = 0.0, max_err_x = 0.0;
  for (int k = 1; k <= 6000; ++k) {  // 60 s, ~10 time constants
    ASSERT_EQ(drive.step(t_m, CommandMode::torque, t_w, dt), StepStatus::ok);
    const double t = k * dt;
    const double w = w_ss * (1.0 - std::exp(-t / tau));
    const double x = w_ss * (t - tau * (1.0 - std::exp(-t / tau)));
    max_err_w = std::max(max_err_w, std::abs(drive.state().motor_velocity - w));
    max_err_x = std::max(max_err_x, std::abs(drive.state().motor_position - x));
    EXPECT_NEAR(drive.state().joint_position, 0.5 * drive.state().motor_position, 1e-12);
    EXPECT_NEAR(drive.state().joint_velocity, 0.5 * drive.state().motor_velocity, 1e-12);
  }
  EXPECT_LT(max_err_w, 1e-11);
  EXPECT_LT(max_err_x, 1e-9);
  EXPECT_NEAR(drive.state().motor_velocity, 30.0 * (1.0 - std::exp(-60.0 / tau)), 1e-11);

  // Time constant: 63.2 % of the final speed at t = J/B = 6.1667 s.
  Drive d2(paper_params());
  const double h = tau / 1000.0;
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(advanced(d2.step(t_m, CommandMode::torque, t_w, h)));
  EXPECT_NEAR(d2.state().motor_velocity, 30.0 * (1.0 - std::exp(-1.0)), 1e-10);  // 18.964 rad/s
  EXPECT_NEAR(d2.state().motor_torque, 5.0, 0.0);
}

TEST(DriveGear, JointIsNTimesMotorAndTorqueIsMultiplied) {
  DriveParams p;
  p.j_eq = 2e-3;
  p.b_eq = 1e-3;
  p.gear_ratio = 0.25;  // motor turns 4x faster than the joint
  Drive drive(p);
  drive.reset(0.3);
  EXPECT_DOUBLE_EQ(drive.state().motor_position, 1.2);
  for (int k = 0; k < 500; ++k)
    ASSERT_TRUE(advanced(drive.step(0.1, CommandMode::torque, 0.0, 1e-3)));
  EXPECT_NEAR(drive.state().joint_position, 0.25 * drive.state().motor_position, 1e-14);
  EXPECT_NEAR(drive.state().joint_velocity, 0.25 * drive.state().motor_velocity, 1e-14);

  // A joint load of 2 N m is held by 0.5 N m at the motor (torque x 1/n).
  Drive hold(p);
  hold.reset(1.0);
  for (int k = 0; k < 1000; ++k)
    ASSERT_TRUE(advanced(hold.step(0.5, CommandMode::torque, 2.0, 1e-3)));
  EXPECT_NEAR(hold.state().joint_position, 1.0, 1e-14);
  EXPECT_EQ(hold.state().joint_velocity, 0.0);
  // 0.6 N m at the motor against 2 N m at the joint: net 0.1 N m accelerates
  // the motor at 0.1 / J_eq from rest.
  Drive move(p);
  ASSERT_TRUE(advanced(move.step(0.6, CommandMode::torque, 2.0, 1e-6)));
  EXPECT_NEAR(move.state().motor_velocity / 1e-6, 0.1 / 2e-3, 1e-3);
}

TEST(DriveSaturation, TorqueLimitClampsAndReports) {
  DriveParams p;
  p.j_eq = 0.01;
  p.b_eq = 0.02;
  p.gear_ratio = 0.1;
  p.torque_limit_nm = 2.0;
  Drive sat(p), ref(p);
  for (int k = 0; k < 200; ++k) {
    EXPECT_EQ(sat.step(100.0, CommandMode::torque, 0.0, 1e-3), StepStatus::saturated);
    EXPECT_EQ(ref.step(2.0, CommandMode::torque, 0.0, 1e-3), StepStatus::ok);
  }
  EXPECT_EQ(sat.state().motor_torque, 2.0);
  EXPECT_EQ(sat.state().motor_position, ref.state().motor_position);
  EXPECT_EQ(sat.step(-50.0, CommandMode::torque, 0.0, 1e-3), StepStatus::saturated);
  EXPECT_EQ(sat.state().motor_torque, -2.0);
}

// Coarse-grid command profile; the fine run holds each value for 2 substeps so
// the input is identical, and the samples are compared at coarse instants.
double max_halving_difference(const DriveParams& p, CommandMode mode, double amplitude) {
  const double dt = 2e-3;
  const int steps = 2000;  // 4 s
  Drive coarse(p), fine(p);
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const double u = amplitude * (std::sin(2.0 * std::numbers::pi * 1.3 * t) +
                                  0.4 * std::sin(2.0 * std::numbers::pi * 5.1 * t));
    const double load = 0.05 * std::cos(2.0 * std::numbers::pi * 0.7 * t);
    EXPECT_TRUE(advanced(coarse.step(u, mode, load, dt)));
    EXPECT_TRUE(advanced(fine.step(u, mode, load, dt / 2)));
    EXPECT_TRUE(advanced(fine.step(u, mode, load, dt / 2)));
    worst = std::max(worst, std::abs(coarse.state().joint_position - fine.state().joint_position));
    worst = std::max(worst, std::abs(coarse.state().motor_position - fine.state().motor_position) *
                                p.gear_ratio);
  }
  return worst;
}

DriveParams typical_params() {
  DriveParams p;
  p.j_eq = 1e-3;
  p.b_eq = 2e-3;
  p.gear_ratio = 0.25;
  return p;
}

TEST(DriveIntegration, HalvingDtViscousOnly) {
  EXPECT_LT(max_halving_difference(typical_params(), CommandMode::torque, 0.05), 1e-12);
}

TEST(DriveIntegration, HalvingDtWithCoulombBacklashAndSaturation) {
  DriveParams p = typical_params();
  p.coulomb_friction_nm = 0.02;  // sticks during parts of the profile
  p.backlash_rad = 0.01;
  p.torque_limit_nm = 0.06;
  EXPECT_LT(max_halving_difference(p, CommandMode::torque, 0.05), 1e-12);

  p.b_eq = 0.0;  // no viscous term at all
  EXPECT_LT(max_halving_difference(p, CommandMode::torque, 0.05), 1e-12);
}

TEST(DriveIntegration, HalvingDtVoltageModeWithCurrentLimit) {
  DriveParams p = typical_params();
  p.coulomb_friction_nm = 0.005;
  p.backlash_rad = 0.005;
  p.torque_limit_nm = 0.05;
  p.motor = {0.05, 0.05, 1.5, 24.0};
  EXPECT_LT(max_halving_difference(p, CommandMode::voltage, 12.0), 1e-12);
}

// Independent brute-force reference: explicit Euler at 1 us with a Karnopp
// stick band and the play operator every substep. First order, so agreement is
// only to ~1e-5 rad, but it checks the event logic against something that
// shares none of it.
struct BruteForce {
  DriveParams p;
  double x = 0, w = 0, play = 0, joint = 0;
  void step(double cmd, CommandMode mode, double load, double dt) {
    const int n = static_cast<int>(std::lround(dt / 1e-6));
    const double h = dt / n, half = 0.5 * p.backlash_rad;
    double volts = cmd;
    if (p.motor.voltage_limit_v > 0)
      volts = std::clamp(cmd, -p.motor.voltage_limit_v, p.motor.voltage_limit_v);
    for (int i = 0; i < n; ++i) {
      double tm = mode == CommandMode::torque
                      ? cmd
                      : p.motor.torque_constant_nm_per_a *
                            (volts - p.motor.back_emf_v_s_per_rad * w) / p.motor.resistance_ohm;
      if (p.torque_limit_nm > 0) tm = std::clamp(tm, -p.torque_limit_nm, p.torque_limit_nm);
      const double drive = tm - p.gear_ratio * load - p.b_eq * w;
      double w_new;
      if (std::abs(w) < 1e-9 && std::abs(drive) <= p.coulomb_friction_nm) {
        w_new = 0.0;
      } else {
        const double s = std::abs(w) >= 1e-9 ? (w > 0 ? 1.0 : -1.0) : (drive > 0 ? 1.0 : -1.0);
        w_new = w + h * (drive - s * p.coulomb_friction_nm) / p.j_eq;
        if (w_new * s < 0.0) w_new = 0.0;  // friction cannot reverse the motion
      }
      const double dx = 0.5 * h * (w + w_new);
      x += dx;
      w = w_new;
      play = std::clamp(play + p.gear_ratio * dx, -half, half);
      joint = p.gear_ratio * x - play;
    }
  }
};

TEST(DriveIntegration, AgreesWithBruteForceReference) {
  for (const CommandMode mode : {CommandMode::torque, CommandMode::voltage}) {
    DriveParams p = typical_params();
    p.coulomb_friction_nm = mode == CommandMode::torque ? 0.02 : 0.005;
    p.backlash_rad = 0.01;
    p.torque_limit_nm = mode == CommandMode::torque ? 0.06 : 0.05;
    p.motor = {0.05, 0.05, 1.5, 24.0};
    const double amplitude = mode == CommandMode::torque ? 0.05 : 12.0;
    Drive drive(p);
    BruteForce ref{p};
    double worst = 0.0, stuck_time = 0.0, in_band_time = 0.0;
    const double dt = 2e-3;
    for (int k = 0; k < 1000; ++k) {
      const double t = k * dt;
      const double u = amplitude * (std::sin(2.0 * std::numbers::pi * 1.3 * t) +
                                    0.4 * std::sin(2.0 * std::numbers::pi * 5.1 * t));
      const double load = 0.05 * std::cos(2.0 * std::numbers::pi * 0.7 * t);
      ASSERT_TRUE(advanced(drive.step(u, mode, load, dt)));
      ref.step(u, mode, load, dt);
      worst = std::max(worst, std::abs(drive.state().joint_position - ref.joint));
      if (drive.state().motor_velocity == 0.0) stuck_time += dt;
      if (drive.state().joint_velocity == 0.0) in_band_time += dt;
    }
    EXPECT_LT(worst, 1e-5);
    std::printf("mode %d: max |joint - reference| %.3g rad, stuck %.3f s, joint still %.3f s\n",
                static_cast<int>(mode), worst, stuck_time, in_band_time);
    if (mode == CommandMode::torque) {
      EXPECT_GT(stuck_time, 0.05);  // the profile exercises sticking
    }
    EXPECT_GT(in_band_time, 0.05);  // ... and the dead band
  }
}

TEST(DriveCoulomb, BreakawayAndConstantTorqueClosedForm) {
  DriveParams p;
  p.j_eq = 0.5;
  p.b_eq = 0.1;
  p.coulomb_friction_nm = 0.3;
  Drive stuck(p);
  for (int k = 0; k < 100; ++k)
    ASSERT_TRUE(advanced(stuck.step(0.29, CommandMode::torque, 0.0, 0.01)));
  EXPECT_EQ(stuck.state().motor_velocity, 0.0);
  EXPECT_EQ(stuck.state().motor_position, 0.0);

  Drive moving(p);
  for (int k = 0; k < 100; ++k)
    ASSERT_TRUE(advanced(moving.step(1.3, CommandMode::torque, 0.0, 0.01)));
  EXPECT_NEAR(moving.state().motor_velocity, (1.3 - 0.3) / 0.1 * (1.0 - std::exp(-0.2)), 1e-12);
}

TEST(DriveCoulomb, CoastsToRestExactlyWithoutChatter) {
  DriveParams p;
  p.j_eq = 0.5;
  p.b_eq = 0.1;
  p.coulomb_friction_nm = 0.3;
  Drive drive(p);
  const double n = p.gear_ratio;
  drive.reset(0.0, 2.0 * n);  // motor at 2 rad/s
  // Deceleration: w(t) = (w0 + Tc/B) e^{-t B/J} - Tc/B, zero at t* = J/B ln(1 + B w0 / Tc).
  const double tau = 5.0, tc_b = 3.0;
  const double t_stop = tau * std::log(1.0 + 2.0 / tc_b);
  const double x_stop = (2.0 + tc_b) * tau * (1.0 - std::exp(-t_stop / tau)) - tc_b * t_stop;
  const double dt = 1e-3;
  int sign_changes = 0;
  double prev = drive.state().motor_velocity;
  for (int k = 1; k <= 5000; ++k) {
    ASSERT_TRUE(advanced(drive.step(0.0, CommandMode::torque, 0.0, dt)));
    const double w = drive.state().motor_velocity;
    if (w * prev < 0.0) ++sign_changes;
    prev = w;
    EXPECT_GE(w, 0.0);
    if (k * dt > t_stop) {
      EXPECT_EQ(w, 0.0);
    }
  }
  EXPECT_EQ(sign_changes, 0);
  EXPECT_NEAR(drive.state().motor_position, x_stop, 1e-12);
}

TEST(DriveBacklash, DeadBandDelaysJointOnReversal) {
  DriveParams p;
  p.j_eq = 1e-3;
  p.b_eq = 1e-2;
  p.gear_ratio = 0.5;
  p.backlash_rad = 0.02;  // joint side
  Drive drive(p);
  drive.reset(0.0);  // motor centred in the dead band
  const double half = 0.01;
  // Push forward: joint stays until n theta_m reaches +b/2.
  bool moved_before_contact = false;
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(advanced(drive.step(0.01, CommandMode::torque, 0.0, 1e-3)));
    const DriveState& s = drive.state();
    const double u = p.gear_ratio * s.motor_position;
    EXPECT_LE(std::abs(u - s.joint_position), half + 1e-15);
    if (u < half - 1e-12 && s.joint_position != 0.0) moved_before_contact = true;
    if (u > half + 1e-9) {
      EXPECT_NEAR(s.joint_position, u - half, 1e-14);
      EXPECT_NEAR(s.joint_velocity, p.gear_ratio * s.motor_velocity, 1e-15);
    }
  }
  EXPECT_FALSE(moved_before_contact);
  ASSERT_GT(drive.state().joint_position, 0.01);
  // Reverse: the motor coasts on (contact), turns round inside a step, and the
  // joint then holds still until the motor has crossed the whole band (b at the
  // joint). The turning point is resolved exactly inside the step, so the held
  // joint angle is (true extremum - b/2) >= (largest sampled u - b/2).
  double u_max = p.gear_ratio * drive.state().motor_position;
  double held = std::nan("");
  int in_band = 0;
  bool followed = false;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_TRUE(advanced(drive.step(-0.01, CommandMode::torque, 0.0, 1e-3)));
    const DriveState& s = drive.state();
    const double u = p.gear_ratio * s.motor_position;
    EXPECT_LE(std::abs(u - s.joint_position), half + 1e-15);
    if (s.motor_velocity > 0.0) {  // still coasting forward: teeth in contact
      u_max = u;
      EXPECT_NEAR(s.joint_position, u - half, 1e-14);
      EXPECT_NEAR(s.joint_velocity, p.gear_ratio * s.motor_velocity, 1e-15);
    } else if (s.joint_position - u < half - 1e-12) {  // inside the band
      if (std::isnan(held)) held = s.joint_position;
      ++in_band;
      EXPECT_EQ(s.joint_position, held);
      EXPECT_GE(held, u_max - half);
      EXPECT_LT(held, u_max - half + 1e-6);
      EXPECT_EQ(s.joint_velocity, 0.0) << "in the dead band at step " << k;
    } else {
      followed = true;
      EXPECT_NEAR(s.joint_position, u + half, 1e-14);
      EXPECT_NEAR(s.joint_velocity, p.gear_ratio * s.motor_velocity, 1e-15);
    }
  }
  EXPECT_GT(in_band, 10);
  EXPECT_TRUE(followed);
  EXPECT_LT(drive.state().joint_position, held - 0.01);
}

TEST(DriveBacklash, ZeroWidthIsRigid) {
  DriveParams p = typical_params();
  Drive drive(p);
  for (int k = 0; k < 100; ++k) {
    ASSERT_TRUE(advanced(drive.step(k < 50 ? 0.01 : -0.01, CommandMode::torque, 0.0, 1e-3)));
    EXPECT_DOUBLE_EQ(drive.state().joint_position, 0.25 * drive.state().motor_position);
  }
}

TEST(DriveMeasurement, EncoderQuantisation) {
  DriveParams p = typical_params();
  p.encoder_counts_per_rev = 4096;
  const double count = 2.0 * std::numbers::pi / 4096;
  Drive drive(p);
  double last = 0.0;
  int distinct = 0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_TRUE(advanced(drive.step(2e-3, CommandMode::torque, 0.0, 1e-3)));
    const DriveMeasurement m = drive.measure();
    const double counts = m.joint_position / count;
    EXPECT_NEAR(counts, std::round(counts), 1e-9);
    EXPECT_LE(std::abs(m.joint_position - drive.state().joint_position), 0.5 * count + 1e-15);
    if (m.joint_position != last) ++distinct;
    last = m.joint_position;
  }
  EXPECT_GT(distinct, 10);
  // A motion smaller than half a count is invisible.
  Drive still(p);
  still.reset(0.4 * count);
  EXPECT_EQ(still.measure().joint_position, 0.0);
  still.reset(0.6 * count);
  EXPECT_DOUBLE_EQ(still.measure().joint_position, count);
}

TEST(DriveMeasurement, NoiseIsSeededAndHasTheRequestedSpread) {
  DriveParams p = typical_params();
  p.noise_stddev_rad = 1e-3;
  p.velocity_noise_stddev_rad_per_s = 2e-2;
  p.noise_seed = 42;
  Drive a(p), b(p);
  p.noise_seed = 43;
  Drive c(p);
  const int n = 20000;
  double sum = 0, sum2 = 0, sumv2 = 0;
  bool differs = false;
  for (int k = 0; k < n; ++k) {
    const DriveMeasurement ma = a.measure(), mb = b.measure(), mc = c.measure();
    EXPECT_EQ(ma.joint_position, mb.joint_position);
    EXPECT_EQ(ma.joint_velocity, mb.joint_velocity);
    if (ma.joint_position != mc.joint_position) differs = true;
    sum += ma.joint_position;
    sum2 += ma.joint_position * ma.joint_position;
    sumv2 += ma.joint_velocity * ma.joint_velocity;
  }
  EXPECT_TRUE(differs);
  const double mean = sum / n;
  EXPECT_LT(std::abs(mean), 4.0 * 1e-3 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 1e-3, 3e-5);
  EXPECT_NEAR(std::sqrt(sumv2 / n), 2e-2, 6e-4);
}

TEST(DriveVoltage, SteadyStateIsVOverKeWithoutFriction) {
  DriveParams p;
  p.j_eq = 1e-3;
  p.gear_ratio = 0.25;
  p.motor = {0.05, 0.05, 2.0, 0.0};
  Drive drive(p);
  ASSERT_TRUE(drive.voltage_mode_available());
  // Electrical time constant J R / (k_t k_e) = 0.8 s.
  const double tau = 1e-3 * 2.0 / (0.05 * 0.05);
  for (int k = 0; k < 800; ++k)
    ASSERT_EQ(drive.step(6.0, CommandMode::voltage, 0.0, 1e-3), StepStatus::ok);
  EXPECT_NEAR(drive.state().motor_velocity, 6.0 / 0.05 * (1.0 - std::exp(-0.8 / tau)), 1e-10);
  for (int k = 0; k < 20000; ++k)
    ASSERT_TRUE(advanced(drive.step(6.0, CommandMode::voltage, 0.0, 1e-3)));
  EXPECT_NEAR(drive.state().motor_velocity, 120.0, 1e-9);  // V / k_e
  EXPECT_NEAR(drive.state().current, 0.0, 1e-9);
  EXPECT_NEAR(drive.state().joint_velocity, 30.0, 1e-9);
}

TEST(DriveVoltage, ViscousFrictionLimitsAndLimitsApply) {
  DriveParams p;
  p.j_eq = 1e-3;
  p.b_eq = 1e-3;
  p.motor = {0.05, 0.05, 2.0, 12.0};
  Drive drive(p);
  for (int k = 0; k < 20000; ++k) {
    EXPECT_EQ(drive.step(24.0, CommandMode::voltage, 0.0, 1e-3), StepStatus::saturated);
  }
  // k_t V / (R B + k_t k_e) with V clamped to 12 V.
  const double w = 0.05 * 12.0 / (2.0 * 1e-3 + 0.05 * 0.05);
  EXPECT_NEAR(drive.state().motor_velocity, w, 1e-9);
  EXPECT_NEAR(drive.state().current, (12.0 - 0.05 * w) / 2.0, 1e-9);

  // Current (torque) limit: from rest, 12 V / 2 ohm = 6 A would give 0.3 N m;
  // limit 0.1 N m: constant acceleration 0.1/J until back-EMF brings i below 2 A.
  p.torque_limit_nm = 0.1;
  Drive lim(p);
  EXPECT_EQ(lim.step(12.0, CommandMode::voltage, 0.0, 1e-3), StepStatus::saturated);
  EXPECT_NEAR(lim.state().motor_torque, 0.1, 1e-12);
  EXPECT_NEAR(lim.state().current, 2.0, 1e-12);
  // With B: w = (0.1/B)(1 - e^{-t B/J}) while saturated.
  EXPECT_NEAR(lim.state().motor_velocity, 100.0 * -std::expm1(-1e-3), 1e-12);
}

TEST(DriveErrors, BadParametersThrowWithTheFieldName) {
  const auto message = [](DriveParams p) {
    try {
      Drive d(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  DriveParams good = typical_params();
  DriveParams p = good;
  p.j_eq = 0.0;
  EXPECT_NE(message(p).find("j_eq"), std::string::npos);
  p = good;
  p.gear_ratio = -0.25;
  EXPECT_NE(message(p).find("gear_ratio"), std::string::npos);
  p = good;
  p.backlash_rad = std::nan("");
  EXPECT_NE(message(p).find("backlash_rad"), std::string::npos);
  p = good;
  p.motor.torque_constant_nm_per_a = 0.1;  // only one of three
  EXPECT_NE(message(p).find("motor"), std::string::npos);
  EXPECT_EQ(message(good), "");
}

TEST(DriveErrors, BadStepInputsLeaveStateUntouched) {
  Drive drive(typical_params());
  ASSERT_TRUE(advanced(drive.step(0.01, CommandMode::torque, 0.0, 1e-3)));
  const DriveState before = drive.state();
  EXPECT_EQ(drive.step(0.01, CommandMode::torque, 0.0, 0.0), StepStatus::invalid_dt);
  EXPECT_EQ(drive.step(0.01, CommandMode::torque, 0.0, -1.0), StepStatus::invalid_dt);
  EXPECT_EQ(drive.step(std::nan(""), CommandMode::torque, 0.0, 1e-3), StepStatus::invalid_input);
  EXPECT_EQ(drive.step(0.01, CommandMode::torque, INFINITY, 1e-3), StepStatus::invalid_input);
  EXPECT_EQ(drive.step(1.0, CommandMode::voltage, 0.0, 1e-3), StepStatus::mode_unavailable);
  EXPECT_EQ(drive.state().motor_position, before.motor_position);
  EXPECT_EQ(drive.state().motor_velocity, before.motor_velocity);
}

}  // namespace
}  // namespace armstack::plant
