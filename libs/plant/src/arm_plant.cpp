// Coupled arm plant; see arm_plant.hpp for the model and the splitting scheme.

#include "armstack/plant/arm_plant.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace armstack::plant {
namespace {

// Rigid-body loads have at most three joints: fixed capacity, no heap.
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;

double sign(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

// M(q) and h = C(q, v) v + g(q) of a rigid-body load (not NoLoad).
std::optional<Error> rigid_body(const LoadModel& load, const double* q, const double* v,
                                SmallMatrix& m, SmallVector& h) {
  if (const auto* arm = std::get_if<Arm3RInertial>(&load)) {
    const Eigen::Vector3d q3 = Eigen::Map<const Eigen::Vector3d>(q);
    const Eigen::Vector3d v3 = Eigen::Map<const Eigen::Vector3d>(v);
    const Arm3RDynamicsTerms d = arm3r_dynamics(*arm, q3, v3);
    m = d.M;
    h = d.C * v3 + d.gravity;
    return std::nullopt;
  }
  const auto& fb = std::get<FiveBarInertial>(load);
  const Eigen::Vector2d q2 = Eigen::Map<const Eigen::Vector2d>(q);
  const Eigen::Vector2d v2 = Eigen::Map<const Eigen::Vector2d>(v);
  auto d = fivebar_dynamics(fb, q2, v2);
  if (!d) return d.error();
  m = d->M;
  h = d->C * v2 + d->gravity;
  return std::nullopt;
}

// Drive j at the joint side, at its current state, under a command.
struct JointTerms {
  double position;  // joint position (after backlash), rad
  double velocity;  // lumped joint velocity n thetadot_m, rad/s
  double inertia;   // D = J_eq / n^2, kg m^2
  double drive;     // T_M / n - (B_eq / n^2) velocity, N m
  double friction;  // T_c / n, N m
};

JointTerms joint_terms(const Drive& d, double command, CommandMode mode) {
  const DriveParams& p = d.params();
  const double n = p.gear_ratio;
  const double w = d.state().motor_velocity;
  const double tm = d.motor_torque(command, mode, w);
  return {d.state().joint_position, n * w, p.j_eq / (n * n), (tm - p.b_eq * w) / n,
          p.coulomb_friction_nm / n};
}

// inertia qdd = b - friction sign(qdd-direction), with stiction at rest.
double scalar_acceleration(double inertia, double b, double friction, double velocity) {
  if (velocity != 0.0) return (b - friction * sign(velocity)) / inertia;
  if (std::abs(b) <= friction) return 0.0;
  return (b - friction * sign(b)) / inertia;
}

// a qdd = b - f, a SPD; f_j = friction_j sign(velocity_j) for moving joints; a
// joint at rest is held (qdd_j = 0) unless its holding torque exceeds its
// friction (active set, releases only; see the header).
void solve_with_friction(const SmallMatrix& a, SmallVector b, const SmallVector& friction,
                         const SmallVector& velocity, SmallVector& qdd) {
  const int n = static_cast<int>(a.rows());
  std::array<bool, 3> stuck{};
  for (int j = 0; j < n; ++j) {
    if (velocity(j) != 0.0) {
      b(j) -= friction(j) * sign(velocity(j));
    } else {
      stuck[j] = friction(j) > 0.0;
    }
  }
  for (int iter = 0; iter <= n; ++iter) {
    SmallMatrix aw = a;
    SmallVector bw = b;
    for (int j = 0; j < n; ++j) {
      if (!stuck[j]) continue;
      aw.row(j).setZero();
      aw.col(j).setZero();
      aw(j, j) = 1.0;
      bw(j) = 0.0;
    }
    qdd = Eigen::LLT<SmallMatrix>(aw).solve(bw);
    bool released = false;
    for (int j = 0; j < n; ++j) {
      if (!stuck[j]) continue;
      const double hold = b(j) - a.row(j).dot(qdd);  // qdd(j) = 0
      if (std::abs(hold) > friction(j)) {
        b(j) -= friction(j) * sign(hold);
        stuck[j] = false;
        released = true;
      }
    }
    if (!released) return;
  }
}

bool all_finite(const Eigen::VectorXd& v) {
  return v.allFinite();
}

}  // namespace

int load_joint_count(const LoadModel& load) {
  if (std::holds_alternative<Arm3RInertial>(load)) return 3;
  if (std::holds_alternative<FiveBarInertial>(load)) return 2;
  return 0;
}

void validate(const LoadModel& load) {
  if (const auto* a = std::get_if<Arm3RInertial>(&load)) validate(*a);
  if (const auto* f = std::get_if<FiveBarInertial>(&load)) validate(*f);
}

ArmPlant::ArmPlant(std::vector<DriveParams> drives, LoadModel load, ArmPlantOptions options)
    : load_(std::move(load)), options_(options) {
  if (drives.empty()) throw std::invalid_argument("ArmPlant needs at least one drive");
  validate(load_);
  const int need = load_joint_count(load_);
  if (need != 0 && need != static_cast<int>(drives.size())) {
    throw std::invalid_argument("ArmPlant: the load model has " + std::to_string(need) +
                                " joints but " + std::to_string(drives.size()) +
                                " drives were given");
  }
  if (options_.substeps < 1) {
    throw std::invalid_argument("ArmPlantOptions.substeps must be >= 1 (got " +
                                std::to_string(options_.substeps) + ")");
  }
  has_load_ = need != 0;
  drives_.reserve(drives.size());
  for (const DriveParams& p : drives) drives_.emplace_back(p);
  work_ = drives_;
  trial_ = drives_;
  const Eigen::Index n = static_cast<Eigen::Index>(drives_.size());
  for (Eigen::VectorXd* v : {&q_, &qd_, &qdd_, &load_torque_, &motor_torque_, &scratch_q_,
                             &scratch_v_, &tw_, &tw_mid_, &acc_, &zero_command_}) {
    v->setZero(n);
  }
  joint_status_.assign(drives_.size(), StepStatus::ok);
  (void)reset(Eigen::VectorXd::Zero(n));  // a load without an assembly at 0 reports it there
}

PlantStatus ArmPlant::reset(const Eigen::VectorXd& q) {
  return reset(q, zero_command_);
}

PlantStatus ArmPlant::reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  if (q.size() != size() || qd.size() != size() || !all_finite(q) || !all_finite(qd)) {
    last_error_ =
        "ArmPlant::reset: expected " + std::to_string(size()) + " finite positions and velocities";
    return PlantStatus::invalid_input;
  }
  work_ = drives_;
  for (int j = 0; j < size(); ++j) work_[j].reset(q(j), qd(j));
  if (!coupled(work_, zero_command_, CommandMode::torque, acc_, tw_)) {
    return PlantStatus::load_error;
  }
  drives_.swap(work_);
  std::fill(joint_status_.begin(), joint_status_.end(), StepStatus::ok);
  publish(acc_, tw_);
  last_error_.clear();
  return PlantStatus::ok;
}

