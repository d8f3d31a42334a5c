#include "armstack/services/scene.hpp"

#include <algorithm>
#include <cmath>

#include "armstack/runtime/topics.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;

namespace {

dds::QosProfile view_qos(std::string name, bool latched) {
  dds::QosProfile p;
  p.name = std::move(name);
  p.durability = latched ? dds::Durability::transient_local : dds::Durability::volatile_;
  p.history_depth = 1;
  return p;
}

foxglove_Time foxglove_time(int64_t ns) {
  return {static_cast<uint32_t>(ns / 1'000'000'000), static_cast<uint32_t>(ns % 1'000'000'000)};
}

foxglove_Quaternion quaternion(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

foxglove_Pose pose_at(const Eigen::Vector3d& p,
                      const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  return {{p.x(), p.y(), p.z()}, quaternion(q)};
}

constexpr foxglove_Color kLinkColor{0.55, 0.62, 0.70, 1.0};
constexpr foxglove_Color kBaseColor{0.30, 0.32, 0.36, 1.0};
constexpr foxglove_Color kJawColor{0.20, 0.20, 0.22, 1.0};
constexpr foxglove_Color kPathColor{0.20, 0.75, 0.35, 1.0};
constexpr foxglove_Color kGoalColor{0.90, 0.25, 0.20, 0.9};

// The samples below point into these strings; DDS copies on write.
char* text(const std::string& s) {
  return const_cast<char*>(s.c_str());
}

// Owns what one entity's sequences point at.
struct EntityParts {
  std::string id, frame;
  std::vector<foxglove_CubePrimitive> cubes;
  std::vector<foxglove_SpherePrimitive> spheres;
  std::vector<foxglove_CylinderPrimitive> cylinders;
  std::vector<foxglove_LinePrimitive> lines;
  std::vector<foxglove_Point3> points;  // of the one line, if any
  bool frame_locked = true;
};

}  // namespace

Scene::Scene(const runtime::ServiceContext& context, SceneOptions options)
    : log_(context.log),
      participant_(context.participant),
      robot_(context.robot),
      frames_(model::robot_frames(context.robot)),
      kinematics_(model::make_kinematics(context.robot)),
      joints_(context.participant, context.robot.name(), context.robot.joint_count()),
      ticks_(context.robot.joint_count(), options.rate_hz),
      goals_(context.participant, topics::name(robot_.name(), topics::kGoal),
             dds::profile("command")),
      trajectories_(context.participant, topics::name(robot_.name(), topics::kJointTrajectory),
                    dds::profile("trajectory")),
      transforms_(context.participant, topics::name(robot_.name(), topics::kTransforms),
                  view_qos("view", false)),
      scene_(context.participant, topics::name(robot_.name(), topics::kScene),
             view_qos("view_latched", true)) {
  if (!(options.rate_hz >= 0) || !std::isfinite(options.rate_hz)) {
    throw config::ConfigError(
        "scene: --rate must be 0 (every control tick) or a positive "
        "number of messages per second");
  }
  if (robot_.proto.has_gripper()) {
    gripper_.emplace(context.participant, topics::name(robot_.name(), topics::kGripperState),
                     dds::profile("state"));
    jaw_opening_m_ = robot_.proto.gripper().max_width_m();
  }
  joints_.log_refusals_to(log_);
}

void Scene::publish_transforms(int64_t stamp_ns) {
  const auto transforms = model::joint_transforms(frames_, robot_, joints_.positions());
  if (!transforms) {
    unassemblable_.warn(*log_, [&] {
      return "joint states describe no assembled pose (" + transforms.error().message +
             "): no transforms for them";
    });
    return;
  }
  std::vector<foxglove_FrameTransform> list;
  for (size_t i = 0; i < frames_.joints.size(); ++i) {
    const auto& j = frames_.joints[i];
    const Eigen::Isometry3d& t = (*transforms)[i];
    foxglove_FrameTransform f{};
    f.timestamp = foxglove_time(stamp_ns);
    f.parent_frame_id = text(j.parent);
    f.child_frame_id = text(j.child);
    f.translation = {t.translation().x(), t.translation().y(), t.translation().z()};
    f.rotation = quaternion(Eigen::Quaterniond(t.rotation()));
    list.push_back(f);
  }
  foxglove_FrameTransforms message{};
  dds::borrow(message.transforms, list);
  transforms_.write(message, stamp_ns);
}

void Scene::publish_scene() {
  std::vector<EntityParts> parts;
  // The links, each in its own frame (frame-locked: it moves with the transforms).
  for (const auto& link : frames_.links) {
    EntityParts e;
    e.id = "link/" + link.frame;
    e.frame = link.frame;
    foxglove_CylinderPrimitive c{};
    // A cylinder stands along z: turn it onto the link's direction.
    const auto onto = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), link.direction);
    c.pose = pose_at(link.direction * (link.length_m / 2), onto);
    c.size = {2 * link.radius_m, 2 * link.radius_m, link.length_m};
    c.bottom_scale = c.top_scale = 1.0;
    c.color = kLinkColor;
    e.cylinders.push_back(c);
    parts.push_back(std::move(e));
  }
  {
    EntityParts e;
    e.id = "base";
    e.frame = frames_.base;
    foxglove_CubePrimitive c{};
    c.pose = pose_at({0, 0, -0.01});
    c.size = {0.14, 0.14, 0.02};
    c.color = kBaseColor;
    e.cubes.push_back(c);
    parts.push_back(std::move(e));
  }
  if (gripper_) {
    EntityParts e;
    e.id = "gripper";
    e.frame = frames_.tool;
    for (const double side : {-1.0, 1.0}) {
      foxglove_CubePrimitive jaw{};
      jaw.pose = pose_at({0.02, side * (jaw_opening_m_ / 2 + 0.005), 0});
      jaw.size = {0.04, 0.01, 0.03};
      jaw.color = kJawColor;
      e.cubes.push_back(jaw);
    }
    foxglove_CubePrimitive palm{};
    palm.pose = pose_at({0, 0, 0});
    palm.size = {0.01, jaw_opening_m_ + 0.02, 0.03};
    palm.color = kJawColor;
    e.cubes.push_back(palm);
    parts.push_back(std::move(e));
  }
  if (!path_.empty()) {
    EntityParts e;
    e.id = "path";
    e.frame = frames_.base;
    e.frame_locked = false;
    for (const auto& p : path_) e.points.push_back({p.x(), p.y(), p.z()});
    foxglove_LinePrimitive line{};
    line.type = foxglove_LINE_STRIP;
    line.pose = pose_at(Eigen::Vector3d::Zero());
    line.thickness = 0.004;
    line.color = kPathColor;
    dds::borrow(line.points, e.points);
    e.lines.push_back(line);
    parts.push_back(std::move(e));
  }
  if (goal_) {
    EntityParts e;
    e.id = "goal";
    e.frame = frames_.base;
    e.frame_locked = false;
    foxglove_SpherePrimitive s{};
    s.pose = pose_at(*goal_);
    s.size = {0.025, 0.025, 0.025};
    s.color = kGoalColor;
    e.spheres.push_back(s);
    parts.push_back(std::move(e));
  }
  const int64_t now = dds_time();
  std::vector<foxglove_SceneEntity> entities;
  for (auto& e : parts) {
    foxglove_SceneEntity entity{};
    entity.timestamp = foxglove_time(now);
    entity.frame_id = text(e.frame);
    entity.id = text(e.id);
    entity.frame_locked = e.frame_locked;
    dds::borrow(entity.cubes, e.cubes);
    dds::borrow(entity.spheres, e.spheres);
    dds::borrow(entity.cylinders, e.cylinders);
    dds::borrow(entity.lines, e.lines);
    entities.push_back(entity);
  }
  foxglove_SceneUpdate update{};
  dds::borrow(update.entities, entities);
  scene_.write(update, now);
}

