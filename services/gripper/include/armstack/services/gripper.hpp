#pragma once
// Simulated parallel-jaw gripper: the jaws move at a fixed speed towards
// open or closed on <robot>/gripper_command and report <robot>/gripper_state
// at 100 Hz.
#include <memory>

#include "armstack/dds/topic.hpp"
#include "armstack/runtime/service.hpp"

namespace armstack::services {

class Gripper final : public runtime::Service {
 public:
  explicit Gripper(const runtime::ServiceContext& context);  // ConfigError without gripper { }
  [[nodiscard]] std::string_view name() const override { return "gripper"; }
  void run(const runtime::StopSource& stop) override;

 private:
  std::shared_ptr<spdlog::logger> log_;
  double max_width_, speed_;
  dds::Reader<armstack_GripperCommand> commands_;
  dds::Writer<armstack_GripperState> states_;
};

}  // namespace armstack::services
