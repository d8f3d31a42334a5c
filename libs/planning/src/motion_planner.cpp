#include "armstack/planning/motion_planner.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "armstack/planning/boundary_quintic.hpp"
#include "armstack/trajectory/synchronize.hpp"
#include "armstack/trajectory/time_law.hpp"

namespace armstack::planning {

namespace {

using kinematics::Error;
using kinematics::ErrorCode;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A coordinate in a message: 4 decimals in the workspace's range, and
// compact far outside it (1e308 prints as 1e+308, not 309 digits).
std::string readable(double v) {
  return std::abs(v) < 1e6 ? fmt::format("{:.4f}", v) : fmt::format("{:.6g}", v);
}

// A requested duration in a message: milliseconds in the usual range, and
// %g outside it (a 1e308 s request prints as 1e+308, a 1e-300 one not as 0.000).
std::string seconds_text(double v) {
  return v == 0 || (std::abs(v) >= 1e-3 && std::abs(v) < 1e6) ? fmt::format("{:.3f}", v)
                                                              : fmt::format("{:.4g}", v);
}

// Quintic law peaks per unit distance: max sd = 15/(8T), max sdd = 10/(sqrt(3) T^2).
constexpr double kQuinticPeakVelocity = 15.0 / 8.0;
const double kQuinticPeakAcceleration = 10.0 / std::sqrt(3.0);

double minimum_quintic_time(double distance, double v_max, double a_max) {
  return std::max(kQuinticPeakVelocity * distance / v_max,
                  std::sqrt(kQuinticPeakAcceleration * distance / a_max));
}

Eigen::VectorXd limit_or_inf(const config::RobotConfig& robot, bool velocity) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(robot.joint_count()));
  for (int j = 0; j < robot.proto.joints_size(); ++j) {
    const auto& l = robot.proto.joints(j).limits();
    if (velocity) {
      v[j] = l.has_max_velocity() ? l.max_velocity() : kInf;
    } else {
      v[j] = l.has_max_acceleration() ? l.max_acceleration() : kInf;
    }
  }
  return v;
}

}  // namespace

std::string_view to_string(Motion motion) {
  return motion == Motion::lin ? "LIN" : "PTP";
}

std::string_view to_string(Law law) {
  switch (law) {
    case Law::quintic:
      return "quintic";
    case Law::trapezoidal:
      return "trapezoidal";
    case Law::scurve:
      return "s-curve";
  }
  return "unknown";
}

bool StartState::moving() const {
  return (qd.size() > 0 && qd.cwiseAbs().maxCoeff() > 1e-9) ||
         (qdd.size() > 0 && qdd.cwiseAbs().maxCoeff() > 1e-9);
}

StartState StartState::at_rest(const Eigen::VectorXd& q) {
  return {q, Eigen::VectorXd::Zero(q.size()), Eigen::VectorXd::Zero(q.size())};
}

std::string Violation::describe(const config::RobotConfig& robot) const {
  const auto joint_name = [&] {
    const std::string& n = robot.proto.joints(joint).name();
    return "joint " + std::to_string(joint) + (n.empty() ? "" : " (" + n + ")");
  };
  switch (kind) {
    case joint_position:
      return fmt::format("{} position {:.4f} rad outside its limits at t = {:.3f} s", joint_name(),
                         value, time);
    case joint_velocity:
      return fmt::format("{} velocity {:.4f} rad/s exceeds its limit {:.4f} rad/s at t = {:.3f} s",
                         joint_name(), value, limit, time);
    case joint_acceleration:
      return fmt::format(
          "{} acceleration {:.4f} rad/s^2 exceeds its limit {:.4f} rad/s^2 at t = {:.3f} s",
          joint_name(), value, limit, time);
    case speed:
      return fmt::format(
          "end-effector speed {:.4f} m/s exceeds the limit {:.4f} m/s at t = {:.3f} s", value,
          limit, time);
    case acceleration:
      return fmt::format(
          "end-effector acceleration {:.4f} m/s^2 exceeds the limit {:.4f} m/s^2 at t = {:.3f} s",
          value, limit, time);
    case none:
      return "no limit broken";
  }
  return "";
}

