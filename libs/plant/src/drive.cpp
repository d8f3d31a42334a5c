#include "armstack/plant/drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace armstack::plant {
namespace {

void require(bool ok, const char* field, const char* rule, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string("DriveParams.") + field + " must be " + rule +
                                " (got " + std::to_string(value) + ")");
  }
}

double sign(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

// phi1(x) = (1 - e^-x) / x, phi1(0) = 1.
double phi1(double x) {
  return x == 0.0 ? 1.0 : -std::expm1(-x) / x;
}

// phi2(x) = (x - 1 + e^-x) / x^2, phi2(0) = 1/2; series where the closed form cancels.
double phi2(double x) {
  if (std::abs(x) < 1e-2) {
    return 0.5 + x * (-1.0 / 6.0 + x * (1.0 / 24.0 + x * (-1.0 / 120.0 + x / 720.0)));
  }
  return (x + std::expm1(-x)) / (x * x);
}

// log1p(y) / y, -> 1 at y = 0.
double log1p_over(double y) {
  return std::abs(y) < 1e-12 ? 1.0 - 0.5 * y : std::log1p(y) / y;
}

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

}  // namespace

// Motor torque law valid in one speed region: T_M = c0 + c1 * thetadot_m.
// In voltage mode the region boundaries are the speeds where the current limit
// engages: below w_sat_pos T_M = +limit, above w_sat_neg T_M = -limit.
struct Drive::Law {
  bool voltage = false;
  double torque = 0;  // torque mode: saturated command
  double gain = 0;    // voltage mode: k_t / R
  double volts = 0;   // voltage mode: saturated voltage
  double k_e = 0;
  double limit = 0;  // torque limit, 0 = none
  double w_sat_pos = -std::numeric_limits<double>::infinity();
  double w_sat_neg = std::numeric_limits<double>::infinity();
};

Drive::Drive(const DriveParams& p) : params_(p) {
  const auto finite = [](double v) { return std::isfinite(v); };
  require(finite(p.j_eq) && p.j_eq > 0.0, "j_eq", "finite and > 0 kg m^2", p.j_eq);
  require(finite(p.b_eq) && p.b_eq >= 0.0, "b_eq", "finite and >= 0 N m s/rad", p.b_eq);
  require(finite(p.gear_ratio) && p.gear_ratio > 0.0, "gear_ratio", "finite and > 0 (N1/N2)",
          p.gear_ratio);
  require(finite(p.torque_limit_nm) && p.torque_limit_nm >= 0.0, "torque_limit_nm",
          "finite and >= 0 (0 = unlimited)", p.torque_limit_nm);
  require(finite(p.coulomb_friction_nm) && p.coulomb_friction_nm >= 0.0, "coulomb_friction_nm",
          "finite and >= 0 N m", p.coulomb_friction_nm);
  require(finite(p.backlash_rad) && p.backlash_rad >= 0.0, "backlash_rad", "finite and >= 0 rad",
          p.backlash_rad);
  require(finite(p.encoder_counts_per_rev) && p.encoder_counts_per_rev >= 0.0,
          "encoder_counts_per_rev", "finite and >= 0 (0 = ideal)", p.encoder_counts_per_rev);
  require(finite(p.noise_stddev_rad) && p.noise_stddev_rad >= 0.0, "noise_stddev_rad",
          "finite and >= 0 rad", p.noise_stddev_rad);
  require(finite(p.velocity_noise_stddev_rad_per_s) && p.velocity_noise_stddev_rad_per_s >= 0.0,
          "velocity_noise_stddev_rad_per_s", "finite and >= 0 rad/s",
          p.velocity_noise_stddev_rad_per_s);
  const DcMotorParams& m = p.motor;
  require(finite(m.torque_constant_nm_per_a) && m.torque_constant_nm_per_a >= 0.0,
          "motor.torque_constant_nm_per_a", "finite and >= 0 N m/A", m.torque_constant_nm_per_a);
  require(finite(m.back_emf_v_s_per_rad) && m.back_emf_v_s_per_rad >= 0.0,
          "motor.back_emf_v_s_per_rad", "finite and >= 0 V s/rad", m.back_emf_v_s_per_rad);
  require(finite(m.resistance_ohm) && m.resistance_ohm >= 0.0, "motor.resistance_ohm",
          "finite and >= 0 ohm", m.resistance_ohm);
  require(finite(m.voltage_limit_v) && m.voltage_limit_v >= 0.0, "motor.voltage_limit_v",
          "finite and >= 0 V (0 = unlimited)", m.voltage_limit_v);
  const int set = (m.torque_constant_nm_per_a > 0.0) + (m.back_emf_v_s_per_rad > 0.0) +
                  (m.resistance_ohm > 0.0);
  require(set == 0 || set == 3, "motor",
          "all of torque_constant, back_emf, resistance > 0, or all 0", static_cast<double>(set));
  voltage_ok_ = set == 3;

  std::uint64_t s = p.noise_seed;
  for (auto& word : rng_) word = splitmix64(s);
  reset(0.0, 0.0);
}

