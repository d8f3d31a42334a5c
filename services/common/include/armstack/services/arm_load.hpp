#pragma once
// The arm's rigid-body load on its joints, M(q) qdd + C(q, qd) qd + g(q), from
// the robot config's `load { … }`: what the simulated drives integrate
// (plant::ArmPlant) and what the controller feeds forward (its masses scaled
// by controller_model_scale, to test a wrong model).
#include <Eigen/Core>
#include <optional>

#include "armstack/config/robot.hpp"
#include "armstack/plant/arm_plant.hpp"

namespace armstack::services {

// NoLoad when the config has no load { … }; `model_scale` multiplies every
// mass and inertia. Throws config::ConfigError for an invalid load.
plant::LoadModel load_model(const config::RobotConfig& robot, double model_scale);

class ArmLoad {
 public:
  // None when the config has no load.
  static std::optional<ArmLoad> from_config(const config::RobotConfig& robot, double model_scale);
  // Joint-side torques the load needs at (q, qd, qdd), N m, into `out`
  // (sized once by the caller: this runs every control tick and must not
  // allocate); zero where the model has no solution (a singular five-bar).
  void torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
               Eigen::VectorXd& out) const;

 private:
  explicit ArmLoad(plant::LoadModel model) : model_(std::move(model)) {}
  plant::LoadModel model_;
};

}  // namespace armstack::services
