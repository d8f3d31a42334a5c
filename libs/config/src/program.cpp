#include "armstack/config/program.hpp"

#include <cmath>
#include <map>
#include <sstream>

#include "armstack/config/text_format.hpp"

namespace armstack::config {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

LoadedProgram validate(RobotProgram proto, const std::string& file, const SourceMap& map,
                       const RobotConfig& robot) {
  std::string problems;
  const auto add = [&](const std::string& where, const std::string& what) {
    problems += (problems.empty() ? "" : "\n") + where + ": " + what;
  };
  if (proto.name().empty()) add(map.file(), "the program needs a name: \"…\"");
  if (proto.has_robot() && proto.robot() != robot.name()) {
    add(map.where(proto, "robot"),
        "program is written for robot '" + proto.robot() + "', not for '" + robot.name() + "'");
  }
  const bool planar = robot.kind == RobotKind::five_bar;
  std::map<std::string, Eigen::Vector3d> points;
  for (int i = 0; i < proto.points_size(); ++i) {
    const auto& p = proto.points(i);
    const std::string where = map.where(proto, "points", i);
    if (p.name().empty()) {
      add(where, "point " + std::to_string(i + 1) + " needs a name");
      continue;
    }
    if (!p.has_x() || !p.has_y() || (!planar && !p.has_z())) {
      add(where, "point '" + p.name() + "' needs x, y" + (planar ? "" : " and z") + " (m)");
      continue;
    }
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      add(where, "point '" + p.name() + "' has a non-finite coordinate");
    }
    if (!points.emplace(p.name(), Eigen::Vector3d(p.x(), p.y(), p.z())).second) {
      add(where, "point '" + p.name() + "' is defined twice");
    }
  }
  std::string known;
  for (const auto& [name, unused] : points) known += (known.empty() ? "" : ", ") + name;

  LoadedProgram program;
  program.path = file;
  if (proto.steps_size() == 0) add(map.file(), "the program has no steps { … }");
  for (int i = 0; i < proto.steps_size(); ++i) {
    const auto& step = proto.steps(i);
    const SourceMap step_map = map.nested(proto, "steps", i);
    const std::string where = map.where(proto, "steps", i);
    const std::string number = "step " + std::to_string(i + 1);
    ResolvedStep r;
    switch (step.action_case()) {
      case ProgramStepConfig::kMove: {
        const MoveStep& m = step.move();
        const SourceMap move_map = step_map.nested(step, "move");
        r.kind = ResolvedStep::move;
        r.motion = m.motion();
        r.law = m.law();
        r.duration_s = m.duration_s();
        const std::string motion = m.motion() == LIN ? "LIN" : "PTP";
        if (m.has_to()) {
          const auto it = points.find(m.to());
          if (it == points.end()) {
            add(move_map.where(m, "to"),
                number + ": unknown point '" + m.to() + "'" +
                    (known.empty() ? " (no points defined)" : " (known: " + known + ")"));
            continue;
          }
          r.target = it->second;
          r.label = "move " + m.to() + " (" + motion + ")";
        } else if (m.has_xyz()) {
          r.target = {m.xyz().x(), m.xyz().y(), m.xyz().z()};
          r.label = "move to (" + num(r.target.x()) + ", " + num(r.target.y()) + ", " +
                    num(r.target.z()) + ") (" + motion + ")";
        } else {
          add(where, number + ": a move needs to: \"POINT\" or xyz { x: … y: … z: … }");
          continue;
        }
        if (m.duration_s() < 0 || !std::isfinite(m.duration_s())) {
          add(move_map.where(m, "duration_s"), number + ": duration_s must be >= 0");
        }
        break;
      }
      case ProgramStepConfig::kGripper:
        if (step.gripper() == GRIPPER_UNSET) {
          add(where, number + ": gripper needs OPEN or CLOSE");
          continue;
        }
        if (!robot.proto.has_gripper()) {
          add(step_map.where(step, "gripper"),
              number + ": robot '" + robot.name() + "' has no gripper");
        }
        r.kind = ResolvedStep::gripper;
        r.close = step.gripper() == CLOSE;
        r.label = r.close ? "close the gripper" : "open the gripper";
        break;
      case ProgramStepConfig::kWait:
        if (!step.wait().has_seconds() || step.wait().seconds() < 0 ||
            !std::isfinite(step.wait().seconds())) {
          add(where, number + ": wait needs seconds >= 0");
          continue;
        }
        r.kind = ResolvedStep::wait;
        r.duration_s = step.wait().seconds();
        r.label = "wait " + num(r.duration_s) + " s";
        break;
      case ProgramStepConfig::ACTION_NOT_SET:
        add(where, number + " has no action: give move { … }, gripper: OPEN|CLOSE or wait { … }");
        continue;
    }
    program.steps.push_back(r);
  }
  if (!problems.empty()) throw ConfigError(problems);
  program.proto = std::move(proto);
  return program;
}

