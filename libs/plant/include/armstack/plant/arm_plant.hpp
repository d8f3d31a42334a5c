#pragma once
// Coupled arm plant: N geared drives (drive.hpp) loaded by the rigid-body
// dynamics of the arm they move (arm3r_dynamics.hpp, fivebar_dynamics.hpp), or
// independent drives (NoLoad).
//
// Units: SI. Joint side rad, rad/s, rad/s^2, N m; motor commands as Drive::step
// (N m at the motor, or V); dt s. Joint j is drive j: the 3R arm's q = (phi10,
// phi20, theta), the five-bar's q = (theta1, theta4).
//
// Model. Drive j at its joint (theta_j = n_j theta_m,j, D_j = J_eq,j / n_j^2):
//   D_j qdd_j + (B_eq,j / n_j^2) qd_j + (T_c,j / n_j) sign(qd_j) + T_w,j = T_M,j / n_j
// and the load torque is the arm's inverse dynamics, T_w = M(q) qdd + C(q, qd) qd
// + g(q), so the joints couple through M:
//   (D + M) qdd = T_M / n - (B_eq / n^2) qd - (T_c / n) sign(qd) - C qd - g.
//
// Integration. Each Drive keeps its exact event-handling integrator (Coulomb
// stick/slip, backlash, saturation, back-EMF), which needs a load torque held
// constant over an interval. A control step dt is split into `substeps` equal
// sub-steps h, and each joint's load torque over a sub-step is chosen by an
// explicit midpoint splitting:
//   1. coupled qdd at the sub-step start, T_w0 = M qdd + C qd + g;
//   2. copies of the drives advanced by h/2 with T_w0 (exactly);
//   3. coupled qdd and T_w,mid at that midpoint state;
//   4. the drives advanced by h with T_w,mid.
// T_w,mid is the load at t + h/2 up to O(h^2), so the sub-step is locally third
// order and the scheme second order in h (measured: halving h divides the
// trajectory difference by ~4) wherever the motion is smooth. The commands are
// held over dt (zero-order hold, as Drive::step). Friction and backlash events
// stay exact inside each drive; at an event the load torque is only first-order
// accurate for that sub-step.
//
// Coupled acceleration at a state. The load sees each joint at its position
// joint_position (after backlash) and at the lumped velocity n theta_m dot (the
// drive model lumps load inertia and load torque at the motor; without backlash
// this is the joint velocity). Coulomb friction: a joint whose motor is at rest
// starts "stuck" (qdd_j = 0); if the friction needed to hold it, |T_M/n - T_w,j|,
// exceeds T_c / n it is released with friction opposing that torque and the
// system re-solved (an active-set iteration that only releases: at most N + 1
// solves of an SPD system of size N <= 3). Drive::step makes the exact stick
// decision itself with the resulting T_w.
//
// With NoLoad each control step is exactly Drive::step(command, mode, 0, dt) per
// joint: bit for bit the independent drives (no sub-steps).
//
// Failure: a five-bar state without a valid passive solution (no assembly, or a
// type-2 singularity: see fivebar_dynamics.hpp) anywhere in the step returns
// PlantStatus::load_error and leaves the whole plant unchanged; last_error()
// says why. The reduced model cannot traverse a type-2 singularity (that would
// change the assembly mode). Near one M grows like 1 / |sin|^2 (|sin| the
// FiveBarInertial type-2 measure), the load becomes stiff and the splitting loses
// accuracy (a run into it "bounces" with a spurious energy loss), so a plant
// should stop well before: set FiveBarInertial::type2_tolerance to about 1e-2.
// Where the type-2 set is isolated points (2 l0 + l1 + l4 = l2 + l3, as in
// deploy/robots/fivebar.pbtxt) a step can pass over one undetected.
//
// step() does not allocate (NoLoad any N; loads use fixed-capacity 3x3 storage)
// except to build an error message, and does not throw. The constructor throws
// std::invalid_argument on invalid parameters.

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "armstack/plant/arm3r_dynamics.hpp"
#include "armstack/plant/drive.hpp"
#include "armstack/plant/fivebar_dynamics.hpp"

namespace armstack::plant {

struct NoLoad {};  // independent drives (today's motor_driver behaviour)

// The rigid-body load: none, the 3R arm (3 joints), the five-bar (2 joints; its
// geometry, assembly mode and gravity are inside FiveBarInertial; leave the
// rotor inertias 0 there: the drives' J_eq already hold the rotors).
using LoadModel = std::variant<NoLoad, Arm3RInertial, FiveBarInertial>;

// Number of joints the load model needs; 0 for NoLoad (any number).
int load_joint_count(const LoadModel& load);

// Throws std::invalid_argument when the model's parameters are invalid
// (validate() of Arm3RInertial / FiveBarInertial).
void validate(const LoadModel& load);

struct ArmPlantOptions {
  int substeps = 4;  // equal sub-steps per step() with a load, >= 1
};

enum class PlantStatus {
  ok,                // advanced
  saturated,         // advanced; some drive's voltage or torque limit was active
  invalid_dt,        // dt not finite or <= 0: state unchanged
  invalid_input,     // wrong vector size or non-finite value: state unchanged
  mode_unavailable,  // voltage command and some drive without DcMotorParams: unchanged
  load_error,        // the rigid-body load has no solution (see last_error()): unchanged
};

constexpr bool advanced(PlantStatus s) {
  return s == PlantStatus::ok || s == PlantStatus::saturated;
}

class ArmPlant {
 public:
  // One DriveParams per joint; the load's joint count must match. Throws
  // std::invalid_argument. Starts at rest at q = 0 (if the load admits it;
  // otherwise call reset before stepping).
  explicit ArmPlant(std::vector<DriveParams> drives, LoadModel load = NoLoad{},
                    ArmPlantOptions options = {});