MotionPlanner::MotionPlanner(const config::RobotConfig& robot)
    : robot_(robot),
      kinematics_(model::make_kinematics(robot)),
      qd_max_(limit_or_inf(robot, true)),
      qdd_max_(limit_or_inf(robot, false)) {
  const auto dof = static_cast<Eigen::Index>(robot.joint_count());
  q_min_.resize(dof);
  q_max_.resize(dof);
  for (int j = 0; j < robot.proto.joints_size(); ++j) {
    const auto& l = robot.proto.joints(j).limits();
    const bool bounded = l.has_min_rad() && l.has_max_rad();
    q_min_[j] = bounded ? l.min_rad() : -kInf;
    q_max_[j] = bounded ? l.max_rad() : kInf;
  }
  const auto& p = robot.proto.planner();
  speed_max_ = p.max_speed_m_s();
  acceleration_max_ = p.max_acceleration_m_s2();
  jerk_max_ = p.max_jerk_m_s3();
  sample_period_ = p.sample_period_s();
  max_duration_ = p.max_duration_s();
}

double MotionPlanner::fastest_guess(const MotionRequest& request,
                                    const model::CartesianState& start,
                                    const Eigen::VectorXd& q_target) const {
  double t = 2 * sample_period_;
  const double distance = (request.target - start.position).norm();
  if (request.motion == Motion::lin) {
    t = std::max(t, minimum_quintic_time(distance, speed_max_, acceleration_max_));
  } else {
    for (Eigen::Index j = 0; j < q_target.size(); ++j) {
      t = std::max(t, minimum_quintic_time(std::abs(q_target[j] - request.start.q[j]), qd_max_[j],
                                           qdd_max_[j]));
    }
  }
  if (request.start.moving()) {
    // Room to take the current velocity down.
    t = std::max(t, 1.5 * start.velocity.norm() / acceleration_max_);
  }
  return t;
}

namespace {
trajectory::LawFamily family_of(Law law) {
  switch (law) {
    case Law::trapezoidal:
      return trajectory::LawFamily::trapezoidal;
    case Law::scurve:
      return trajectory::LawFamily::s_curve;
    default:
      return trajectory::LawFamily::quintic;
  }
}
}  // namespace

kinematics::Expected<MotionPlanner::Laws> MotionPlanner::laws_for(
    const MotionRequest& request, const model::CartesianState& start,
    const Eigen::VectorXd& q_target, double duration, bool may_stretch) const {
  if (request.start.moving()) return Laws{{}, duration};
  const trajectory::LawFamily family = family_of(request.law);
  const auto too_short = [&](double fastest) -> kinematics::Expected<Laws> {
    return Error{ErrorCode::out_of_limits,
                 fmt::format("a {} s move is shorter than the fastest {} {} move within the "
                             "limits ({:.3f} s)",
                             seconds_text(duration), to_string(request.law),
                             to_string(request.motion), fastest)};
  };
  if (request.motion == Motion::lin) {
    const double distance = (request.target - start.position).norm();
    if (distance < 1e-12) return Laws{{trajectory::QuinticTimeLaw(duration)}, duration};
    const trajectory::MotionLimits limits{speed_max_ / distance, acceleration_max_ / distance,
                                          jerk_max_ / distance};
    auto law = trajectory::plan_with_duration(family, 1.0, limits, duration);
    if (!law.ok()) {
      const auto fastest = trajectory::plan_fastest(family, 1.0, limits);
      if (!fastest.ok()) return Error{ErrorCode::invalid_input, fastest.message};
      const double t_min = trajectory::duration(*fastest.value);
      if (!may_stretch) return too_short(t_min);
      return Laws{{*fastest.value}, t_min};
    }
    return Laws{{*law.value}, duration};
  }
  // PTP: per-joint laws of one family, synchronised to the slowest joint.
  const Eigen::VectorXd distances = (q_target - request.start.q).cwiseAbs();
  std::vector<trajectory::MotionLimits> limits;
  for (Eigen::Index j = 0; j < distances.size(); ++j) {
    // No jerk limit per joint in the config: derive one that lets the
    // S-curve reach full acceleration in a tenth of a second.
    limits.push_back({qd_max_[j], qdd_max_[j], 10.0 * qdd_max_[j]});
  }
  const auto sync = trajectory::synchronize(family, distances, limits, duration);
  if (!sync.ok()) return Error{ErrorCode::invalid_input, sync.message};
  if (sync.duration > duration * (1 + 1e-9) && !may_stretch) return too_short(sync.duration);
  return Laws{sync.laws, sync.duration};
}

