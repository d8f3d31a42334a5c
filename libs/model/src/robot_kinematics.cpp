#include "armstack/model/robot_kinematics.hpp"

#include "armstack/kinematics/fivebar.hpp"

namespace armstack::model {

namespace {

class Arm3RKinematics final : public RobotKinematics {
 public:
  explicit Arm3RKinematics(const config::RobotConfig& robot)
      : geometry_(config::arm3r_geometry(robot)), limits_(config::arm3r_limits(robot)) {}

  [[nodiscard]] Eigen::Index dof() const override { return 3; }

  [[nodiscard]] kinematics::Expected<Eigen::Vector3d> forward(
      const Eigen::VectorXd& q) const override {
    return kinematics::arm3r_forward(geometry_, Eigen::Vector3d(q.head<3>()));
  }

  [[nodiscard]] std::optional<kinematics::Error> inverse_into(const CartesianState& target,
                                                              const Eigen::VectorXd& current,
                                                              JointState& out) const override {
    kinematics::Arm3RIkRequest request;
    request.position = target.position;
    request.velocity = target.velocity;
    request.acceleration = target.acceleration;
    request.seed_yaw = current[0];
    auto solution = kinematics::arm3r_solve_nearest(geometry_, request,
                                                    Eigen::Vector3d(current.head<3>()), &limits_);
    if (!solution) return solution.error();
    out.position = solution->q;
    out.velocity = solution->qd;
    out.acceleration = solution->qdd;
    return std::nullopt;
  }

  [[nodiscard]] kinematics::Expected<IkAnswer> solve_all(const IkQuery& query) const override {
    return model::solve_all(geometry_, &limits_, query);
  }

  [[nodiscard]] kinematics::Expected<CartesianState> forward_state(
      const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
      const Eigen::VectorXd& qdd) const override {
    const Eigen::Vector3d q3 = q.head<3>(), qd3 = qd.head<3>(), qdd3 = qdd.head<3>();
    CartesianState s;
    s.position = kinematics::arm3r_forward(geometry_, q3);
    s.velocity = kinematics::arm3r_forward_velocity(geometry_, q3, qd3);
    s.acceleration = kinematics::arm3r_forward_acceleration(geometry_, q3, qd3, qdd3);
    return s;
  }

 private:
  kinematics::Arm3RGeometry geometry_;
  kinematics::JointLimits3 limits_;
};

class FiveBarKinematics final : public RobotKinematics {
 public:
  explicit FiveBarKinematics(const config::RobotConfig& robot)
      : geometry_(config::five_bar_geometry(robot)),
        limits_(config::five_bar_limits(robot)),
        mode_{robot.proto.five_bar().working_mode_s1(), robot.proto.five_bar().working_mode_s4()},
        kappa_(robot.proto.five_bar().assembly_mode_kappa()) {}

  [[nodiscard]] Eigen::Index dof() const override { return 2; }

  [[nodiscard]] kinematics::Expected<Eigen::Vector3d> forward(
      const Eigen::VectorXd& q) const override {
    auto fk = kinematics::fivebar_forward(geometry_, Eigen::Vector2d(q.head<2>()), kappa_);
    if (!fk) return fk.error();
    return Eigen::Vector3d(fk->xy.x(), fk->xy.y(), 0.0);
  }

  [[nodiscard]] std::optional<kinematics::Error> inverse_into(const CartesianState& target,
                                                              const Eigen::VectorXd&,
                                                              JointState& out) const override {
    kinematics::FiveBarIkRequest request;
    request.position = target.position.head<2>();
    request.velocity = Eigen::Vector2d(target.velocity.head<2>());
    request.acceleration = Eigen::Vector2d(target.acceleration.head<2>());
    auto solution = kinematics::fivebar_solve(geometry_, request, mode_, &limits_);
    if (!solution) return solution.error();
    out.position = solution->q;
    out.velocity = solution->qd;
    out.acceleration = solution->qdd;
    return std::nullopt;
  }

  [[nodiscard]] kinematics::Expected<IkAnswer> solve_all(const IkQuery& query) const override {
    return model::solve_all(geometry_, &limits_, query);
  }

  [[nodiscard]] kinematics::Expected<CartesianState> forward_state(
      const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
      const Eigen::VectorXd& qdd) const override {
    const Eigen::Vector2d q2 = q.head<2>(), qd2 = qd.head<2>(), qdd2 = qdd.head<2>();
    auto fk = kinematics::fivebar_forward(geometry_, q2, kappa_);
    if (!fk) return fk.error();
    auto v = kinematics::fivebar_forward_velocity(geometry_, q2, fk->xy, qd2);
    if (!v) return v.error();
    auto a = kinematics::fivebar_forward_acceleration(geometry_, q2, fk->xy, qd2, qdd2);
    if (!a) return a.error();
    CartesianState s;
    s.position = {fk->xy.x(), fk->xy.y(), 0.0};
    s.velocity = {v->x(), v->y(), 0.0};
    s.acceleration = {a->x(), a->y(), 0.0};
    return s;
  }

 private:
  kinematics::FiveBarGeometry geometry_;
  kinematics::JointLimits2 limits_;
  kinematics::FiveBarMode mode_;
  int kappa_;
};

}  // namespace

kinematics::Expected<JointState> RobotKinematics::inverse(const CartesianState& target,
                                                          const Eigen::VectorXd& current) const {
  JointState out;
  if (auto e = inverse_into(target, current, out)) return std::move(*e);
  return out;
}

std::optional<PathFailure> solve_path(const RobotKinematics& kinematics,
                                      std::span<const CartesianState> path,
                                      const Eigen::VectorXd& seed, JointPath& out) {
  const auto dof = static_cast<size_t>(kinematics.dof());
  out.positions.resize(path.size() * dof);
  out.velocities.resize(path.size() * dof);
  out.accelerations.resize(path.size() * dof);
  JointState solution{seed, seed, seed};  // sized once; every point reuses it
  Eigen::VectorXd current = seed;
  for (size_t i = 0; i < path.size(); ++i) {
    if (auto e = kinematics.inverse_into(path[i], current, solution)) {
      return PathFailure{i, std::move(*e)};
    }
    current = solution.position;
    for (size_t j = 0; j < dof; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      out.positions[i * dof + j] = solution.position[jj];
      out.velocities[i * dof + j] = solution.velocity[jj];
      out.accelerations[i * dof + j] = solution.acceleration[jj];
    }
  }
  return std::nullopt;
}

std::unique_ptr<RobotKinematics> make_kinematics(const config::RobotConfig& robot) {
  if (robot.kind == config::RobotKind::five_bar) return std::make_unique<FiveBarKinematics>(robot);
  return std::make_unique<Arm3RKinematics>(robot);
}

}  // namespace armstack::model
