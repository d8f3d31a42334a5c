#include "armstack/services/arm_load.hpp"

#include "armstack/config/error.hpp"

namespace armstack::services {

plant::LoadModel load_model(const config::RobotConfig& robot, double model_scale) {
  if (!robot.proto.has_load()) return plant::NoLoad{};
  const auto& load = robot.proto.load();
  plant::LoadModel model;
  if (robot.kind == config::RobotKind::arm3r) {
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
    model = p;
  } else {
    plant::FiveBarInertial p;
    p.geometry = config::five_bar_geometry(robot);
    p.kappa = robot.proto.five_bar().assembly_mode_kappa();
    p.m1 = model_scale * load.link_mass_kg(0);
    p.m2 = model_scale * load.link_mass_kg(1);
    p.m3 = model_scale * load.link_mass_kg(2);
    p.m4 = model_scale * load.link_mass_kg(3);
    p.payload_kg = model_scale * load.payload_kg();
    p.gravity = Eigen::Vector2d(0.0, -load.gravity_m_s2());
    // Near a type-2 singularity M grows like 1/sin^2: stop there (arm_plant.hpp).
    p.type2_tolerance = 1e-2;
    model = p;
  }
  try {
    plant::validate(model);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(robot.path.string() + ": load: " + e.what());
  }
  return model;
}

std::optional<ArmLoad> ArmLoad::from_config(const config::RobotConfig& robot, double model_scale) {
  if (!robot.proto.has_load()) return std::nullopt;
  return ArmLoad(load_model(robot, model_scale));
}

void ArmLoad::torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                      const Eigen::VectorXd& qdd, Eigen::VectorXd& out) const {
  if (const auto* arm = std::get_if<plant::Arm3RInertial>(&model_)) {
    const plant::Arm3RDynamicsTerms d = plant::arm3r_dynamics(*arm, q, qd);
    out = d.M * Eigen::Vector3d(qdd) + d.C * Eigen::Vector3d(qd) + d.gravity;
    return;
  }
  if (const auto* five = std::get_if<plant::FiveBarInertial>(&model_)) {
    const auto d = plant::fivebar_dynamics(*five, q, qd);
    if (d) {
      out = d->M * Eigen::Vector2d(qdd) + d->C * Eigen::Vector2d(qd) + d->gravity;
      return;
    }
  }
  out.setZero();
}

}  // namespace armstack::services