  int size() const { return static_cast<int>(drives_.size()); }
  const LoadModel& load() const { return load_; }
  const ArmPlantOptions& options() const { return options_; }

  // Place every drive at the joint state (Drive::reset). qd defaults to rest.
  // invalid_input / load_error leave the plant unchanged. Accelerations and load
  // torques after a reset are those of a zero motor torque.
  PlantStatus reset(const Eigen::VectorXd& q);
  PlantStatus reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

  // Advance by dt with the motor commands (one per joint) held constant.
  [[nodiscard]] PlantStatus step(const Eigen::VectorXd& motor_command, CommandMode mode, double dt);

  // State after the last reset/step. Velocities are the drives' joint velocities
  // (0 in a backlash dead band). Accelerations and load torques are the coupled
  // qdd and T_w = M qdd + C qd + g at the current state under the last command.
  const Eigen::VectorXd& joint_positions() const { return q_; }
  const Eigen::VectorXd& joint_velocities() const { return qd_; }
  const Eigen::VectorXd& joint_accelerations() const { return qdd_; }
  const Eigen::VectorXd& load_torques() const { return load_torque_; }           // joint side, N m
  const Eigen::VectorXd& motor_torques() const { return motor_torque_; }         // T_M, N m
  const std::vector<StepStatus>& joint_status() const { return joint_status_; }  // last step

  const Drive& drive(int j) const { return drives_[j]; }
  DriveMeasurement measure(int j) { return drives_[j].measure(); }  // Drive::measure

  // Energies (J) at the current state: the arm's kinetic energy 1/2 v^T M(q) v
  // (v the lumped joint velocities), its potential energy (arm3r_potential_energy
  // / fivebar_potential_energy; 0 for NoLoad) and the drives' sum 1/2 J_eq
  // thetadot_m^2.
  double load_kinetic_energy() const;
  double load_potential_energy() const;
  double drive_kinetic_energy() const;

  const std::string& last_error() const { return last_error_; }

 private:
  PlantStatus check_inputs(const Eigen::VectorXd& command, CommandMode mode, double dt) const;
  bool coupled(const std::vector<Drive>& drives, const Eigen::VectorXd& command, CommandMode mode,
               Eigen::VectorXd& qdd, Eigen::VectorXd& load_torque);
  void publish(const Eigen::VectorXd& qdd, const Eigen::VectorXd& load_torque);

  std::vector<Drive> drives_;
  LoadModel load_;
  ArmPlantOptions options_;
  bool has_load_ = false;
  // Step workspace (sized once).
  std::vector<Drive> work_, trial_;
  Eigen::VectorXd q_, qd_, qdd_, load_torque_, motor_torque_;
  Eigen::VectorXd scratch_q_, scratch_v_, tw_, tw_mid_, acc_, zero_command_;
  std::vector<StepStatus> joint_status_;
  std::string last_error_;
};

// Joint j's load torque for a joint simulated on its own (e.g. one process per
// joint, each with its own Drive), from the latest known states of the others.
//
// Approximation. Row j of the coupled system is solved for joint j alone:
//   (D_j + M_jj) qdd_j = T_M,j / n_j - (B_j / n_j^2) qd_j - friction_j
//                        - sum_{k != j} M_jk qdd_k - (C qd + g)_j
//   T_w,j = M_jj qdd_j + sum_{k != j} M_jk qdd_k + (C qd + g)_j
// Joint j's own inertia is treated implicitly (through its own drive and
// command: stable for any M_jj / D_j), the others enter through their latest
// positions, velocities and an ESTIMATE of their accelerations. The error in
// T_w,j is about sum_k M_jk (qdd_k - estimate_k) / (1 + M_jj / D_j) plus the
// effect of the others' state being one exchange old. Estimates: the backward
// difference of the others' last two velocity samples (lags by half a sample,
// noise / dt) or 0 (neglects the others' inertial reaction; exact at rest or in
// uniform motion). With the exact accelerations of the coupled solution the result
// equals ArmPlant's load torque. The five-bar's errors are those of
// fivebar_dynamics.
class JointLoadModel {
 public:
  JointLoadModel(LoadModel load, int joint);  // throws std::invalid_argument

  int joint() const { return joint_; }
  int size() const { return load_joint_count(load_); }  // 0 for NoLoad
  const LoadModel& load() const { return load_; }

  // (M(q) qdd + C(q, qd) qd + g(q))_j with every acceleration given.
  [[nodiscard]] Expected<double> load_torque(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd) const;

  // Own acceleration solved implicitly (see above). Entry j of q and qd is
  // replaced by the drive's own state (joint position, lumped velocity) and entry
  // j of qdd_others is ignored. command / mode: what this joint's drive applies
  // over the coming step. Coulomb friction of a drive at rest is handled as in
  // ArmPlant (stuck unless the holding torque exceeds T_c / n).
  [[nodiscard]] Expected<double> load_torque(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd_others, const Drive& drive,
                                             double command, CommandMode mode) const;

 private:
  LoadModel load_;
  int joint_;
};

}  // namespace armstack::plant
