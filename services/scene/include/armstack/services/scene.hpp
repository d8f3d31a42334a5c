#pragma once
// The arm for Foxglove's 3D panel, as DDS topics (so every recording shows
// it too), in Foxglove's own schemas (idl/foxglove.idl):
//   <robot>/transforms  foxglove::FrameTransforms: base -> every link, from
//                       the joint states (every tick, or --rate per second)
//   <robot>/scene       foxglove::SceneUpdate: the links as cylinders sized
//                       from the config, the gripper's jaws at their
//                       opening, the planned path (FK of the joint
//                       trajectory) and the goal; the whole scene in every
//                       update (transient local: a late reader gets it all)
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armstack/dds/topic.hpp"
#include "armstack/model/robot_frames.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/runtime/throttled_log.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/services/tick_gate.hpp"

namespace armstack::services {

struct SceneOptions {
  double rate_hz = 50.0;  // transforms per second; 0: every control tick
};

class Scene final : public runtime::Service {
 public:
  Scene(const runtime::ServiceContext& context, SceneOptions options);
  [[nodiscard]] std::string_view name() const override { return "scene"; }
  void run(const runtime::StopSource& stop) override;

 private:
  void publish_transforms(int64_t stamp_ns);
  void publish_scene();

  std::shared_ptr<spdlog::logger> log_;
  const dds::Participant& participant_;
  const config::RobotConfig& robot_;
  model::RobotFrames frames_;
  std::unique_ptr<model::RobotKinematics> kinematics_;
  JointStateCache joints_;
  TickGate ticks_;
  std::optional<dds::Reader<armstack_GripperState>> gripper_;
  dds::Reader<armstack_GoalPose> goals_;
  dds::Reader<armstack_JointTrajectory> trajectories_;
  dds::Writer<foxglove_FrameTransforms> transforms_;
  dds::Writer<foxglove_SceneUpdate> scene_;
  double jaw_opening_m_ = 0;
  std::optional<Eigen::Vector3d> goal_;
  std::vector<Eigen::Vector3d> path_;
  runtime::ThrottledLog unassemblable_;
};

}  // namespace armstack::services
