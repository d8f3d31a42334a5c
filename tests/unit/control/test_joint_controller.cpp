// JointController: closed loops against analytic expectations, on the real
// drive model (armstack::plant::Drive).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "armstack/control/joint_controller.hpp"
#include "armstack/plant/drive.hpp"

namespace armstack::control {
namespace {

using plant::CommandMode;
using plant::Drive;
using plant::DriveParams;

constexpr double kJ = 1e-3;   // kg m^2 at the motor
constexpr double kN = 0.25;   // motor turns 4x faster than the joint
constexpr double kDt = 1e-3;  // 1 kHz loop

DriveParams inertia_plant() {
  DriveParams p;
  p.j_eq = kJ;
  p.gear_ratio = kN;
  return p;
}

// Closed loop: controller sampled at t_k, command held over [t_k, t_k+1).
std::vector<double> run_step(JointController& c, Drive& d, double target, int steps,
                             double load_joint = 0.0) {
  std::vector<double> y;
  y.reserve(static_cast<size_t>(steps) + 1);
  c.reset(d.state().joint_position);
  y.push_back(d.state().joint_position);
  for (int k = 0; k < steps; ++k) {
    const ControlOutput u = c.update({target, 0.0, 0.0}, d.state().joint_position, kDt);
    EXPECT_EQ(u.status, ControlStatus::ok);
    EXPECT_TRUE(plant::advanced(d.step(u.command_nm, CommandMode::torque, load_joint, kDt)));
    y.push_back(d.state().joint_position);
  }
  return y;
}

double overshoot(const std::vector<double>& y, double target) {
  return (*std::max_element(y.begin(), y.end()) - target) / target;
}

// Last time |y - target| > band * target.
double settling_time(const std::vector<double>& y, double target, double band, double dt) {
  for (size_t k = y.size(); k-- > 0;) {
    if (std::abs(y[k] - target) > band * std::abs(target)) return static_cast<double>(k + 1) * dt;
  }
  return 0.0;
}

// PD on the pure inertia: joint ydd = n u / J = (n/J)(kp e - kd yd), i.e.
// w_n^2 = n kp / J and 2 zeta w_n = n kd / J.
TEST(JointControllerPd, StepOnInertiaMatchesSecondOrderClosedForm) {
  const double wn = 20.0, zeta = 0.5, target = 0.1;
  PidGains g;
  g.kp = wn * wn * kJ / kN;
  g.kd = 2.0 * zeta * wn * kJ / kN;
  g.derivative_filter_hz = 500.0;
  JointController c(g, {});
  Drive d(inertia_plant());
  const int steps = 1000;
  const std::vector<double> y = run_step(c, d, target, steps);

  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  std::vector<double> ya(y.size());
  double max_dev = 0.0;
  for (size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * kDt;
    ya[k] = target *
            (1.0 - std::exp(-zeta * wn * t) *
                       (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
    max_dev = std::max(max_dev, std::abs(y[k] - ya[k]));
  }
  // The discrete loop (ZOH + backward difference + filter) adds ~1.3 ms of lag.
  EXPECT_LT(max_dev, 0.015 * target);  // measured 0.88 %
  const double os_closed = std::exp(-zeta * std::numbers::pi / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(overshoot(y, target), os_closed, 0.01);  // 16.3 %
  EXPECT_NEAR(overshoot(ya, target), os_closed, 1e-4);
  const size_t peak = static_cast<size_t>(std::max_element(y.begin(), y.end()) - y.begin());
  EXPECT_NEAR(static_cast<double>(peak) * kDt, std::numbers::pi / wd, 0.005);
  const double ts = settling_time(y, target, 0.02, kDt);
  EXPECT_NEAR(ts, settling_time(ya, target, 0.02, kDt), 0.02);
  std::printf(
      "PD step: overshoot %.4f (closed form %.4f), peak %.3f s (pi/w_d %.3f s), "
      "2%% settling %.3f s (closed form %.3f s), max |y - y_closed| %.2e rad\n",
      overshoot(y, target), os_closed, static_cast<double>(peak) * kDt, std::numbers::pi / wd, ts,
      settling_time(ya, target, 0.02, kDt), max_dev);
  EXPECT_LT(ts, 4.4 / (zeta * wn));  // ~ 4/(zeta w_n) = 0.4 s rule of thumb
}

TEST(JointControllerPd, CriticallyDampedHasNoOvershoot) {
  const double wn = 30.0;
  PidGains g;
  g.kp = wn * wn * kJ / kN;
  g.kd = 2.0 * 1.1 * wn * kJ / kN;  // slightly overdamped to absorb the loop lag
  JointController c(g, {});
  Drive d(inertia_plant());
  const std::vector<double> y = run_step(c, d, 0.2, 1000);
  EXPECT_LT(overshoot(y, 0.2), 1e-3);
  EXPECT_NEAR(y.back(), 0.2, 1e-6);
}

TEST(JointControllerPid, IntegralRemovesSteadyStateErrorUnderLoad) {
  const double wn = 20.0;
  PidGains pd;
  pd.kp = wn * wn * kJ / kN;
  pd.kd = 2.0 * 0.9 * wn * kJ / kN;
  PidGains pid = pd;
  pid.ki = pd.kp * wn / 4.0;
  const double load = 0.4;  // N m at the joint, resisting
  Drive d1(inertia_plant()), d2(inertia_plant());
  JointController c1(pd, {}), c2(pid, {});
  const std::vector<double> y1 = run_step(c1, d1, 0.1, 3000, load);
  const std::vector<double> y2 = run_step(c2, d2, 0.1, 3000, load);
  // PD: kp e = n load  ->  e = n load / kp.
  EXPECT_NEAR(0.1 - y1.back(), kN * load / pd.kp, 1e-6);
  EXPECT_NEAR(y2.back(), 0.1, 1e-5);
  EXPECT_NEAR(c2.integral_nm(), kN * load, 1e-4);
}

// Long saturated step: the naive integrator winds up and overshoots far more.
// The plant has viscous friction so that the saturated PD loop alone (no
// integrator) reaches the target without overshoot; any overshoot is windup.
TEST(JointControllerPid, AntiWindupPreventsWindupOvershoot) {
  DriveParams p = inertia_plant();
  p.b_eq = 0.0125;  // saturated joint speed n u_max / B = 1 rad/s
  const double wn = 20.0, target = 2.0;
  PidGains pd;
  pd.kp = wn * wn * kJ / kN;
  pd.kd = 2.0 * 0.8 * wn * kJ / kN;
  pd.output_limit_nm = 0.05;  // the 2 rad move saturates for ~2 s
  PidGains aw = pd;
  aw.ki = pd.kp * wn / 4.0;
  PidGains naive = aw;
  naive.anti_windup = AntiWindup::none;
  Drive d0(p), d1(p), d2(p);
  JointController c0(pd, {}), c1(aw, {}), c2(naive, {});
  const std::vector<double> y_pd = run_step(c0, d0, target, 5000);
  const std::vector<double> y_aw = run_step(c1, d1, target, 5000);
  const std::vector<double> y_naive = run_step(c2, d2, target, 5000);
  const double os_pd = overshoot(y_pd, target), os_aw = overshoot(y_aw, target),
               os_naive = overshoot(y_naive, target);
  const double ts_aw = settling_time(y_aw, target, 0.02, kDt),
               ts_naive = settling_time(y_naive, target, 0.02, kDt);
  std::printf(
      "overshoot: PD %.4f, PID conditional %.4f, PID naive %.4f; settling %.3f s vs %.3f s\n",
      os_pd, os_aw, os_naive, ts_aw, ts_naive);
  EXPECT_LT(os_pd, 1e-3);
  EXPECT_LT(os_aw, 0.02);
  EXPECT_GT(os_naive, 0.2);
  EXPECT_GT(os_naive, 10.0 * os_aw);
  EXPECT_LT(ts_aw, ts_naive);
  EXPECT_NEAR(y_aw.back(), target, 1e-4);
}

TEST(JointControllerPid, OutputAndIntegralLimits) {
  PidGains g;
  g.kp = 10.0;
  g.ki = 100.0;
  g.output_limit_nm = 1.0;
  g.integral_limit_nm = 0.3;
  g.anti_windup = AntiWindup::none;
  JointController c(g, {});
  c.reset(0.0);
  ControlOutput u{};
  for (int k = 0; k < 1000; ++k) u = c.update({0.5, 0.0, 0.0}, 0.0, kDt);
  EXPECT_TRUE(u.saturated);
  EXPECT_EQ(u.command_nm, 1.0);
  EXPECT_DOUBLE_EQ(c.integral_nm(), 0.3);
  EXPECT_DOUBLE_EQ(u.feedback_nm, 5.0 + 0.3);
  u = c.update({-0.5, 0.0, 0.0}, 0.0, kDt);
  EXPECT_EQ(u.command_nm, -1.0);
}

TEST(JointControllerStart, FirstOutputHasNoDerivativeKick) {
  PidGains g;
  g.kp = 2.0;
  g.ki = 0.0;
  g.kd = 50.0;  // huge: any kick would show
  JointController c(g, {});
  c.reset(1.0);
  ControlOutput u = c.update({1.2, 0.0, 0.0}, 1.0, kDt);
  EXPECT_DOUBLE_EQ(u.feedback_nm, 2.0 * 0.2);
  EXPECT_DOUBLE_EQ(c.filtered_velocity(), 0.0);

  // No reset at all: the first update initialises itself from the measurement.
  JointController fresh(g, {});
  u = fresh.update({1.2, 0.0, 0.0}, 1.0, kDt);
  EXPECT_DOUBLE_EQ(u.feedback_nm, 2.0 * 0.2);

  // A reference step never kicks either (derivative on measurement).
  u = c.update({3.0, 0.0, 0.0}, 1.0, kDt);
  EXPECT_DOUBLE_EQ(u.feedback_nm, 2.0 * 2.0);

  // Re-arming after a jump clears the history and the integrator.
  PidGains gi = g;
  gi.ki = 10.0;
  JointController c2(gi, {});
  c2.reset(0.0);
  for (int k = 0; k < 100; ++k) (void)c2.update({0.5, 0.0, 0.0}, 0.0, kDt);
  EXPECT_GT(c2.integral_nm(), 0.0);
  c2.reset(7.0);
  u = c2.update({7.0, 0.0, 0.0}, 7.0, kDt);
  EXPECT_EQ(u.feedback_nm, 0.0);
  EXPECT_EQ(c2.integral_nm(), 0.0);
}

TEST(JointControllerFilter, ExactFirstOrderResponseToARamp) {
  PidGains g;
  g.kd = 1.0;
  g.derivative_filter_hz = 50.0;
  JointController c(g, {});
  c.reset(0.0);
  const double v = 0.7, a = std::exp(-2.0 * std::numbers::pi * 50.0 * kDt);
  for (int k = 1; k <= 50; ++k) {
    const ControlOutput u = c.update({0.0, 0.0, 0.0}, v * k * kDt, kDt);
    const double expected = v * (1.0 - std::pow(a, k));
    ASSERT_NEAR(c.filtered_velocity(), expected, 1e-12);
    ASSERT_NEAR(u.feedback_nm, -expected, 1e-12);  // kd (0 - v_f)
  }
}

struct Quintic {
  double q0, q1, T;
  JointReference at(double t) const {
    const double s = std::clamp(t / T, 0.0, 1.0), h = q1 - q0;
    JointReference r;
    r.position = q0 + h * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
    if (t < 0.0 || t > T) return r;
    r.velocity = h / T * (30 * s * s - 60 * s * s * s + 30 * s * s * s * s);
    r.acceleration = h / (T * T) * (60 * s - 180 * s * s + 120 * s * s * s);
    return r;
  }
};

// Feed-forward alone (all gains zero) through a drive that matches the model.
// The torque is held over each period, so the reference is sampled at the
// middle of the period: the held value is then the period average to second
// order. (Sampling at the start leaves an O(dt) error, shown for contrast.)
double feedforward_tracking_error(double sample_offset, double coulomb, double load) {
  DriveParams p;
  p.j_eq = 2e-3;
  p.b_eq = 5e-3;
  p.gear_ratio = kN;
  p.coulomb_friction_nm = coulomb;
  Drive d(p);
  const Quintic ref{0.2, 1.2, 1.0};
  d.reset(ref.q0);
  JointController c(PidGains{}, {p.j_eq, p.b_eq, p.gear_ratio, coulomb});
  c.reset(d.state().joint_position);
  double worst = 0.0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * kDt;
    const ControlOutput u =
        c.update(ref.at(t + sample_offset), d.state().joint_position, kDt, load);
    EXPECT_EQ(u.feedback_nm, 0.0);
    EXPECT_TRUE(plant::advanced(d.step(u.command_nm, CommandMode::torque, load, kDt)));
    worst = std::max(worst, std::abs(d.state().joint_position - ref.at(t + kDt).position));
  }
  return worst;
}

TEST(JointControllerFeedForward, PerfectModelTracksQuintic) {
  EXPECT_LT(feedforward_tracking_error(0.5 * kDt, 0.0, 0.0), 1e-6);
  EXPECT_LT(feedforward_tracking_error(0.5 * kDt, 0.0, 0.3), 1e-6);   // + load feed-forward
  EXPECT_LT(feedforward_tracking_error(0.5 * kDt, 0.01, 0.3), 1e-6);  // + Coulomb term
  EXPECT_GT(feedforward_tracking_error(0.0, 0.0, 0.0), 1e-4);         // start-sampled: O(dt)
}

TEST(JointControllerFeedForward, FormulaThroughTheGear) {
  JointController c(PidGains{}, {0.002, 0.01, 0.25, 0.03});
  const JointReference r{0.0, -2.0, 5.0};
  EXPECT_DOUBLE_EQ(c.feedforward(r, 1.5), (0.002 * 5.0 + 0.01 * -2.0) / 0.25 - 0.03 + 0.25 * 1.5);
}

TEST(JointControllerErrors, ConstructorAndUpdateValidation) {
  PidGains g;
  g.kp = -1.0;
  try {
    JointController c(g, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kp"), std::string::npos);
  }
  EXPECT_THROW(JointController(PidGains{}, FeedForwardModel{0, 0, 0, 0}), std::invalid_argument);
  PidGains ok;
  ok.kp = 1.0;
  JointController c(ok, {});
  c.reset(0.0);
  const ControlOutput good = c.update({1.0, 0.0, 0.0}, 0.0, kDt);
  const ControlOutput bad = c.update({1.0, 0.0, 0.0}, std::nan(""), kDt);
  EXPECT_EQ(bad.status, ControlStatus::invalid_input);
  EXPECT_EQ(bad.command_nm, good.command_nm);
  EXPECT_EQ(c.update({1.0, 0.0, 0.0}, 0.0, 0.0).status, ControlStatus::invalid_input);
}

// Measurements that come late, twice, or out of order (update with the
// instants the measurements describe).
TEST(JointControllerTimed, ARepeatedMeasurementHoldsTheVelocityAndTheCatchUpIsNoSpike) {
  PidGains g;
  g.kd = 1.0;
  g.derivative_filter_hz = 0.0;  // unfiltered: the raw velocity shows
  JointController c(g, {});
  c.reset(0.0);
  const JointReference zero{};
  (void)c.update(zero, zero, 0.0, 0.0, kDt);
  (void)c.update(zero, zero, 0.001, 0.001, kDt);
  EXPECT_DOUBLE_EQ(c.filtered_velocity(), 1.0);
  // The sensor is late: the same measurement for 20 more calls.
  for (int k = 0; k < 20; ++k) {
    const ControlOutput u = c.update(zero, zero, 0.001, 0.001, kDt);
    ASSERT_DOUBLE_EQ(c.filtered_velocity(), 1.0) << "a late sample is no standstill";
    ASSERT_DOUBLE_EQ(u.feedback_nm, -0.001 * 0 - 1.0);
  }
  // It catches up: 21 ms later the joint is 21 mm on, at the same speed.
  (void)c.update(zero, zero, 0.022, 0.022, kDt);
  EXPECT_NEAR(c.filtered_velocity(), 1.0, 1e-12) << "no spike after the gap";
  // An older measurement than the last one is not used for the derivative.
  (void)c.update(zero, zero, 0.010, 0.010, kDt);
  EXPECT_NEAR(c.filtered_velocity(), 1.0, 1e-12);
  // The untimed form counts every call as a new sample dt later.
  JointController untimed(g, {});
  untimed.reset(0.0);
  (void)untimed.update(zero, 0.001, kDt);
  (void)untimed.update(zero, 0.001, kDt);
  EXPECT_DOUBLE_EQ(untimed.filtered_velocity(), 0.0);
}

TEST(JointControllerTimed, ErrorAtTheMeasurementsInstantFeedForwardAtTheCommands) {
  PidGains g;
  g.kp = 10.0;
  g.kd = 2.0;
  g.derivative_filter_hz = 0.0;
  JointController c(g, {0.5, 0.0, 1.0, 0.0});
  c.reset(1.0, 0.5);
  // The measurement describes t = 0 (q 1.0, moving at 0.5), the command t = 4 ms.
  const JointReference at_measurement{1.0, 0.5, 0.0};
  const JointReference at_command{1.002, 0.5, 3.0};
  const ControlOutput u = c.update(at_command, at_measurement, 1.0, 0.0, kDt);
  EXPECT_DOUBLE_EQ(u.feedback_nm, 0.0) << "on track at the measurement's instant";
  EXPECT_DOUBLE_EQ(u.feedforward_nm, 0.5 * 3.0);
  EXPECT_EQ(c.update(at_command, at_measurement, 1.0, std::nan(""), kDt).status,
            ControlStatus::invalid_input);
}

// The services' protocol on one joint of the arm3r (its drive and gains):
// the driver integrates the time that passed under the command it holds and
// publishes (q, t) at each of its ticks; the controller, at its own ticks,
// compares q with the reference at t and feeds forward the reference now.
// Stalls freeze one loop or both: the driver's plant keeps moving under the
// last command, the controller's commands stop coming. Tracking must stay
// within a bound that grows with the stall and settle afterwards.
struct StallRun {
  double max_error_rad = 0;
  double final_error_rad = 0;
  double final_speed = 0;
};

StallRun run_with_stalls(double stall_s, bool driver_stalls, bool controller_stalls) {
  DriveParams p;
  p.j_eq = 0.925;
  p.b_eq = 0.15;
  p.gear_ratio = 0.25;
  p.torque_limit_nm = 30.0;
  PidGains g;
  g.kp = 3330;
  g.ki = 20000;
  g.kd = 221;
  g.derivative_filter_hz = 100;
  g.output_limit_nm = 30;
  g.integral_limit_nm = 3;
  Drive d(p);
  d.reset(0.0);
  JointController c(g, {p.j_eq, p.b_eq, p.gear_ratio, 0.0});
  c.reset(0.0);
  const Quintic ref{0.0, 1.0, 2.0};
  const auto stalled = [&](double t, bool on) {  // every 0.3 s, from 0.1 s on
    return on && t > 0.1 && std::fmod(t - 0.1, 0.3) < stall_s;
  };
  constexpr double kTick = 1e-3, kPhase = 0.37e-3;  // the controller ticks 0.37 ms after
  double plant_t = 0, held = 0, command = 0, measured_q = 0, measured_t = 0;
  double last_control_t = -kTick;
  StallRun out;
  for (int k = 0; k < 3000; ++k) {  // 2 s move + 1 s hold
    const double td = k * kTick;
    if (!stalled(td, driver_stalls)) {
      for (int n = static_cast<int>(std::ceil((td - plant_t) / kTick - 1e-9)); n > 0; --n) {
        const double h = (td - plant_t) / n;
        EXPECT_TRUE(plant::advanced(d.step(held, CommandMode::torque, 0.0, h)));
        plant_t += h;
      }
      measured_q = d.state().joint_position;
      measured_t = td;
      held = command;
      out.max_error_rad = std::max(out.max_error_rad, std::abs(measured_q - ref.at(td).position));
    }
    const double tc = td + kPhase;
    if (!stalled(tc, controller_stalls)) {
      const ControlOutput u =
          c.update(ref.at(tc), ref.at(measured_t), measured_q, measured_t, tc - last_control_t);
      EXPECT_EQ(u.status, ControlStatus::ok);
      command = u.command_nm;
      last_control_t = tc;
    }
  }
  out.final_error_rad = std::abs(d.state().joint_position - 1.0);
  out.final_speed = std::abs(d.state().joint_velocity);
  return out;
}

TEST(JointControllerTimed, RidesOutStallsOfTheDriverTheControllerOrBoth) {
  for (const double stall_ms : {0.0, 5.0, 20.0, 50.0, 90.0}) {
    for (const auto& [driver, controller] : {std::pair{true, false}, {false, true}, {true, true}}) {
      if (stall_ms == 0.0 && !(driver && controller)) continue;  // one unstalled run
      const StallRun r = run_with_stalls(stall_ms * 1e-3, driver, controller);
      std::printf("stalls of %2.0f ms every 0.3 s in the %s: largest error %.2e rad, final %.1e\n",
                  stall_ms,
                  driver && controller ? "driver and controller"
                  : driver             ? "driver"
                                       : "controller",
                  r.max_error_rad, r.final_error_rad);
      // The open-loop drift in a stall of T under the last command, with
      // room: about 1e-5 rad unstalled, growing with T.
      EXPECT_LT(r.max_error_rad, 1e-4 + 0.2 * std::pow(stall_ms * 1e-3, 2))
          << stall_ms << " ms, driver " << driver << ", controller " << controller;
      EXPECT_LT(r.final_error_rad, 1e-5) << "settled after the move";
      EXPECT_LT(r.final_speed, 1e-4) << "at rest, not swinging";
    }
  }
}

}  // namespace
}  // namespace armstack::control
