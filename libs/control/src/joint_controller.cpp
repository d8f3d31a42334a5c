#include "armstack/control/joint_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace armstack::control {
namespace {

void require(bool ok, const char* field, const char* rule, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string(field) + " must be " + rule + " (got " +
                                std::to_string(value) + ")");
  }
}

bool nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

double sign(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

bool finite(const JointReference& r) {
  return std::isfinite(r.position) && std::isfinite(r.velocity) && std::isfinite(r.acceleration);
}

bool inputs_valid(const JointReference& ref, const JointReference& error_ref, double position,
                  double time_s, double dt, double load) {
  return std::isfinite(dt) && dt > 0.0 && std::isfinite(position) && std::isfinite(time_s) &&
         finite(ref) && finite(error_ref) && std::isfinite(load);
}

double clamp_abs(double v, double limit) {
  return limit > 0.0 ? std::clamp(v, -limit, limit) : v;
}

}  // namespace

JointController::JointController(const PidGains& gains, const FeedForwardModel& model)
    : gains_(gains), model_(model) {
  require(nonneg(gains.kp), "PidGains.kp", "finite and >= 0", gains.kp);
  require(nonneg(gains.ki), "PidGains.ki", "finite and >= 0", gains.ki);
  require(nonneg(gains.kd), "PidGains.kd", "finite and >= 0", gains.kd);
  require(nonneg(gains.derivative_filter_hz), "PidGains.derivative_filter_hz",
          "finite and >= 0 Hz (0 = unfiltered)", gains.derivative_filter_hz);
  require(nonneg(gains.output_limit_nm), "PidGains.output_limit_nm",
          "finite and >= 0 N m (0 = none)", gains.output_limit_nm);
  require(nonneg(gains.integral_limit_nm), "PidGains.integral_limit_nm",
          "finite and >= 0 N m (0 = none)", gains.integral_limit_nm);
  require(nonneg(model.j_eq), "FeedForwardModel.j_eq", "finite and >= 0 kg m^2", model.j_eq);
  require(nonneg(model.b_eq), "FeedForwardModel.b_eq", "finite and >= 0 N m s/rad", model.b_eq);
  require(std::isfinite(model.gear_ratio) && model.gear_ratio > 0.0, "FeedForwardModel.gear_ratio",
          "finite and > 0 (N1/N2)", model.gear_ratio);
  require(nonneg(model.coulomb_nm), "FeedForwardModel.coulomb_nm", "finite and >= 0 N m",
          model.coulomb_nm);
}

void JointController::reset(double measured_position, double measured_velocity) {
  previous_position_ = measured_position;
  previous_time_s_ = 0;
  history_timed_ = false;
  velocity_filtered_ = measured_velocity;
  integral_ = 0.0;
  initialised_ = true;
  last_ = ControlOutput{};
}

double JointController::feedforward(const JointReference& ref, double load_torque_ff_joint) const {
  const double n = model_.gear_ratio;
  return (model_.j_eq * ref.acceleration + model_.b_eq * ref.velocity) / n +
         model_.coulomb_nm * sign(ref.velocity) + n * load_torque_ff_joint;
}

ControlOutput JointController::update(const JointReference& ref, double measured_position,
                                      double dt, double load_torque_ff_joint) {
  // Each call is a new sample, dt after the previous one (a reset's at 0).
  const bool valid = inputs_valid(ref, ref, measured_position, 0.0, dt, load_torque_ff_joint);
  if (valid && !initialised_) reset(measured_position);
  if (valid && !history_timed_) {
    previous_time_s_ = 0.0;
    history_timed_ = true;
  }
  return update(ref, ref, measured_position, previous_time_s_ + dt, dt, load_torque_ff_joint);
}

ControlOutput JointController::update(const JointReference& ref, const JointReference& error_ref,
                                      double measured_position, double measurement_time_s,
                                      double dt, double load_torque_ff_joint) {
  if (!inputs_valid(ref, error_ref, measured_position, measurement_time_s, dt,
                    load_torque_ff_joint)) {
    ControlOutput out = last_;
    out.status = ControlStatus::invalid_input;
    return out;
  }
  if (!initialised_) reset(measured_position);
  if (!history_timed_) {  // the reset's measurement is this one's instant
    previous_time_s_ = measurement_time_s;
    history_timed_ = true;
  }

  // Derivative on measurement, low-pass discretised exactly (see header), on
  // the measurements' own instants.
  const double h = measurement_time_s - previous_time_s_;
  if (h > 0.0) {
    const double raw_velocity = (measured_position - previous_position_) / h;
    if (gains_.derivative_filter_hz > 0.0) {
      const double a = std::exp(-2.0 * std::numbers::pi * gains_.derivative_filter_hz * h);
      velocity_filtered_ = a * velocity_filtered_ + (1.0 - a) * raw_velocity;
    } else {
      velocity_filtered_ = raw_velocity;
    }
    previous_position_ = measured_position;
    previous_time_s_ = measurement_time_s;
  }

  const double error = error_ref.position - measured_position;
  const double ff = feedforward(ref, load_torque_ff_joint);
  const double p = gains_.kp * error;
  const double d = gains_.kd * (error_ref.velocity - velocity_filtered_);
  const double limit = gains_.output_limit_nm;

  const double candidate = clamp_abs(integral_ + gains_.ki * error * dt, gains_.integral_limit_nm);
  bool integrate = true;
  if (gains_.anti_windup == AntiWindup::conditional_integration && limit > 0.0) {
    const double u_candidate = ff + p + candidate + d;
    // Hold the integrator while saturated and the error drives further out.
    if (std::abs(u_candidate) > limit && sign(error) == sign(u_candidate)) integrate = false;
  }
  if (integrate) integral_ = candidate;

  const double feedback = p + integral_ + d;
  const double u = ff + feedback;
  ControlOutput out;
  out.feedforward_nm = ff;
  out.feedback_nm = feedback;
  out.command_nm = clamp_abs(u, limit);
  out.saturated = limit > 0.0 && std::abs(u) > limit;
  out.status = ControlStatus::ok;
  last_ = out;
  return out;
}

}  // namespace armstack::control
