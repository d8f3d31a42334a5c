#pragma once
// Simulated motor drivers: a geared DC drive per joint, integrated at a fixed
// rate from the latest motor command, publishing joint states. Without fresh
// commands the brake holds the joint.
#include <chrono>
#include <memory>

#include "armstack/dds/topic.hpp"
#include "armstack/plant/drive.hpp"
#include "armstack/runtime/service.hpp"

namespace armstack::services {

class MotorDriver final : public runtime::Service {
 public:
  explicit MotorDriver(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "motor_driver"; }
  void run(const runtime::StopSource& stop) override;

 private:
  struct Joint {
    uint32_t index;
    plant::Drive drive;
    double torque_command = 0;
    std::chrono::steady_clock::time_point command_received{};
    bool braked = true;
  };

  void take_commands(std::chrono::steady_clock::time_point now);

  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  dds::Reader<armstack_MotorCommand> commands_;
  dds::Writer<armstack_JointState> states_;
  std::vector<Joint> joints_;
  std::vector<int> slot_of_joint_;  // robot joint index -> entry in joints_, -1 when not ours
  runtime::RealtimeMode realtime_;
  std::chrono::steady_clock::duration command_timeout_;
};

}  // namespace armstack::services