void Scene::run(const runtime::StopSource& stop) {
  publish_scene();
  log_->info("Foxglove scene of {}: {} and {} ({} links{})", robot_.name(),
             transforms_.topic_name(), scene_.topic_name(), frames_.links.size(),
             gripper_ ? ", gripper" : "");
  dds::WaitSet waitset(participant_);
  waitset.attach(joints_.reader().condition(), 1);
  waitset.attach(goals_.condition(), 2);
  waitset.attach(trajectories_.condition(), 3);
  if (gripper_) waitset.attach(gripper_->condition(), 4);
  while (!stop.stop_requested()) {
    waitset.wait(100ms);
    joints_.update();
    if (const auto tick = ticks_.next(joints_)) publish_transforms(*tick);
    bool changed = false;
    goals_.take_each([&](const armstack_GoalPose& g, const dds_sample_info_t&) {
      const Eigen::Vector3d p(g.position.x, g.position.y, g.position.z);
      if (!p.allFinite()) return;  // the planner refuses it; nothing to draw
      goal_ = p;
      changed = true;
    });
    trajectories_.take_each([&](const armstack_JointTrajectory& t, const dds_sample_info_t&) {
      // The path the tool will take: FK of every point (LIN, PTP and stops alike).
      const uint32_t n = t.joint_count;
      if (n != robot_.joint_count() || n == 0 || t.positions._length % n != 0) return;
      // At most kPathPoints of them: a line, not a million FK solutions.
      constexpr uint32_t kPathPoints = 500;
      const uint32_t points = t.positions._length / n;
      const uint32_t stride = n * std::max<uint32_t>(1, (points + kPathPoints - 1) / kPathPoints);
      std::vector<Eigen::Vector3d> path;
      for (uint32_t i = 0; i + n <= t.positions._length; i += stride) {
        Eigen::VectorXd q(n);
        for (uint32_t j = 0; j < n; ++j) q[j] = t.positions._buffer[i + j];
        if (const auto p = kinematics_->forward(q)) path.push_back(*p);
      }
      path_ = std::move(path);
      changed = true;
    });
    if (gripper_) {
      gripper_->take_each([&](const armstack_GripperState& g, const dds_sample_info_t&) {
        // Redrawn when the jaws moved a millimetre, not at the gripper's 100 Hz.
        if (std::isfinite(g.width_m) && std::abs(g.width_m - jaw_opening_m_) >= 0.001) {
          jaw_opening_m_ = g.width_m;
          changed = true;
        }
      });
    }
    if (changed) publish_scene();
    health_.report_readiness(joints_.fresh(500ms) ? "" : "waiting for every joint's state", *log_);
  }
}

}  // namespace armstack::services
