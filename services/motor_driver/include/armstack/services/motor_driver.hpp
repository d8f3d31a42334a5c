#pragma once
// Simulated motor drivers: a geared DC drive per joint, integrated at a fixed
// rate from the latest motor command, publishing joint states. Without fresh
// commands the brake holds the joint.
//
// The arm's rigid-body load (robot config `load { … }`):
// - a driver serving every joint integrates the coupled arm exactly
//   (plant::ArmPlant: M(q) couples the joints);
// - a driver serving some joints (one process per joint) loads each of them
//   with plant::JointLoadModel from the other joints' latest states on DDS:
//   their positions and velocities as published (up to a period old) and their
//   accelerations from velocity differences, its own acceleration solved
//   implicitly. The approximation's error is the others' one-period lag (see
//   libs/plant/arm_plant.hpp; ~1e-4 rad over a 2 s move in its tests).
#include <chrono>
#include <memory>
#include <optional>

#include "armstack/dds/topic.hpp"
#include "armstack/plant/arm_plant.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/services/joint_state_cache.hpp"

namespace armstack::services {

class MotorDriver final : public runtime::Service {
 public:
  explicit MotorDriver(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "motor_driver"; }
  void run(const runtime::StopSource& stop) override;

 private:
  struct Joint {
    uint32_t index;
    plant::Drive drive;  // used when the joints are not all here (else plant_)
    std::optional<plant::JointLoadModel> load;
    double torque_command = 0;
    std::chrono::steady_clock::time_point command_received{};
    bool braked = true;
  };

  void take_commands(std::chrono::steady_clock::time_point now);
  void step_coupled(double dt);
  void step_separately(double dt);
  void publish_states();

  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  dds::Reader<armstack_MotorCommand> commands_;
  dds::Writer<armstack_JointState> states_;
  std::vector<Joint> joints_;
  std::vector<int> slot_of_joint_;  // robot joint index -> entry in joints_, -1 when not ours
  runtime::RealtimeMode realtime_;
  std::chrono::steady_clock::duration command_timeout_;
  std::optional<plant::ArmPlant> plant_;   // every joint here
  std::optional<JointStateCache> others_;  // some joints here, with a load
  Eigen::VectorXd previous_velocities_;    // of the others, for their accelerations
  // Workspace, one entry per robot joint, sized once (no allocation per tick).
  Eigen::VectorXd command_, q_, qd_, held_, qdd_others_;
  bool load_error_logged_ = false;
};

}  // namespace armstack::services
