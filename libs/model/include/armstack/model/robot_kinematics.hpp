#pragma once
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "armstack/config/robot.hpp"
#include "armstack/kinematics/arm3r.hpp"
#include "armstack/model/ik_answer.hpp"

namespace armstack::model {

struct CartesianState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m (five-bar: z = 0)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2
};

struct JointState {
  Eigen::VectorXd position, velocity, acceleration;
};

class RobotKinematics {
 public:
  virtual ~RobotKinematics() = default;
  [[nodiscard]] virtual Eigen::Index dof() const = 0;
  // End-effector position; five-bar: z = 0. Error for a five-bar pose that
  // cannot be assembled.
  [[nodiscard]] virtual kinematics::Expected<Eigen::Vector3d> forward(
      const Eigen::VectorXd& q) const = 0;
  // Joint position, velocity and acceleration for a Cartesian state, on the
  // branch nearest to `current` (3R) or the configured working mode (five-bar),
  // within the config's joint limits.
  [[nodiscard]] kinematics::Expected<JointState> inverse(const CartesianState& target,
                                                         const Eigen::VectorXd& current) const;
  // The same into `out`, whose vectors are reused: no allocation once they
  // have dof() entries (a path solves hundreds of points per goal).
  [[nodiscard]] virtual std::optional<kinematics::Error> inverse_into(
      const CartesianState& target, const Eigen::VectorXd& current, JointState& out) const = 0;
  // End-effector position, velocity and acceleration of a moving joint state
  // (J qd and J qdd + Jdot qd).
  [[nodiscard]] virtual kinematics::Expected<CartesianState> forward_state(
      const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) const = 0;
  // Every solution, labelled, with the config's joint limits flagged.
  [[nodiscard]] virtual kinematics::Expected<IkAnswer> solve_all(const IkQuery& query) const = 0;
};

std::unique_ptr<RobotKinematics> make_kinematics(const config::RobotConfig& robot);

// Joint values along a path, point after point: entry [i * dof + j] is joint
// j at point i, as the joint trajectory message lays them out.
struct JointPath {
  std::vector<double> positions, velocities, accelerations;
};

struct PathFailure {
  size_t point = 0;
  kinematics::Error error;
};

// Every point of `path` on the branch nearest the point before it (the first:
// nearest `seed`), so that the joint path is continuous. The first point that
// has no solution ends it.
[[nodiscard]] std::optional<PathFailure> solve_path(const RobotKinematics& kinematics,
                                                    std::span<const CartesianState> path,
                                                    const Eigen::VectorXd& seed, JointPath& out);

}  // namespace armstack::model
