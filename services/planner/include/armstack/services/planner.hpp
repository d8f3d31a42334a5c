#pragma once
// Goal pose -> straight-line Cartesian path with a quintic time law.
#include <memory>

#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/joint_state_cache.hpp"

namespace armstack::services {

class Planner final : public runtime::Service {
 public:
  explicit Planner(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "planner"; }
  void run(const runtime::StopSource& stop) override;

 private:
  void update_health();
  void handle(const armstack_GoalPose& goal);
  void reject(uint64_t goal_id, armstack_ReasonCode reason, const std::string& text);

  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<model::RobotKinematics> kinematics_;
  const dds::Participant& participant_;
  dds::Reader<armstack_GoalPose> goals_;
  dds::Writer<armstack_CartesianTrajectory> trajectories_;
  GoalStatusWriter status_;
  JointStateCache joint_states_;
  runtime::HealthMonitor downstream_;
  std::string not_ready_;  // why goals cannot be served now; empty when ready
};

}  // namespace armstack::services
