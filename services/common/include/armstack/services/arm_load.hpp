#pragma once
// The arm's rigid-body load on its joints, M(q) qdd + C(q, qd) qd + g(q), from
// the robot config's `load { … }`: what the controller feeds forward (scaled
// by controller_model_scale, to test a wrong model) and what the simulated
// drives integrate.
#include <Eigen/Core>
#include <optional>

#include "armstack/config/robot.hpp"
#include "armstack/plant/arm3r_dynamics.hpp"

namespace armstack::services {

class ArmLoad {
 public:
  // None when the config has no load; `model_scale` multiplies the masses and
  // inertia (1 for the plant, controller_model_scale for the controller).
  static std::optional<ArmLoad> from_config(const config::RobotConfig& robot, double model_scale);
  // Joint-side torques the load needs at (q, qd, qdd), N m.
  [[nodiscard]] Eigen::VectorXd torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                        const Eigen::VectorXd& qdd) const;

 private:
  explicit ArmLoad(const plant::Arm3RInertial& arm3r) : arm3r_(arm3r) {}
  plant::Arm3RInertial arm3r_;
};

}  // namespace armstack::services
