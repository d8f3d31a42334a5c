#pragma once
// Independent joint control (EQUATIONS.md section 4): PID on the joint angle
// plus model feed-forward through the geared drive, output a motor torque.
//
// Units: joint side rad, rad/s, rad/s^2; output motor torque N m; dt s.
//
//   u = T_ff + P + I + D,   command = clamp(u, +-output_limit_nm)
//   T_ff = (j_eq qdd_ref + b_eq qd_ref) / n + coulomb_nm sign(qd_ref) + n tau_load
//   P    = kp e,  e = q_ref - q_meas
//   I    = sum ki e dt      (backward rectangle), clamped to +-integral_limit_nm
//   D    = kd (qd_ref - v_f)
//
// Derivative on measurement: v_f is the measured joint velocity, the backward
// difference (q_k - q_{k-1}) / h through a first-order low-pass at
// derivative_filter_hz, discretised exactly for a measurement that is linear
// between samples: v_f <- a v_f + (1 - a) (q_k - q_{k-1}) / h, a = exp(-2 pi
// f_c h). derivative_filter_hz = 0 means no filter. The reference velocity
// enters analytically (it is not differentiated), so reference steps never kick
// the derivative.
//
// Late and irregular samples: h is the time between the instants the two
// measurements describe (measurement_time_s), not between the calls. A call
// that sees the same measurement again (a late sensor) leaves v_f as it was
// instead of reading a standstill, and the call after it does not read the
// catch-up as a velocity spike. The integrator integrates over the call's dt,
// the time that really passed; its term stays within integral_limit_nm.
//
// Anti-windup: conditional integration (clamping). The integrator is not
// advanced in a step whose unclamped output exceeds the limit while the error
// would push it further out; integral_limit_nm bounds the integral term.
// AntiWindup::none is the naive integrator (for comparison and tests).
//
// Bumpless start: reset(q) sets the derivative history to q and clears the
// integrator, so the first update has no derivative kick. An update without a
// prior reset initialises itself the same way.
//
// update() does not allocate or throw; the constructor validates and throws
// std::invalid_argument naming the bad parameter.

namespace armstack::control {

enum class AntiWindup { conditional_integration, none };

struct PidGains {
  // Motor torque (N m) per joint rad, per joint rad*s, per joint rad/s.
  double kp = 0, ki = 0, kd = 0;
  // First-order low-pass on the derivative (derivative on measurement), Hz; 0 = none.
  double derivative_filter_hz = 100;
  double output_limit_nm = 0;    // |u| saturation, 0 = none
  double integral_limit_nm = 0;  // clamp of the integral term's contribution, 0 = none
  AntiWindup anti_windup = AntiWindup::conditional_integration;
};

// Same meaning as plant::DriveParams: j_eq kg m^2 and b_eq N m s/rad at the
// motor, gear_ratio n = joint angle / motor angle (> 0), coulomb_nm at the motor.
struct FeedForwardModel {
  double j_eq = 0, b_eq = 0, gear_ratio = 1, coulomb_nm = 0;
};

// Joint side, rad, rad/s, rad/s^2.
struct JointReference {
  double position = 0, velocity = 0, acceleration = 0;
};

enum class ControlStatus { ok, invalid_input };

struct ControlOutput {
  double command_nm = 0;                     // motor torque to apply, after saturation
  double feedforward_nm = 0;                 // T_ff
  double feedback_nm = 0;                    // P + I + D (before saturation)
  bool saturated = false;                    // |T_ff + feedback| exceeded output_limit_nm
  ControlStatus status = ControlStatus::ok;  // invalid_input: dt <= 0 or a non-finite
                                             // input; the previous output is returned
                                             // and the state is unchanged
};

class JointController {
 public:
  JointController(const PidGains& gains, const FeedForwardModel& model);

  // Bumpless start: derivative history = measured_position (filtered velocity =
  // measured_velocity), integrator cleared.
  void reset(double measured_position, double measured_velocity = 0.0);

  // One control period. load_torque_ff_joint: known load torque at the joint
  // (N m, e.g. gravity g(q)), fed forward as n * tau. A new measurement every
  // call, dt after the previous one.
  ControlOutput update(const JointReference& ref, double measured_position, double dt,
                       double load_torque_ff_joint = 0.0);

  // The same, with the instant the measurement describes (s, any clock that
  // does not go back): the derivative works on those instants (see the top).
  // `error_ref` is the reference at that instant (the error and derivative
  // terms compare like with like), `ref` the one the command is for
  // (feed-forward). A measurement older than the previous one is not used
  // for the derivative.
  ControlOutput update(const JointReference& ref, const JointReference& error_ref,
                       double measured_position, double measurement_time_s, double dt,
                       double load_torque_ff_joint = 0.0);

  // T_ff alone (no state).
  double feedforward(const JointReference& ref, double load_torque_ff_joint = 0.0) const;

  double integral_nm() const { return integral_; }
  double filtered_velocity() const { return velocity_filtered_; }
  const PidGains& gains() const { return gains_; }
  const FeedForwardModel& model() const { return model_; }

 private:
  PidGains gains_;
  FeedForwardModel model_;
  bool initialised_ = false;
  double previous_position_ = 0;
  double previous_time_s_ = 0;  // the instant previous_position_ describes
  bool history_timed_ = false;  // previous_time_s_ is known (false after reset)
  double velocity_filtered_ = 0;
  double integral_ = 0;
  ControlOutput last_{};
};

}  // namespace armstack::control