PlantStatus ArmPlant::check_inputs(const Eigen::VectorXd& command, CommandMode mode,
                                   double dt) const {
  if (!std::isfinite(dt) || dt <= 0.0 || !(dt / options_.substeps > 0.0)) {
    return PlantStatus::invalid_dt;
  }
  if (command.size() != size() || !all_finite(command)) return PlantStatus::invalid_input;
  if (mode == CommandMode::voltage) {
    for (const Drive& d : drives_) {
      if (!d.voltage_mode_available()) return PlantStatus::mode_unavailable;
    }
  }
  return PlantStatus::ok;
}

bool ArmPlant::coupled(const std::vector<Drive>& drives, const Eigen::VectorXd& command,
                       CommandMode mode, Eigen::VectorXd& qdd, Eigen::VectorXd& load_torque) {
  const int n = size();
  if (!has_load_) {
    for (int j = 0; j < n; ++j) {
      const JointTerms t = joint_terms(drives[j], command(j), mode);
      qdd(j) = scalar_acceleration(t.inertia, t.drive, t.friction, t.velocity);
      load_torque(j) = 0.0;
    }
    return true;
  }
  SmallVector inertia(n), b(n), friction(n), velocity(n);
  for (int j = 0; j < n; ++j) {
    const JointTerms t = joint_terms(drives[j], command(j), mode);
    scratch_q_(j) = t.position;
    scratch_v_(j) = t.velocity;
    inertia(j) = t.inertia;
    b(j) = t.drive;
    friction(j) = t.friction;
    velocity(j) = t.velocity;
  }
  SmallMatrix m;
  SmallVector h;
  if (auto e = rigid_body(load_, scratch_q_.data(), scratch_v_.data(), m, h)) {
    last_error_ = std::move(e->message);
    return false;
  }
  SmallMatrix a = m;
  a.diagonal() += inertia;
  SmallVector acc(n);
  solve_with_friction(a, b - h, friction, velocity, acc);
  const SmallVector tw = m * acc + h;
  if (!acc.allFinite() || !tw.allFinite()) {
    last_error_ = "ArmPlant: the coupled acceleration is not finite";
    return false;
  }
  qdd = acc;
  load_torque = tw;
  return true;
}

