#include "armstack/model/robot_frames.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace armstack::model {

namespace {

// Links drawn a little thicker the longer they are, within what reads well.
double radius_for(double length_m) {
  return std::clamp(0.08 * length_m, 0.008, 0.03);
}

FrameJoint revolute(std::string name, std::string parent, std::string child,
                    const Eigen::Vector3d& origin, const Eigen::Vector3d& axis, int actuated) {
  return {std::move(name), std::move(parent), std::move(child), JointKind::revolute, origin, axis,
          actuated};
}

FrameJoint fixed(std::string name, std::string parent, std::string child,
                 const Eigen::Vector3d& origin) {
  return {std::move(name),
          std::move(parent),
          std::move(child),
          JointKind::fixed,
          origin,
          Eigen::Vector3d::UnitZ(),
          -1};
}

// The robot's frames named, without joints yet.
RobotFrames named_frames(const config::RobotConfig& robot) {
  RobotFrames f;
  f.robot = robot.name();
  f.base = robot.name() + "_base_link";
  f.tool = robot.name() + "_tool";
  return f;
}

RobotFrames arm3r_frames(const config::RobotConfig& robot) {
  const auto g = config::arm3r_geometry(robot);
  const std::string p = robot.name() + "_";
  RobotFrames f = named_frames(robot);
  const auto& joints = robot.proto.joints();
  const Eigen::Vector3d raise = -Eigen::Vector3d::UnitY();  // positive angle lifts the link
  f.joints = {
      revolute(joints[0].name(), f.base, p + "turret", Eigen::Vector3d::Zero(),
               Eigen::Vector3d::UnitZ(), 0),
      revolute(joints[1].name(), p + "turret", p + "upper_arm", {g.a1, 0, g.d1}, raise, 1),
      revolute(joints[2].name(), p + "upper_arm", p + "forearm", {g.d2, 0, 0}, raise, 2),
      fixed(p + "tool_joint", p + "forearm", f.tool, {g.d3, 0, 0}),
  };
  f.links = {{p + "turret", g.d1, radius_for(g.d1)},
             {p + "upper_arm", g.d2, radius_for(g.d2)},
             {p + "forearm", g.d3, radius_for(g.d3)}};
  return f;
}

RobotFrames five_bar_frames(const config::RobotConfig& robot) {
  const auto g = config::five_bar_geometry(robot);
  const std::string p = robot.name() + "_";
  RobotFrames f = named_frames(robot);
  const auto& joints = robot.proto.joints();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  f.joints = {
      revolute(joints[0].name(), f.base, p + "link1", {g.l0, 0, 0}, z, 0),
      revolute(p + "passive2", p + "link1", p + "link2", {g.l1, 0, 0}, z, -1),
      fixed(p + "tool_joint", p + "link2", f.tool, {g.l2, 0, 0}),
      revolute(joints[1].name(), f.base, p + "link4", {-g.l0, 0, 0}, z, 1),
      revolute(p + "passive3", p + "link4", p + "link3", {g.l4, 0, 0}, z, -1),
  };
  f.links = {{p + "link1", g.l1, radius_for(g.l1)},
             {p + "link2", g.l2, radius_for(g.l2)},
             {p + "link4", g.l4, radius_for(g.l4)},
             {p + "link3", g.l3, radius_for(g.l3)}};
  return f;
}

// 3R: the turret's column stands along z; every other link lies along x.
bool vertical(const RobotFrames& frames, const LinkShape& link) {
  return link.frame == frames.robot + "_turret";
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

std::string vector_text(const Eigen::Vector3d& v) {
  return number(v.x()) + " " + number(v.y()) + " " + number(v.z());
}

}  // namespace

RobotFrames robot_frames(const config::RobotConfig& robot) {
  return robot.kind == config::RobotKind::arm3r ? arm3r_frames(robot) : five_bar_frames(robot);
}

kinematics::Expected<std::vector<Eigen::Isometry3d>> joint_transforms(
    const RobotFrames& frames, const config::RobotConfig& robot, const Eigen::VectorXd& q) {
  std::vector<double> passive;  // in the order of the passive joints in frames.joints
  if (robot.kind == config::RobotKind::five_bar) {
    const auto g = config::five_bar_geometry(robot);
    const Eigen::Vector2d q2 = q.head<2>();
    const auto fk =
        kinematics::fivebar_forward(g, q2, robot.proto.five_bar().assembly_mode_kappa());
    if (!fk) return fk.error();
    const Eigen::Matrix2d elbows = kinematics::fivebar_elbows(g, q2);
    const Eigen::Vector2d to_tool1 = fk->xy - elbows.col(0);
    const Eigen::Vector2d to_tool4 = fk->xy - elbows.col(1);
    passive = {std::atan2(to_tool1.y(), to_tool1.x()) - q2[0],
               std::atan2(to_tool4.y(), to_tool4.x()) - q2[1]};
  }
  std::vector<Eigen::Isometry3d> transforms;
  transforms.reserve(frames.joints.size());
  size_t next_passive = 0;
  for (const auto& j : frames.joints) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translate(j.origin);
    if (j.kind == JointKind::revolute) {
      const double angle = j.actuated >= 0 ? q[j.actuated] : passive.at(next_passive++);
      t.rotate(Eigen::AngleAxisd(angle, j.axis));
    }
    transforms.push_back(t);
  }
  return transforms;
}

