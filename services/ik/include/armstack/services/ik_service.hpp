#pragma once
// Cartesian trajectory -> joint trajectory (positions, velocities and
// accelerations by the closed forms), on a continuous branch; and one-shot
// requests (all labelled solutions of a target, or the error).
#include <memory>
#include <mutex>

#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/ik_messages.hpp"
#include "armstack/services/joint_state_cache.hpp"

namespace armstack::services {

class IkService final : public runtime::Service {
 public:
  explicit IkService(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "ik"; }
  void run(const runtime::StopSource& stop) override;

 private:
  void update_health();
  void convert(const armstack_CartesianTrajectory& trajectory);
  void answer(const armstack_IkRequest& request);

  std::mutex mutex_;  // the loop thread and the trajectory listener share the members below
  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<model::RobotKinematics> kinematics_;
  const dds::Participant& participant_;
  dds::Reader<armstack_CartesianTrajectory> cartesian_;
  dds::Writer<armstack_JointTrajectory> joint_;
  dds::Reader<armstack_IkRequest> requests_;
  dds::Writer<armstack_IkReply> replies_;
  IkReplyBuilder reply_;
  GoalStatusWriter status_;
  JointStateCache joint_states_;
  runtime::HealthMonitor downstream_;
};

}  // namespace armstack::services
