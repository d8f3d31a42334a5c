#pragma once
// Geared DC motor drive model (EQUATIONS.md section 3, Al-azzawi eqs 35-41 with
// the errata applied).
//
// Units: SI throughout. Angles rad, angular rates rad/s, torques N m, inertia
// kg m^2, viscous friction N m s/rad, voltage V, current A, time s.
//
// Model, all at the MOTOR shaft (theta_m):
//
//   J_eq thetaddot_m + B_eq thetadot_m + T_c sign(thetadot_m) + n T_w = T_M
//   theta_joint = n theta_m                       (without backlash)
//
// with n = N1/N2 (motor gear N1 teeth, load gear N2 teeth), J_eq = J1 + n^2 J2,
// B_eq = B1 + n^2 B2 and T_w the load torque at the joint (positive T_w resists
// positive joint motion, so the gravity term g(q) of M qdd + C qd + g = tau is
// passed as is). n < 1 is a reducer: the motor turns 1/n times faster than the
// joint and the joint receives 1/n times the motor torque. n > 0 is required
// (model a reversed direction in the caller).
//
// Torque command: T_M = clamp(command, +-torque_limit_nm).
// Voltage command: V = clamp(command, +-voltage_limit_v), quasi-static armature
// (inductance neglected): i = (V - k_e thetadot_m) / R, T_M = k_t i, then T_M is
// clamped to +-torque_limit_nm (a current limit). Both are piecewise linear in
// thetadot_m.
//
// Integration (step): the command and the load torque are held constant over
// the step (zero-order hold). Between events the motor equation is linear,
// thetaddot = alpha - k thetadot, and is advanced with its exact exponential
// solution. Events are the speeds where the right-hand side changes form:
// thetadot = 0 (Coulomb friction or backlash present) and the torque
// saturation speeds in voltage mode. Because the problem is a scalar
// autonomous ODE in thetadot over a step, the speed is monotonic and each event
// is crossed at most once; its time is found in closed form (log1p). At
// thetadot = 0 with Coulomb friction the drive sticks while |T_M(0) - n T_w| <=
// T_c (static level = Coulomb level) and stays exactly at rest: no chatter
// through zero. The result is exact up to rounding for every configuration, so
// halving dt changes the samples only at rounding level (tests: < 1e-12 rad).
//
// Backlash: the classical play (hysteresis) operator, as in Simulink's
// Backlash block, between u = n theta_m and the joint angle: the joint does not
// move while |u - theta_joint| < backlash_rad / 2 and is dragged along at the
// contact. Inertia and load torque stay lumped at the motor (the load is assumed
// to stay where the teeth left it while in the dead band). The operator is
// applied at every event, and the motor angle is monotonic between events, so it
// is exact too. In the dead band the joint velocity is 0.
//
// Measurement (measure): joint position with additive Gaussian noise
// (noise_stddev_rad, seeded xoshiro256** + Box-Muller, identical on every
// platform) then quantised to the nearest encoder count (2 pi /
// encoder_counts_per_rev). Joint velocity is the model's velocity plus Gaussian
// noise of velocity_noise_stddev_rad_per_s (a drive's velocity estimate; not
// quantised).
//
// The per-step path does not allocate or throw. The constructor validates and
// throws std::invalid_argument naming the bad field.

#include <array>
#include <cstdint>