std::string urdf(const config::RobotConfig& robot) {
  const RobotFrames f = robot_frames(robot);
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<!-- " << robot.name() << ", generated by armstack from "
      << robot.path.filename().string() << " -->\n"
      << "<robot name=\"" << robot.name() << "\">\n"
      << "  <material name=\"link\"><color rgba=\"0.6 0.65 0.7 1\"/></material>\n"
      << "  <link name=\"" << f.base << "\"/>\n";
  for (const auto& j : f.joints) {
    const auto shape = std::find_if(f.links.begin(), f.links.end(),
                                    [&](const LinkShape& l) { return l.frame == j.child; });
    out << "  <link name=\"" << j.child << "\"";
    if (shape == f.links.end()) {
      out << "/>\n";
    } else {
      // A URDF cylinder stands along its origin's z, centred there.
      const bool up = vertical(f, *shape);
      const Eigen::Vector3d centre =
          (up ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX()) * (shape->length_m / 2);
      const std::string rpy = up ? "0 0 0" : "0 1.57079632679 0";
      out << ">\n    <visual>\n      <origin xyz=\"" << vector_text(centre) << "\" rpy=\"" << rpy
          << "\"/>\n      <geometry><cylinder radius=\"" << number(shape->radius_m)
          << "\" length=\"" << number(shape->length_m)
          << "\"/></geometry>\n      <material name=\"link\"/>\n    </visual>\n  </link>\n";
    }
  }
  for (const auto& j : f.joints) {
    const char* type = j.kind == JointKind::fixed ? "fixed"
                       : j.actuated >= 0          ? "revolute"
                                                  : "continuous";
    out << "  <joint name=\"" << j.name << "\" type=\"" << type << "\">\n"
        << "    <parent link=\"" << j.parent << "\"/>\n"
        << "    <child link=\"" << j.child << "\"/>\n"
        << "    <origin xyz=\"" << vector_text(j.origin) << "\" rpy=\"0 0 0\"/>\n";
    if (j.kind == JointKind::revolute) out << "    <axis xyz=\"" << vector_text(j.axis) << "\"/>\n";
    if (j.actuated >= 0) {
      const auto& joint = robot.proto.joints(j.actuated);
      // Effort at the joint: the motor's torque limit through the gear (T / n).
      out << "    <limit lower=\"" << number(joint.limits().min_rad()) << "\" upper=\""
          << number(joint.limits().max_rad()) << "\" velocity=\""
          << number(joint.limits().max_velocity()) << "\" effort=\""
          << number(joint.drive().torque_limit_nm() / joint.drive().gear_ratio()) << "\"/>\n";
    }
    out << "  </joint>\n";
  }
  out << "</robot>\n";
  return out.str();
}

}  // namespace armstack::model
