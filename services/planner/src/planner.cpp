#include "armstack/services/planner.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>

#include "armstack/runtime/topics.hpp"
#include "armstack/trajectory/time_law.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;

Planner::Planner(const runtime::ServiceContext& context)
    : robot_(context.robot),
      log_(context.log),
      kinematics_(model::make_kinematics(context.robot)),
      participant_(context.participant),
      goals_(context.participant, topics::name(robot_.name(), topics::kGoal),
             dds::profile("command")),
      trajectories_(context.participant,
                    topics::name(robot_.name(), topics::kCartesianTrajectory),
                    dds::profile("trajectory")),
      status_(context.participant, robot_.name(), "planner"),
      joint_states_(context.participant, robot_.name(), robot_.joint_count()),
      downstream_(context.participant, robot_.name()) {
  const auto& p = robot_.proto.planner();
  log_->info("planner for {}: straight-line paths, quintic time law, default duration {} s, "
             "max {} s, one point every {} s",
             robot_.name(), p.default_duration_s(), p.max_duration_s(), p.sample_period_s());
}

void Planner::update_health() {
  joint_states_.update();
  downstream_.update();
  std::string why;
  if (!joint_states_.fresh(500ms)) {
    why = "waiting for joint states of all joints (motor drivers running?)";
  } else if (trajectories_.matched() == 0) {
    why = "waiting for an ik service to subscribe to " + trajectories_.topic_name();
  } else if (!downstream_.ready("ik")) {
    why = "waiting for the ik service to report ready";
  }
  health_.report_readiness(why, *log_);
  not_ready_ = why;
}

void Planner::run(const runtime::StopSource& stop) {
  dds::WaitSet waitset(participant_);
  waitset.attach(goals_.condition(), 1);
  while (!stop.stop_requested()) {
    waitset.wait(50ms);
    update_health();
    goals_.take_each([&](const armstack_GoalPose& goal, const dds_sample_info_t&) { handle(goal); });
  }
}

void Planner::reject(uint64_t goal_id, armstack_ReasonCode reason, const std::string& text) {
  log_->warn("goal {} rejected ({}): {}", goal_id, to_string(reason), text);
  status_.publish(goal_id, armstack_GOAL_REJECTED, reason, text);
}

void Planner::handle(const armstack_GoalPose& goal) {
  const Eigen::Vector3d target(goal.position.x, goal.position.y, goal.position.z);
  const auto& settings = robot_.proto.planner();
  if (!target.allFinite() || !std::isfinite(goal.duration_s)) {
    return reject(goal.goal_id, armstack_REASON_INVALID_GOAL,
                  "goal position and duration must be finite numbers");
  }
  const double duration = goal.duration_s > 0 ? goal.duration_s : settings.default_duration_s();
  if (duration > settings.max_duration_s()) {
    return reject(goal.goal_id, armstack_REASON_INVALID_GOAL,
                  fmt::format("duration {:.3f} s exceeds the planner's maximum {:.3f} s", duration,
                              settings.max_duration_s()));
  }
  update_health();
  if (!not_ready_.empty()) return reject(goal.goal_id, armstack_REASON_NOT_READY, not_ready_);

  const Eigen::VectorXd q_start = joint_states_.positions();
  const auto start = kinematics_->forward(q_start);
  if (!start) {
    return reject(goal.goal_id, reason_for(start.error().code),
                  "current joint state has no valid pose: " + start.error().message);
  }
  Eigen::Vector3d goal_position = target;
  if (robot_.kind == config::RobotKind::five_bar) goal_position.z() = 0.0;
  const Eigen::Vector3d delta = goal_position - *start;
  // The goal itself first: its error is the one a user needs to read.
  model::CartesianState end_state;  // at rest at the goal
  end_state.position = goal_position;
  if (const auto end = kinematics_->inverse(end_state, q_start); !end) {
    return reject(goal.goal_id, reason_for(end.error().code),
                  fmt::format("goal ({:.4f}, {:.4f}, {:.4f}) m: {}", goal_position.x(),
                              goal_position.y(), goal_position.z(), end.error().message));
  }

  // Sample the whole path and check that every point has a joint solution
  // on a continuous branch before anything moves.
  const trajectory::QuinticTimeLaw law(duration);
  const auto intervals = static_cast<size_t>(std::ceil(duration / settings.sample_period_s() - 1e-9));
  const size_t count = std::max<size_t>(intervals, 1) + 1;
  std::vector<armstack_CartesianPoint> points(count);
  Eigen::VectorXd q = q_start;
  for (size_t i = 0; i < count; ++i) {
    const double t = duration * static_cast<double>(i) / static_cast<double>(count - 1);
    const auto s = law.at(t);
    model::CartesianState state;
    state.position = *start + delta * s.s;
    state.velocity = delta * s.sd;
    state.acceleration = delta * s.sdd;
    if (i == count - 1) state.position = goal_position;  // exact end point, no rounding
    const auto solution = kinematics_->inverse(state, q);
    if (!solution) {
      return reject(goal.goal_id, reason_for(solution.error().code),
                    fmt::format("path point at t = {:.3f} s ({:.4f}, {:.4f}, {:.4f}) m: {}", t,
                                state.position.x(), state.position.y(), state.position.z(),
                                solution.error().message));
    }
    q = solution->position;
    auto& p = points[i];
    p.time_from_start_s = t;
    p.position = {state.position.x(), state.position.y(), state.position.z()};
    p.velocity = {state.velocity.x(), state.velocity.y(), state.velocity.z()};
    p.acceleration = {state.acceleration.x(), state.acceleration.y(), state.acceleration.z()};
  }

  const std::string summary =
      fmt::format("straight line of {:.4f} m from ({:.4f}, {:.4f}, {:.4f}) in {:.3f} s, {} points",
                  delta.norm(), start->x(), start->y(), start->z(), duration, count);
  log_->info("goal {} accepted: {}", goal.goal_id, summary);
  status_.publish(goal.goal_id, armstack_GOAL_ACCEPTED, armstack_REASON_NONE, summary);

  armstack_CartesianTrajectory out{};
  out.goal_id = goal.goal_id;
  out.goal_stamp = goal.stamp;
  out.points._buffer = points.data();
  out.points._length = static_cast<uint32_t>(points.size());
  out.points._maximum = static_cast<uint32_t>(points.size());
  out.points._release = false;
  trajectories_.write(out);
}

}  // namespace armstack::services