void ArmPlant::publish(const Eigen::VectorXd& qdd, const Eigen::VectorXd& load_torque) {
  for (int j = 0; j < size(); ++j) {
    const DriveState& s = drives_[j].state();
    q_(j) = s.joint_position;
    qd_(j) = s.joint_velocity;
    motor_torque_(j) = s.motor_torque;
  }
  qdd_ = qdd;
  load_torque_ = load_torque;
}

PlantStatus ArmPlant::step(const Eigen::VectorXd& command, CommandMode mode, double dt) {
  if (const PlantStatus s = check_inputs(command, mode, dt); s != PlantStatus::ok) return s;
  const int n = size();
  bool saturated = false;
  if (!has_load_) {
    for (int j = 0; j < n; ++j) {
      joint_status_[j] = drives_[j].step(command(j), mode, 0.0, dt);
      saturated = saturated || joint_status_[j] == StepStatus::saturated;
    }
    (void)coupled(drives_, command, mode, acc_, tw_);
    publish(acc_, tw_);
    return saturated ? PlantStatus::saturated : PlantStatus::ok;
  }

  // Work on copies so that a failure anywhere leaves the plant unchanged.
  std::array<StepStatus, 3> status{StepStatus::ok, StepStatus::ok, StepStatus::ok};
  work_ = drives_;
  const double h = dt / options_.substeps;
  for (int sub = 0; sub < options_.substeps; ++sub) {
    if (!coupled(work_, command, mode, acc_, tw_)) return PlantStatus::load_error;
    trial_ = work_;
    for (int j = 0; j < n; ++j) {
      if (!advanced(trial_[j].step(command(j), mode, tw_(j), 0.5 * h))) {
        last_error_ = "ArmPlant: drive " + std::to_string(j) + " rejected the load torque";
        return PlantStatus::load_error;
      }
    }
    if (!coupled(trial_, command, mode, acc_, tw_mid_)) return PlantStatus::load_error;
    for (int j = 0; j < n; ++j) {
      const StepStatus s = work_[j].step(command(j), mode, tw_mid_(j), h);
      if (!advanced(s)) {
        last_error_ = "ArmPlant: drive " + std::to_string(j) + " rejected the load torque";
        return PlantStatus::load_error;
      }
      if (s == StepStatus::saturated) status[j] = s;
    }
  }
  if (!coupled(work_, command, mode, acc_, tw_)) return PlantStatus::load_error;
  drives_.swap(work_);
  for (int j = 0; j < n; ++j) {
    joint_status_[j] = status[j];
    saturated = saturated || status[j] == StepStatus::saturated;
  }
  publish(acc_, tw_);
  return saturated ? PlantStatus::saturated : PlantStatus::ok;
}