kinematics::Expected<PlannedMotion> MotionPlanner::sample(const MotionRequest& request,
                                                          const model::CartesianState& start,
                                                          const Eigen::VectorXd& q_target,
                                                          const Laws& laws, double duration) const {
  const auto intervals = std::max<Eigen::Index>(
      1, static_cast<Eigen::Index>(std::ceil(duration / sample_period_ - 1e-9)));
  const Eigen::Index count = intervals + 1;
  const Eigen::Index dof = request.start.q.size();
  PlannedMotion m;
  m.motion = request.motion;
  m.duration = duration;
  m.times.resize(static_cast<size_t>(count));
  m.q.resize(count, dof);
  m.qd.resize(count, dof);
  m.qdd.resize(count, dof);
  m.p.resize(count, 3);
  m.v.resize(count, 3);
  m.a.resize(count, 3);
  // Without laws (a moving start, or a stop) a boundary quintic runs the move.
  const bool moving = request.start.moving() || laws.laws.empty();
  std::optional<BoundaryQuintic> spline;
  if (moving && request.motion == Motion::lin) {
    spline.emplace(AxisState{start.position, start.velocity, start.acceleration},
                   AxisState{request.target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
                   duration);
  } else if (moving) {
    spline.emplace(AxisState{request.start.q, request.start.qd, request.start.qdd},
                   AxisState{q_target, Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Zero(dof)},
                   duration);
  }
  Eigen::VectorXd q = request.start.q, x, xd, xdd;
  model::JointState solution{q, q, q};  // reused by every point: no allocation per point
  for (Eigen::Index i = 0; i < count; ++i) {
    const double t = duration * static_cast<double>(i) / static_cast<double>(intervals);
    m.times[static_cast<size_t>(i)] = t;
    if (request.motion == Motion::lin) {
      model::CartesianState c;
      if (spline) {
        spline->evaluate(t, x, xd, xdd);
        c = {x, xd, xdd};
      } else {
        const auto s = trajectory::evaluate(laws.laws.front(), t);
        const Eigen::Vector3d delta = request.target - start.position;
        c = {start.position + delta * s.s, delta * s.sd, delta * s.sdd};
      }
      if (i == intervals) {  // exactly at the goal and at rest (a trapezoid ends at -a_max)
        c = {request.target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      }
      if (auto failure = kinematics_->inverse_into(c, q, solution)) {
        Error e = std::move(*failure);
        e.message = fmt::format("path point at t = {:.3f} s ({}, {}, {}) m: {}", t,
                                readable(c.position.x()), readable(c.position.y()),
                                readable(c.position.z()), e.message);
        return e;
      }
      q = solution.position;
      m.q.row(i) = solution.position.transpose();
      m.qd.row(i) = solution.velocity.transpose();
      m.qdd.row(i) = solution.acceleration.transpose();
      m.p.row(i) = c.position.transpose();
      m.v.row(i) = c.velocity.transpose();
      m.a.row(i) = c.acceleration.transpose();
    } else {
      if (spline) {
        spline->evaluate(t, x, xd, xdd);
      } else {
        const Eigen::VectorXd delta = q_target - request.start.q;
        x.resize(dof);
        xd.resize(dof);
        xdd.resize(dof);
        for (Eigen::Index j = 0; j < dof; ++j) {
          const auto s = trajectory::evaluate(laws.laws[static_cast<size_t>(j)], t);
          x[j] = request.start.q[j] + delta[j] * s.s;
          xd[j] = delta[j] * s.sd;
          xdd[j] = delta[j] * s.sdd;
        }
      }
      if (i == intervals) {  // exactly at the target and at rest
        x = q_target;
        xd.setZero();
        xdd.setZero();
      }
      const auto c = kinematics_->forward_state(x, xd, xdd);
      if (!c) {
        Error e = c.error();
        e.message = fmt::format("joint-space path at t = {:.3f} s: {}", t, e.message);
        return e;
      }
      m.q.row(i) = x.transpose();
      m.qd.row(i) = xd.transpose();
      m.qdd.row(i) = xdd.transpose();
      m.p.row(i) = c->position.transpose();
      m.v.row(i) = c->velocity.transpose();
      m.a.row(i) = c->acceleration.transpose();
    }
  }
  return m;
}

Violation MotionPlanner::check(const PlannedMotion& m, bool cartesian) const {
  Violation worst;
  const auto consider = [&](Violation::Kind kind, int joint, double value, double limit, double t,
                            bool squared) {
    if (value <= limit * (1 + 1e-9)) return;  // NaN falls through: it is a violation
    double ratio = squared ? std::sqrt(value / limit) : value / limit;
    if (!std::isfinite(ratio)) ratio = kInf;
    if (ratio > worst.ratio) worst = {kind, joint, value, limit, t, ratio};
  };
  for (Eigen::Index i = 0; i < m.q.rows(); ++i) {
    const double t = m.times[static_cast<size_t>(i)];
    for (Eigen::Index j = 0; j < m.q.cols(); ++j) {
      const double q = m.q(i, j);
      if (!(q >= q_min_[j] - 1e-9 && q <= q_max_[j] + 1e-9)) {  // NaN included
        return {Violation::joint_position, static_cast<int>(j), q, 0, t, kInf};
      }
      consider(Violation::joint_velocity, static_cast<int>(j), std::abs(m.qd(i, j)), qd_max_[j], t,
               false);
      consider(Violation::joint_acceleration, static_cast<int>(j), std::abs(m.qdd(i, j)),
               qdd_max_[j], t, true);
    }
    if (!cartesian) continue;
    consider(Violation::speed, -1, m.v.row(i).norm(), speed_max_, t, false);
    consider(Violation::acceleration, -1, m.a.row(i).norm(), acceleration_max_, t, true);
  }
  return worst;
}

kinematics::Expected<PlannedMotion> MotionPlanner::plan(const MotionRequest& request) const {
  const auto dof = static_cast<Eigen::Index>(robot_.joint_count());
  if (request.start.q.size() != dof || request.start.qd.size() != dof ||
      request.start.qdd.size() != dof || !request.start.q.allFinite() ||
      !request.start.qd.allFinite() || !request.start.qdd.allFinite()) {
    return Error{ErrorCode::invalid_input, "start state must have finite values for every joint"};
  }
  if (!request.target.allFinite() || !std::isfinite(request.duration)) {
    return Error{ErrorCode::invalid_input, "goal position and duration must be finite numbers"};
  }
  if (request.duration > max_duration_) {
    return Error{ErrorCode::invalid_input,
                 fmt::format("duration {} s exceeds the planner's maximum {:.3f} s",
                             seconds_text(request.duration), max_duration_)};
  }
  MotionRequest req = request;
  if (robot_.kind == config::RobotKind::five_bar) req.target.z() = 0.0;
  const auto start = kinematics_->forward_state(req.start.q, req.start.qd, req.start.qdd);
  if (!start) {
    return Error{start.error().code, "the start state has no valid pose: " + start.error().message};
  }
  // The goal itself first: its error is the one a user needs to read.
  model::CartesianState at_goal;
  at_goal.position = req.target;
  const auto goal_joints = kinematics_->inverse(at_goal, req.start.q);
  if (!goal_joints) {
    Error e = goal_joints.error();
    e.message = fmt::format("goal ({}, {}, {}) m: {}", readable(req.target.x()),
                            readable(req.target.y()), readable(req.target.z()), e.message);
    return e;
  }
  const Eigen::VectorXd q_target = goal_joints->position;

  // The fastest move: from rest the time law stretches the shortest
  // duration up to its own minimum; from a moving reference start from a guess.
  if (req.duration > 0 && req.duration < 2 * sample_period_) {
    req.duration = 2 * sample_period_;  // shorter than two samples cannot be tracked
  }
  double duration = req.duration > 0     ? req.duration
                    : req.start.moving() ? fastest_guess(req, *start, q_target)
                                         : 2 * sample_period_;
  std::string stretched;
  const bool may_stretch = req.duration <= 0 || req.on_limit == OnLimit::stretch;
  for (int attempt = 0; attempt < 30; ++attempt) {
    const auto laws = laws_for(req, *start, q_target, duration, may_stretch);
    if (!laws) return laws.error();
    if (laws->duration > duration && req.duration > 0 && stretched.empty()) {
      stretched = fmt::format(" (stretched from {} s: the {} law's limits)",
                              seconds_text(req.duration), to_string(req.law));
    }
    duration = laws->duration;
    auto motion = sample(req, *start, q_target, *laws, duration);
    if (!motion) return motion.error();
    const Violation v = check(*motion);
    if (v.kind == Violation::none) {
      const double length = (req.target - start->position).norm();
      motion->summary = fmt::format(
          "{} of {:.4f} m, {}, {:.3f} s, {} points{}", to_string(req.motion), length,
          start->velocity.norm() > 1e-9 ? "from the moving reference" : to_string(req.law),
          duration, motion->times.size(), stretched);
      return motion;
    }
    if (v.kind == Violation::joint_position) {
      return Error{ErrorCode::out_of_limits, v.describe(robot_), 0.0, v.joint};
    }
    if (!std::isfinite(v.ratio)) {
      return Error{ErrorCode::invalid_input,
                   "the planned motion is not finite: " + v.describe(robot_)};
    }
    if (req.duration > 0 && req.on_limit == OnLimit::reject) {
      return Error{ErrorCode::out_of_limits,
                   fmt::format("a {} s move breaks a limit: {}", seconds_text(req.duration),
                               v.describe(robot_)),
                   0.0, v.joint};
    }
    if (req.duration > 0 && stretched.empty()) {
      stretched =
          fmt::format(" (stretched from {} s: {})", seconds_text(req.duration), v.describe(robot_));
    }
    // From rest the laws scale exactly with the duration; from a moving
    // reference the start velocity is fixed, so step by at least 2%.
    duration *= std::max(v.ratio * (1 + 1e-6), req.start.moving() ? 1.02 : 1.001);
    if (duration > max_duration_) {
      return Error{ErrorCode::out_of_limits,
                   fmt::format("no move within the limits shorter than the maximum {:.1f} s: {}",
                               max_duration_, v.describe(robot_)),
                   0.0, v.joint};
    }
  }
  return Error{ErrorCode::out_of_limits, "could not find a duration within the limits"};
}

kinematics::Expected<PlannedMotion> MotionPlanner::plan_stop(const StartState& start) const {
  const Eigen::Index dof = start.q.size();
  double duration = 2 * sample_period_;
  for (Eigen::Index j = 0; j < dof; ++j) {
    duration = std::max(duration, 1.5 * std::abs(start.qd[j]) / qdd_max_[j]);
  }
  MotionRequest request;
  request.start = start;
  request.motion = Motion::ptp;
  for (int attempt = 0; attempt < 30; ++attempt) {
    // Coast to where constant deceleration would stop: q + qd T / 2.
    const Eigen::VectorXd q_stop = start.q + start.qd * duration / 2;
    const auto c = kinematics_->forward_state(start.q, start.qd, start.qdd);
    if (!c) return c.error();
    auto motion = sample(request, *c, q_stop, Laws{{}, duration}, duration);
    if (!motion) return motion.error();
    // A stop is never made longer for Cartesian limits: joints only.
    const Violation v = check(*motion, false);
    if (v.kind == Violation::none || v.kind == Violation::joint_position) {
      motion->summary = fmt::format("controlled stop in {:.3f} s", duration);
      return motion;  // a stop near a position limit still stops: better than not stopping
    }
    duration *= std::max(v.ratio, 1.05);
  }
  return Error{ErrorCode::out_of_limits, "could not plan a stop within the acceleration limits"};
}

}  // namespace armstack::planning