void Drive::reset(double joint_position, double joint_velocity) {
  const double n = params_.gear_ratio;
  const double half = 0.5 * params_.backlash_rad;
  play_ = params_.backlash_rad == 0.0 ? 0.0 : sign(joint_velocity) * half;
  state_ = DriveState{};
  state_.motor_position = (joint_position + play_) / n;
  state_.motor_velocity = joint_velocity / n;
  state_.joint_position = joint_position;
  state_.joint_velocity = joint_velocity;
}

double Drive::motor_torque_at(const Law& law, double w) const {
  if (!law.voltage) return law.torque;
  const double t = law.gain * (law.volts - law.k_e * w);
  return law.limit > 0.0 ? std::clamp(t, -law.limit, law.limit) : t;
}

void Drive::apply_backlash(double du) {
  const double u = params_.gear_ratio * state_.motor_position;
  if (params_.backlash_rad == 0.0) {
    state_.joint_position = u;
    return;
  }
  // play_ = u - joint in [-half, half]; the clamp assigns the bound exactly, so
  // "in contact" is an exact comparison.
  const double half = 0.5 * params_.backlash_rad;
  play_ = std::clamp(play_ + du, -half, half);
  state_.joint_position = u - play_;
}

Drive::Law Drive::make_law(double command, CommandMode mode, bool& saturated) const {
  const DriveParams& p = params_;
  const double limit = p.torque_limit_nm;
  Law law;
  law.limit = limit;
  if (mode == CommandMode::torque) {
    law.torque = command;
    if (limit > 0.0 && std::abs(command) > limit) {
      law.torque = std::copysign(limit, command);
      saturated = true;
    }
  } else {
    law.voltage = true;
    law.gain = p.motor.torque_constant_nm_per_a / p.motor.resistance_ohm;
    law.k_e = p.motor.back_emf_v_s_per_rad;
    law.volts = command;
    const double vlim = p.motor.voltage_limit_v;
    if (vlim > 0.0 && std::abs(command) > vlim) {
      law.volts = std::copysign(vlim, command);
      saturated = true;
    }
    if (limit > 0.0) {
      law.w_sat_pos = (law.volts - limit / law.gain) / law.k_e;
      law.w_sat_neg = (law.volts + limit / law.gain) / law.k_e;
    }
  }
  return law;
}

double Drive::motor_torque(double command, CommandMode mode, double motor_velocity) const {
  if (mode == CommandMode::voltage && !voltage_ok_) return 0.0;
  bool saturated = false;
  return motor_torque_at(make_law(command, mode, saturated), motor_velocity);
}

