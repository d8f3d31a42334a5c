#include "armstack/config/robot.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "armstack/config/text_format.hpp"

namespace armstack::config {

namespace {

// Collects every semantic problem, so a user fixes them in one go.
class Problems {
 public:
  void add(const std::string& where, const std::string& what) {
    text_ += (text_.empty() ? "" : "\n") + where + ": " + what;
  }
  void throw_if_any() const {
    if (!text_.empty()) throw ConfigError(text_);
  }

 private:
  std::string text_;
};

bool valid_name(const std::string& name) {
  if (name.empty() || (name[0] >= '0' && name[0] <= '9')) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'))
      return false;
  }
  return true;
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void require_positive(Problems& problems, const SourceMap& map,
                      const google::protobuf::Message& message, const std::string& field,
                      bool present, double value, const std::string& label) {
  if (!present) {
    problems.add(map.file(), label + " is missing: set " + field + " (> 0)");
  } else if (!(value > 0.0) || !std::isfinite(value)) {
    problems.add(map.where(message, field),
                 label + " must be a finite number > 0, got " + num(value));
  }
}

void check_joint(Problems& problems, const SourceMap& map, const Joint& joint, int index) {
  const std::string label = "joint " + std::to_string(index) +
                            (joint.has_name() ? " (" + joint.name() + ")" : std::string());
  if (!joint.has_drive()) {
    problems.add(map.file(), label + " has no drive { … }: give j_eq, b_eq and gear_ratio");
  } else {
    const SourceMap drive_map = map.nested(joint, "drive");
    const Drive& d = joint.drive();
    require_positive(problems, drive_map, d, "j_eq", d.has_j_eq(), d.j_eq(), label + " drive.j_eq");
    require_positive(problems, drive_map, d, "gear_ratio", d.has_gear_ratio(), d.gear_ratio(),
                     label + " drive.gear_ratio");
    if (!d.has_b_eq() || d.b_eq() < 0 || !std::isfinite(d.b_eq())) {
      problems.add(drive_map.where(d, "b_eq"), label + " drive.b_eq must be given and >= 0");
    }
    if (d.torque_limit_nm() < 0) {
      problems.add(drive_map.where(d, "torque_limit_nm"),
                   label + " drive.torque_limit_nm must be >= 0 (0 = unlimited)");
    }
  }
  if (!joint.has_gains()) {
    problems.add(map.file(), label + " has no gains { … }: give at least kp");
  } else {
    const SourceMap gains_map = map.nested(joint, "gains");
    const PidGains& g = joint.gains();
    require_positive(problems, gains_map, g, "kp", g.has_kp(), g.kp(), label + " gains.kp");
    if (g.ki() < 0 || g.kd() < 0) {
      problems.add(gains_map.where(g, g.ki() < 0 ? "ki" : "kd"), label + " gains must be >= 0");
    }
  }
  if (joint.has_limits()) {
    const SourceMap limits_map = map.nested(joint, "limits");
    const JointLimits& l = joint.limits();
    if (l.has_min_rad() != l.has_max_rad()) {
      problems.add(limits_map.where(l, l.has_min_rad() ? "min_rad" : "max_rad"),
                   label + " limits need both min_rad and max_rad");
    } else if (l.has_min_rad() && !(l.min_rad() < l.max_rad())) {
      problems.add(limits_map.where(l, "min_rad"), label + " limits.min_rad (" + num(l.min_rad()) +
                                                       ") must be below max_rad (" +
                                                       num(l.max_rad()) + ")");
    } else if (l.has_min_rad() && (joint.initial_position_rad() < l.min_rad() ||
                                   joint.initial_position_rad() > l.max_rad())) {
      problems.add(map.where(joint, "initial_position_rad"),
                   label + " initial_position_rad " + num(joint.initial_position_rad()) +
                       " is outside its limits [" + num(l.min_rad()) + ", " + num(l.max_rad()) +
                       "]");
    }
    if (l.has_max_velocity() && !(l.max_velocity() > 0)) {
      problems.add(limits_map.where(l, "max_velocity"), label + " limits.max_velocity must be > 0");
    }
    if (l.has_max_acceleration() && !(l.max_acceleration() > 0)) {
      problems.add(limits_map.where(l, "max_acceleration"),
                   label + " limits.max_acceleration must be > 0");
    }
  }
}

void validate(const RobotConfig& robot, const SourceMap& map) {
  Problems problems;
  const Robot& r = robot.proto;
  if (!valid_name(r.name())) {
    problems.add(r.has_name() ? map.where(r, "name") : map.file(),
                 "robot name '" + r.name() +
                     "' must be set and use only letters, digits and '_' (it names the topics)");
  }
  size_t expected_joints = 0;
  if (r.has_arm3r()) {
    const SourceMap g_map = map.nested(r, "arm3r");
    const Arm3RGeometry& g = r.arm3r();
    require_positive(problems, g_map, g, "d2_m", g.has_d2_m(), g.d2_m(), "arm3r.d2_m");
    require_positive(problems, g_map, g, "d3_m", g.has_d3_m(), g.d3_m(), "arm3r.d3_m");
    if (!g.has_d1_m() || !std::isfinite(g.d1_m())) {
      problems.add(g_map.file(), "arm3r.d1_m (shoulder height) is missing");
    }
    expected_joints = 3;
  } else if (r.has_five_bar()) {
    const SourceMap g_map = map.nested(r, "five_bar");
    const FiveBarGeometry& g = r.five_bar();
    require_positive(problems, g_map, g, "l0_m", g.has_l0_m(), g.l0_m(), "five_bar.l0_m");
    require_positive(problems, g_map, g, "l1_m", g.has_l1_m(), g.l1_m(), "five_bar.l1_m");
    require_positive(problems, g_map, g, "l2_m", g.has_l2_m(), g.l2_m(), "five_bar.l2_m");
    require_positive(problems, g_map, g, "l3_m", g.has_l3_m(), g.l3_m(), "five_bar.l3_m");
    require_positive(problems, g_map, g, "l4_m", g.has_l4_m(), g.l4_m(), "five_bar.l4_m");
    for (const auto& [field, value] : {std::pair{"working_mode_s1", g.working_mode_s1()},
                                       {"working_mode_s4", g.working_mode_s4()},
                                       {"assembly_mode_kappa", g.assembly_mode_kappa()}}) {
      if (value != 1 && value != -1) {
        problems.add(g_map.where(g, field), std::string("five_bar.") + field + " must be +1 or -1");
      }
    }
    expected_joints = 2;
  } else {
    problems.add(map.file(), "no geometry: add an arm3r { … } or a five_bar { … } block");
  }
  if (expected_joints != 0 && robot.joint_count() != expected_joints) {
    problems.add(map.file(), std::string(r.has_arm3r() ? "an arm3r" : "a five_bar") +
                                 " robot needs " + std::to_string(expected_joints) +
                                 " joints { … } blocks, found " +
                                 std::to_string(robot.joint_count()));
  }
  for (int i = 0; i < r.joints_size(); ++i) {
    check_joint(problems, map.nested(r, "joints", i), r.joints(i), i);
  }
  if (!(r.control_rate_hz() > 0))
    problems.add(map.where(r, "control_rate_hz"), "control_rate_hz must be > 0");
  if (!(r.driver_rate_hz() > 0))
    problems.add(map.where(r, "driver_rate_hz"), "driver_rate_hz must be > 0");
  const PlannerSettings& p = r.planner();
  if (!(p.sample_period_s() > 0)) {
    problems.add(map.file(), "planner.sample_period_s must be > 0");
  }
  if (!(p.max_duration_s() > 0)) problems.add(map.file(), "planner.max_duration_s must be > 0");
  if (!(p.max_speed_m_s() > 0) || !(p.max_acceleration_m_s2() > 0) || !(p.max_jerk_m_s3() > 0)) {
    problems.add(map.file(),
                 "planner.max_speed_m_s, max_acceleration_m_s2 and max_jerk_m_s3 must be > 0");
  }
  if (!(p.preempt_lead_s() > 0)) problems.add(map.file(), "planner.preempt_lead_s must be > 0");
  if (r.has_load()) {
    const SourceMap load_map = map.nested(r, "load");
    const RigidBodyLoad& l = r.load();
    const int links = r.has_five_bar() ? 4 : 2;
    if (l.link_mass_kg_size() != links) {
      problems.add(load_map.file(),
                   "load.link_mass_kg needs " + std::to_string(links) + " values (" +
                       (r.has_five_bar() ? "l1, l2, l3, l4" : "upper arm, forearm") + "), found " +
                       std::to_string(l.link_mass_kg_size()));
    }
    for (int i = 0; i < l.link_mass_kg_size(); ++i) {
      const double m = l.link_mass_kg(i);
      if (!(m >= 0) || !std::isfinite(m)) {
        problems.add(load_map.where(l, "link_mass_kg", i),
                     "load.link_mass_kg must be >= 0, got " + num(m));
      }
    }
    for (const auto& [field, value] : {std::pair{"payload_kg", l.payload_kg()},
                                       {"base_inertia_zz", l.base_inertia_zz()},
                                       {"gravity_m_s2", l.gravity_m_s2()},
                                       {"controller_model_scale", l.controller_model_scale()}}) {
      if (!(value >= 0) || !std::isfinite(value)) {
        problems.add(load_map.where(l, field), std::string("load.") + field + " must be >= 0");
      }
    }
  }
  for (const auto& [field, value] : {std::pair{"state_timeout_s", r.watchdogs().state_timeout_s()},
                                     {"command_timeout_s", r.watchdogs().command_timeout_s()},
                                     {"stage_timeout_s", r.watchdogs().stage_timeout_s()}}) {
    if (!(value > 0.002) || !(value < 10.0)) {
      problems.add(map.nested(r, "watchdogs").where(r.watchdogs(), field),
                   std::string("watchdogs.") + field + " must be in (0.002, 10) s");
    }
  }
  if (r.driver_substeps() < 1 || r.driver_substeps() > 1000) {
    problems.add(map.where(r, "driver_substeps"), "driver_substeps must be in 1..1000");
  }
  problems.throw_if_any();
}

}  // namespace

RobotConfig parse_robot(const std::string& text, const std::string& file) {
  RobotConfig robot;
  robot.path = file;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text(text, file, robot.proto, &tree);
  validate(robot, SourceMap(file, &tree));
  robot.kind = robot.proto.has_five_bar() ? RobotKind::five_bar : RobotKind::arm3r;
  return robot;
}

RobotConfig load_robot(const std::filesystem::path& path) {
  RobotConfig robot;
  robot.path = path;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text_file(path, robot.proto, &tree);
  validate(robot, SourceMap(path.string(), &tree));
  robot.kind = robot.proto.has_five_bar() ? RobotKind::five_bar : RobotKind::arm3r;
  return robot;
}

std::filesystem::path find_robot(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  if (name_or_path.find('/') != std::string::npos ||
      fs::path(name_or_path).extension() == ".pbtxt") {
    return name_or_path;
  }
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("ARMSTACK_ROBOTS_DIR")) dirs.emplace_back(env);
  dirs.emplace_back("deploy/robots");
  dirs.emplace_back(ARMSTACK_SOURCE_ROBOTS_DIR);
  std::string looked;
  for (const auto& dir : dirs) {
    fs::path candidate = dir / (name_or_path + ".pbtxt");
    if (fs::exists(candidate)) return candidate;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw ConfigError("robot '" + name_or_path + "' not found (looked for " + looked +
                    "); give a config path or set ARMSTACK_ROBOTS_DIR");
}

kinematics::Arm3RGeometry arm3r_geometry(const RobotConfig& robot) {
  if (!robot.proto.has_arm3r()) throw ConfigError(robot.path.string() + ": not an arm3r robot");
  const auto& g = robot.proto.arm3r();
  return {g.d1_m(), g.d2_m(), g.d3_m(), g.a1_m()};
}

kinematics::FiveBarGeometry five_bar_geometry(const RobotConfig& robot) {
  if (!robot.proto.has_five_bar())
    throw ConfigError(robot.path.string() + ": not a five_bar robot");
  const auto& g = robot.proto.five_bar();
  return {g.l0_m(), g.l1_m(), g.l2_m(), g.l3_m(), g.l4_m()};
}

namespace {
template <class Limits>
Limits joint_limits(const RobotConfig& robot) {
  Limits limits;
  for (int i = 0; i < robot.proto.joints_size(); ++i) {
    const auto& l = robot.proto.joints(i).limits();
    const bool bounded = l.has_min_rad() && l.has_max_rad();
    limits.lower[i] = bounded ? l.min_rad() : -INFINITY;
    limits.upper[i] = bounded ? l.max_rad() : INFINITY;
  }
  return limits;
}
}  // namespace

kinematics::JointLimits3 arm3r_limits(const RobotConfig& robot) {
  return joint_limits<kinematics::JointLimits3>(robot);
}

kinematics::JointLimits2 five_bar_limits(const RobotConfig& robot) {
  return joint_limits<kinematics::JointLimits2>(robot);
}

plant::DriveParams drive_params(const Joint& joint) {
  const Drive& d = joint.drive();
  plant::DriveParams p;
  p.j_eq = d.j_eq();
  p.b_eq = d.b_eq();
  p.gear_ratio = d.gear_ratio();
  p.torque_limit_nm = d.torque_limit_nm();
  p.coulomb_friction_nm = d.coulomb_friction_nm();
  p.backlash_rad = d.backlash_rad();
  p.encoder_counts_per_rev = d.encoder_counts_per_rev();
  p.motor.torque_constant_nm_per_a = d.torque_constant_nm_per_a();
  p.motor.back_emf_v_s_per_rad = d.back_emf_v_s_per_rad();
  p.motor.resistance_ohm = d.resistance_ohm();
  p.motor.voltage_limit_v = d.voltage_limit_v();
  p.noise_stddev_rad = d.noise_stddev_rad();
  p.velocity_noise_stddev_rad_per_s = d.velocity_noise_stddev_rad_s();
  p.noise_seed = d.noise_seed();
  return p;
}

control::PidGains pid_gains(const Joint& joint) {
  const PidGains& g = joint.gains();
  control::PidGains p;
  p.kp = g.kp();
  p.ki = g.ki();
  p.kd = g.kd();
  p.derivative_filter_hz = g.derivative_filter_hz();
  p.output_limit_nm = g.output_limit_nm();
  p.integral_limit_nm = g.integral_limit_nm();
  return p;
}

control::FeedForwardModel feedforward_model(const Joint& joint) {
  const Drive& d = joint.drive();
  control::FeedForwardModel m;
  m.j_eq = d.j_eq();
  m.b_eq = d.b_eq();
  m.gear_ratio = d.gear_ratio();
  m.coulomb_nm = d.coulomb_friction_nm();
  return m;
}

Eigen::VectorXd initial_positions(const RobotConfig& robot) {
  Eigen::VectorXd q(robot.proto.joints_size());
  for (int i = 0; i < robot.proto.joints_size(); ++i)
    q[i] = robot.proto.joints(i).initial_position_rad();
  return q;
}

}  // namespace armstack::config