LoadedPoseSet validate_poses(PoseSet proto, const std::string& file, const SourceMap& map,
                             const RobotConfig& robot) {
  std::string problems;
  const auto add = [&](const std::string& where, const std::string& what) {
    problems += (problems.empty() ? "" : "\n") + where + ": " + what;
  };
  if (proto.has_robot() && proto.robot() != robot.name()) {
    add(map.where(proto, "robot"),
        "pose set is written for robot '" + proto.robot() + "', not for '" + robot.name() + "'");
  }
  if (proto.move_duration_s() < 0 || !std::isfinite(proto.move_duration_s())) {
    add(map.where(proto, "move_duration_s"), "move_duration_s must be >= 0");
  }
  const bool planar = robot.kind == RobotKind::five_bar;
  LoadedPoseSet set;
  set.path = file;
  if (proto.poses_size() < 2) {
    add(map.file(), "a pose set needs at least two poses { name: … x: … y: …" +
                        std::string(planar ? "" : " z: …") + " }");
  }
  for (int i = 0; i < proto.poses_size(); ++i) {
    const auto& p = proto.poses(i);
    const std::string where = map.where(proto, "poses", i);
    if (p.name().empty()) {
      add(where, "pose " + std::to_string(i + 1) + " needs a name");
      continue;
    }
    if (!p.has_x() || !p.has_y() || (!planar && !p.has_z())) {
      add(where, "pose '" + p.name() + "' needs x, y" + (planar ? "" : " and z") + " (m)");
      continue;
    }
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      add(where, "pose '" + p.name() + "' has a non-finite coordinate");
      continue;
    }
    bool duplicate = false;
    for (const auto& q : set.poses) duplicate = duplicate || q.name == p.name();
    if (duplicate) {
      add(where, "pose '" + p.name() + "' is defined twice");
      continue;
    }
    set.poses.push_back({p.name(), Eigen::Vector3d(p.x(), p.y(), planar ? 0.0 : p.z())});
    set.where.push_back(where);
  }
  if (!problems.empty()) throw ConfigError(problems);
  set.proto = std::move(proto);
  return set;
}

}  // namespace

LoadedPoseSet parse_pose_set(const std::string& text, const std::string& file,
                             const RobotConfig& robot) {
  PoseSet proto;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text(text, file, proto, &tree);
  return validate_poses(std::move(proto), file, SourceMap(file, &tree), robot);
}

LoadedPoseSet load_pose_set(const std::filesystem::path& path, const RobotConfig& robot) {
  PoseSet proto;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text_file(path, proto, &tree);
  return validate_poses(std::move(proto), path.string(), SourceMap(path.string(), &tree), robot);
}

LoadedProgram parse_program(const std::string& text, const std::string& file,
                            const RobotConfig& robot) {
  RobotProgram proto;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text(text, file, proto, &tree);
  return validate(std::move(proto), file, SourceMap(file, &tree), robot);
}

LoadedProgram load_program(const std::filesystem::path& path, const RobotConfig& robot) {
  RobotProgram proto;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text_file(path, proto, &tree);
  return validate(std::move(proto), path.string(), SourceMap(path.string(), &tree), robot);
}

std::string program_robot(const std::filesystem::path& path) {
  RobotProgram proto;
  parse_text_file(path, proto, nullptr);
  return proto.robot();
}

}  // namespace armstack::config