namespace armstack::plant {

// Electrical parameters of the DC motor; used in CommandMode::voltage only.
// Voltage mode is available when torque constant, back-EMF constant and
// resistance are all > 0; leaving all three 0 disables it.
struct DcMotorParams {
  double torque_constant_nm_per_a = 0;  // k_t, N m / A
  double back_emf_v_s_per_rad = 0;      // k_e, V s / rad (= k_t in SI for an ideal motor)
  double resistance_ohm = 0;            // armature resistance R, ohm
  double voltage_limit_v = 0;           // |V| saturation, V; 0 = unlimited
};

struct DriveParams {
  double j_eq = 0;                    // kg m^2, at the motor shaft (J1 + n^2 J2); must be > 0
  double b_eq = 0;                    // N m s/rad, at the motor shaft (B1 + n^2 B2); >= 0
  double gear_ratio = 1;              // n = N1/N2; joint angle = n * motor angle; > 0
  double torque_limit_nm = 0;         // |T_M| saturation at the motor, N m; 0 = unlimited
  double coulomb_friction_nm = 0;     // Coulomb (= static) friction at the motor, N m
  double backlash_rad = 0;            // total dead band width at the joint, rad
  double encoder_counts_per_rev = 0;  // joint encoder counts per joint revolution; 0 = ideal
  double noise_stddev_rad = 0;        // joint position measurement noise (1 sigma), rad
  std::uint64_t noise_seed = 1;       // seed of the measurement noise generator
  DcMotorParams motor;                // for voltage commands
  double velocity_noise_stddev_rad_per_s = 0;  // joint velocity measurement noise (1 sigma)
};

// Parameters of the paper's two-shaft gear train (Al-azzawi section 2.4).
struct GearTrain {
  double j1 = 0;        // motor shaft + gear 1 inertia, kg m^2
  double b1 = 0;        // motor shaft viscous friction, N m s/rad
  double j2 = 0;        // gear 2 + load inertia, kg m^2
  double b2 = 0;        // load shaft viscous friction, N m s/rad
  double n1_teeth = 1;  // teeth on the motor gear
  double n2_teeth = 1;  // teeth on the load gear
};

struct ReflectedDrive {
  double j_eq;        // J1 + n^2 J2, kg m^2
  double b_eq;        // B1 + n^2 B2, N m s/rad
  double gear_ratio;  // n = N1/N2
};

// Reflect the load shaft to the motor shaft (eq 40). Pure arithmetic, no checks.
constexpr ReflectedDrive reflect_to_motor(const GearTrain& g) {
  const double n = g.n1_teeth / g.n2_teeth;
  return {g.j1 + n * n * g.j2, g.b1 + n * n * g.b2, n};
}

enum class CommandMode { torque, voltage };

enum class StepStatus {
  ok,                // advanced
  saturated,         // advanced; the voltage or torque limit was active during the step
  invalid_dt,        // dt not finite or <= 0: state unchanged
  invalid_input,     // command or load torque not finite: state unchanged
  mode_unavailable,  // voltage command without usable DcMotorParams: state unchanged
};

// True when the step advanced the state.
constexpr bool advanced(StepStatus s) {
  return s == StepStatus::ok || s == StepStatus::saturated;
}

struct DriveState {
  double motor_position = 0;  // theta_m, rad
  double motor_velocity = 0;  // thetadot_m, rad/s
  double joint_position = 0;  // rad (n theta_m without backlash)
  double joint_velocity = 0;  // rad/s (0 inside the backlash dead band)
  double motor_torque = 0;    // T_M after saturation at the end of the step, N m
  double current = 0;         // A; T_M / k_t (0 in torque mode when k_t is not set)
};

// What an encoder reports: quantised, noisy.
struct DriveMeasurement {
  double joint_position;  // rad
  double joint_velocity;  // rad/s
};

class Drive {
 public:
  explicit Drive(const DriveParams& params);  // validates; throws std::invalid_argument

  // Place the drive at rest (or moving) at the given joint state. With backlash
  // and a nonzero velocity the teeth are in contact on the moving side; at rest
  // the motor sits in the middle of the dead band.
  void reset(double joint_position, double joint_velocity = 0.0);

  // Advance by dt (s) with the command held constant (zero-order hold).
  // command: N m at the motor (torque mode) or V (voltage mode).
  // load_torque_joint: torque the load demands at the JOINT (N m), mapped to the
  // motor as T_weq = n * load_torque_joint.
  [[nodiscard]] StepStatus step(double command, CommandMode mode, double load_torque_joint,
                                double dt);

  // The motor torque T_M (N m, after the voltage and torque saturations) this
  // command produces at the given motor speed (rad/s), as step() evaluates it.
  // No state change. Voltage mode without usable DcMotorParams returns 0. Used
  // by the coupled plant (arm_plant.hpp) to evaluate the drive at trial states.
  double motor_torque(double command, CommandMode mode, double motor_velocity) const;

  const DriveState& state() const { return state_; }
  const DriveParams& params() const { return params_; }
  bool voltage_mode_available() const { return voltage_ok_; }

  // Quantisation + seeded noise; advances the noise generator.
  DriveMeasurement measure();

 private:
  struct Law;
  Law make_law(double command, CommandMode mode, bool& saturated) const;
  double motor_torque_at(const Law& law, double motor_velocity) const;
  void apply_backlash(double du);
  double gaussian();

  DriveParams params_;
  bool voltage_ok_ = false;
  DriveState state_{};
  double play_ = 0;  // backlash: n theta_m - joint, in [-b/2, b/2]; +-b/2 = teeth in contact
  std::array<std::uint64_t, 4> rng_{};
  double spare_gaussian_ = 0;
  bool has_spare_ = false;
};

}  // namespace armstack::plant
