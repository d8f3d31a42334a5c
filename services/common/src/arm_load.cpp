#include "armstack/services/arm_load.hpp"

#include "armstack/config/error.hpp"

namespace armstack::services {

std::optional<ArmLoad> ArmLoad::from_config(const config::RobotConfig& robot, double model_scale) {
  if (!robot.proto.has_load()) return std::nullopt;
  const auto& load = robot.proto.load();
  if (robot.kind != config::RobotKind::arm3r) {
    throw config::ConfigError(robot.path.string() +
                              ": load { … } is modelled for the arm3r only so far");
  }
  const auto& g = robot.proto.arm3r();
  plant::Arm3RInertial p;
  p.d1 = g.d1_m();
  p.d2 = g.d2_m();
  p.d3 = g.d3_m();
  p.a1 = g.a1_m();
  p.m2 = model_scale * load.link_mass_kg(0);
  p.m3 = model_scale * load.link_mass_kg(1);
  p.payload_kg = model_scale * load.payload_kg();
  p.base_inertia_zz = model_scale * load.base_inertia_zz();
  p.g = load.gravity_m_s2();
  try {
    plant::validate(p);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(robot.path.string() + ": load: " + e.what());
  }
  return ArmLoad(p);
}

Eigen::VectorXd ArmLoad::torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                 const Eigen::VectorXd& qdd) const {
  const plant::Arm3RDynamicsTerms d = plant::arm3r_dynamics(arm3r_, q, qd);
  return d.M * Eigen::Vector3d(qdd) + d.C * Eigen::Vector3d(qd) + d.gravity;
}

}  // namespace armstack::services