StepStatus Drive::step(double command, CommandMode mode, double load_torque_joint, double dt) {
  if (!std::isfinite(dt) || dt <= 0.0) return StepStatus::invalid_dt;
  if (!std::isfinite(command) || !std::isfinite(load_torque_joint)) {
    return StepStatus::invalid_input;
  }
  if (mode == CommandMode::voltage && !voltage_ok_) return StepStatus::mode_unavailable;

  const DriveParams& p = params_;
  const double limit = p.torque_limit_nm;
  bool saturated = false;
  const Law law = make_law(command, mode, saturated);

  const double j = p.j_eq;
  const double t_load = p.gear_ratio * load_torque_joint;  // T_weq
  const double tc = p.coulomb_friction_nm;
  const bool zero_is_event = tc > 0.0 || p.backlash_rad > 0.0;

  double w = state_.motor_velocity;
  double x = state_.motor_position;
  double remaining = dt;
  // The motor angle is monotonic within a segment, so applying the play
  // operator at segment ends is exact.
  const auto apply_segment = [this](double x_new) {
    const double du = params_.gear_ratio * (x_new - state_.motor_position);
    state_.motor_position = x_new;
    apply_backlash(du);
  };
  constexpr int kMaxSegments = 8;  // at most 3 events can occur in one step
  for (int seg = 0; seg < kMaxSegments && remaining > 0.0; ++seg) {
    // Friction direction.
    double s = sign(w);
    if (w == 0.0) {
      const double drive0 = motor_torque_at(law, 0.0) - t_load;
      if (std::abs(drive0) <= tc) break;  // sticks for the rest of the step: x, w unchanged
      s = sign(drive0);
    }
    const double friction = tc * s;
    const double accel0 = (motor_torque_at(law, w) - t_load - friction - p.b_eq * w) / j;
    if (accel0 == 0.0) {  // equilibrium: constant speed
      x += w * remaining;
      apply_segment(x);
      break;
    }
    const double d = sign(accel0);
    // Torque law of the region the speed moves into.
    double c0 = law.torque;
    double c1 = 0.0;
    if (law.voltage) {
      if (w < law.w_sat_pos || (w == law.w_sat_pos && d < 0.0)) {
        c0 = limit;
        saturated = true;
      } else if (w > law.w_sat_neg || (w == law.w_sat_neg && d > 0.0)) {
        c0 = -limit;
        saturated = true;
      } else {
        c0 = law.gain * law.volts;
        c1 = -law.gain * law.k_e;
      }
    }
    const double alpha = (c0 - t_load - friction) / j;  // thetaddot = alpha - k thetadot
    const double k = (p.b_eq - c1) / j;                 // >= 0
    const double a0 = alpha - k * w;

    // Nearest event speed ahead in the direction of the acceleration.
    double target = std::numeric_limits<double>::quiet_NaN();
    const auto consider = [&](double b) {
      if (!std::isfinite(b) || (b - w) * d <= 0.0) return;
      if (std::isnan(target) || (b - target) * d < 0.0) target = b;
    };
    const bool last = seg + 1 == kMaxSegments;  // never drop time: the last segment ignores events
    if (zero_is_event && !last) consider(0.0);
    if (law.voltage && limit > 0.0 && !last) {
      consider(law.w_sat_pos);
      consider(law.w_sat_neg);
    }
    double t_hit = std::numeric_limits<double>::infinity();
    if (!std::isnan(target)) {
      const double delta = target - w;
      const double y = -k * delta / a0;  // <= 0; <= -1 means beyond the asymptote
      if (y > -1.0) t_hit = delta / a0 * log1p_over(y);
    }
    const bool hit = t_hit <= remaining;
    const double h = hit ? t_hit : remaining;
    const double kh = k * h;
    x += w * h * phi1(kh) + alpha * h * h * phi2(kh);
    w = hit ? target : w * std::exp(-kh) + alpha * h * phi1(kh);
    remaining -= h;
    apply_segment(x);
  }

  state_.motor_velocity = w;
  const double n = p.gear_ratio;
  const double half = 0.5 * p.backlash_rad;
  const bool engaged =
      p.backlash_rad == 0.0 || (play_ == half && w > 0.0) || (play_ == -half && w < 0.0);
  state_.joint_velocity = engaged ? n * w : 0.0;
  state_.motor_torque = motor_torque_at(law, w);
  if (law.voltage) {
    state_.current = state_.motor_torque / p.motor.torque_constant_nm_per_a;
    if (limit > 0.0 && std::abs(state_.motor_torque) >= limit) saturated = true;
  } else {
    const double kt = p.motor.torque_constant_nm_per_a;
    state_.current = kt > 0.0 ? state_.motor_torque / kt : 0.0;
  }
  return saturated ? StepStatus::saturated : StepStatus::ok;
}

double Drive::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_gaussian_;
  }
  const auto next = [this]() {  // xoshiro256**
    const std::uint64_t result = rotl(rng_[1] * 5, 7) * 9;
    const std::uint64_t t = rng_[1] << 17;
    rng_[2] ^= rng_[0];
    rng_[3] ^= rng_[1];
    rng_[1] ^= rng_[2];
    rng_[0] ^= rng_[3];
    rng_[2] ^= t;
    rng_[3] = rotl(rng_[3], 45);
    return result;
  };
  // Uniform in (0, 1] and [0, 1) from the top 53 bits.
  const double u1 = (static_cast<double>(next() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_gaussian_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

DriveMeasurement Drive::measure() {
  double q = state_.joint_position;
  double qd = state_.joint_velocity;
  if (params_.noise_stddev_rad > 0.0) q += params_.noise_stddev_rad * gaussian();
  if (params_.velocity_noise_stddev_rad_per_s > 0.0) {
    qd += params_.velocity_noise_stddev_rad_per_s * gaussian();
  }
  if (params_.encoder_counts_per_rev > 0.0) {
    const double count = 2.0 * std::numbers::pi / params_.encoder_counts_per_rev;
    q = std::round(q / count) * count;
  }
  return {q, qd};
}

}  // namespace armstack::plant