double ArmPlant::load_kinetic_energy() const {
  if (!has_load_) return 0.0;
  Eigen::Vector3d q = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  for (int j = 0; j < size(); ++j) {
    q(j) = drives_[j].state().joint_position;
    v(j) = drives_[j].params().gear_ratio * drives_[j].state().motor_velocity;
  }
  if (const auto* a = std::get_if<Arm3RInertial>(&load_)) return arm3r_kinetic_energy(*a, q, v);
  return fivebar_kinetic_energy(std::get<FiveBarInertial>(load_), q.head<2>(), v.head<2>())
      .value_or(std::numeric_limits<double>::quiet_NaN());
}

double ArmPlant::load_potential_energy() const {
  if (!has_load_) return 0.0;
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  for (int j = 0; j < size(); ++j) q(j) = drives_[j].state().joint_position;
  if (const auto* a = std::get_if<Arm3RInertial>(&load_)) return arm3r_potential_energy(*a, q);
  return fivebar_potential_energy(std::get<FiveBarInertial>(load_), q.head<2>())
      .value_or(std::numeric_limits<double>::quiet_NaN());
}

double ArmPlant::drive_kinetic_energy() const {
  double e = 0.0;
  for (const Drive& d : drives_) {
    const double w = d.state().motor_velocity;
    e += 0.5 * d.params().j_eq * w * w;
  }
  return e;
}

// ---- JointLoadModel ----

JointLoadModel::JointLoadModel(LoadModel load, int joint) : load_(std::move(load)), joint_(joint) {
  validate(load_);
  const int n = load_joint_count(load_);
  if (joint < 0 || (n != 0 && joint >= n)) {
    throw std::invalid_argument("JointLoadModel: joint " + std::to_string(joint) +
                                " outside the load model's " + std::to_string(n) + " joints");
  }
}

Expected<double> JointLoadModel::load_torque(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd) const {
  const int n = size();
  if (n == 0) return 0.0;
  if (q.size() != n || qd.size() != n || qdd.size() != n || !q.allFinite() || !qd.allFinite() ||
      !qdd.allFinite()) {
    return Error{kinematics::ErrorCode::invalid_input,
                 "JointLoadModel: expected " + std::to_string(n) + " finite q, qd, qdd"};
  }
  SmallMatrix m;
  SmallVector h;
  if (auto e = rigid_body(load_, q.data(), qd.data(), m, h)) return std::move(*e);
  const SmallVector a = qdd;
  return m.row(joint_).dot(a) + h(joint_);
}

Expected<double> JointLoadModel::load_torque(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd_others, const Drive& drive,
                                             double command, CommandMode mode) const {
  const int n = size();
  if (n == 0) return 0.0;
  if (q.size() != n || qd.size() != n || qdd_others.size() != n || !std::isfinite(command)) {
    return Error{kinematics::ErrorCode::invalid_input,
                 "JointLoadModel: expected " + std::to_string(n) +
                     " entries of q, qd, qdd_others and a finite command"};
  }
  const int j = joint_;
  const JointTerms t = joint_terms(drive, command, mode);
  SmallVector qs = q, vs = qd, acc = qdd_others;
  qs(j) = t.position;
  vs(j) = t.velocity;
  acc(j) = 0.0;
  if (!qs.allFinite() || !vs.allFinite() || !acc.allFinite()) {
    return Error{kinematics::ErrorCode::invalid_input, "JointLoadModel: non-finite input"};
  }
  SmallMatrix m;
  SmallVector h;
  if (auto e = rigid_body(load_, qs.data(), vs.data(), m, h)) return std::move(*e);
  const double others = m.row(j).dot(acc);  // acc(j) = 0
  const double own =
      scalar_acceleration(t.inertia + m(j, j), t.drive - h(j) - others, t.friction, t.velocity);
  return m(j, j) * own + others + h(j);
}

}  // namespace armstack::plant
