#include "armstack/services/controller.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "armstack/dds/listener.hpp"
#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/intake_limits.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {
double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}
// Room beyond a joint's range for a plan's rounding at the limit.
constexpr double kLimitSlack_rad = 1e-3;
}  // namespace

Controller::Controller(const runtime::ServiceContext& context)
    : robot_(context.robot),
      log_(context.log),
      joints_(context.joints),
      trajectories_(context.participant, topics::name(robot_.name(), topics::kJointTrajectory),
                    dds::profile("trajectory")),
      // USER_DATA "controller": the drivers take commands from controllers
      // only; in its joints' partitions, which DDS-Security grants it.
      commands_(context.participant, topics::name(robot_.name(), topics::kMotorCommand),
                dds::in_partitions(
                    dds::with_user_data(dds::profile("control"), "controller"),
                    topics::joint_partitions(context.joints, context.robot.joint_count()))),
      status_(context.participant, robot_.name(), "controller", joint_mask(context.joints)),
      joint_states_(context.participant, robot_.name(), robot_.joint_count(),
                    JointStateCache::Age::by_stamp),
      hold_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.joint_count()))),
      stages_(context.participant, robot_.name()),
      stage_watch_("controller",
                   std::chrono::duration_cast<std::chrono::milliseconds>(
                       std::chrono::duration<double>(robot_.proto.watchdogs().stage_timeout_s()))),
      realtime_(context.realtime),
      state_timeout_(std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(robot_.proto.watchdogs().state_timeout_s()))),
      frozen_limit_(std::min(
          state_timeout_,
          std::chrono::duration_cast<std::chrono::nanoseconds>(
              std::chrono::duration<double>(robot_.proto.watchdogs().command_timeout_s())))),
      load_model_(ArmLoad::from_config(robot_, robot_.proto.load().controller_model_scale())),
      started_(Clock::now()) {
  joint_states_.log_refusals_to(log_);
  if (!context.control_log.empty()) {
    control_log_ = std::make_unique<ControlLog>(context.control_log, robot_.path.string(), joints_,
                                                robot_.proto.control_rate_hz());
    log_row_.resize(joints_.size());
    log_->info("logging every tick to {}", context.control_log);
  }
  load_torques_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_.joint_count()));
  if (load_model_) {
    log_->info("feeding the arm's gravity and inertia forward (model scale {})",
               robot_.proto.load().controller_model_scale());
  }
  for (uint32_t j : joints_) {
    const auto& joint = robot_.proto.joints(static_cast<int>(j));
    loops_.emplace_back(config::pid_gains(joint), config::feedforward_model(joint));
    measured_.emplace_back();
    log_->info("joint {} ({}): kp {} ki {} kd {}, torque limit {} N m, gear ratio {}", j,
               joint.name(), joint.gains().kp(), joint.gains().ki(), joint.gains().kd(),
               joint.drive().torque_limit_nm(), joint.drive().gear_ratio());
  }
  log_->info("controller for {} at {} Hz", robot_.name(), robot_.proto.control_rate_hz());
}

void Controller::update_health() {
  if (braking_) {
    if (health_.set(runtime::ServiceState::degraded,
                    "no joint states for " + std::to_string(state_timeout_.count() / 1'000'000) +
                        " ms: joints braked")) {
      log_->warn("joint states stopped arriving: braking joints");
    }
    return;
  }
  std::string why;
  if (!joint_states_.fresh(state_timeout_, joints_)) {
    why = "waiting for joint states (motor drivers running?)";
  } else if (commands_.matched() == 0) {
    why = "waiting for a motor driver to subscribe to " + commands_.topic_name();
  }
  health_.report_readiness(why, *log_);
}

void Controller::finish(armstack_GoalState state, armstack_ReasonCode reason,
                        const std::string& text) {
  if (!goal_) return;
  status_.publish(goal_->id, state, reason, text, state == armstack_GOAL_SUCCEEDED ? 1.0 : 0.0);
  if (state == armstack_GOAL_SUCCEEDED) {
    log_->info("goal {} {}: {}", goal_->id, to_string(state), text);
  } else {
    log_->warn("goal {} {}: {}", goal_->id, to_string(state), text);
  }
  // Keep holding the last reference position.
  goal_->trajectory.evaluate(seconds(Clock::now() - goal_->start), reference_);
  for (size_t k = 0; k < joints_.size(); ++k) {
    hold_[joints_[k]] = reference_.position[joints_[k]];
  }
  goal_.reset();
}

void Controller::take_trajectories(Clock::time_point now) {
  trajectories_.take_each([&](const armstack_JointTrajectory& t, const dds_sample_info_t& info) {
    const uint32_t points = t.time_from_start_s._length;
    const uint32_t dof = t.joint_count;
    // Only the planner and the ik plan motions: a trajectory from any other
    // writer (a stray tool, a hostile peer) is refused, never tracked.
    const std::string& stage = source_stages_.of(info.publication_handle).user_data;
    if (stage != "planner" && stage != "ik") {
      foreign_trajectories_.warn(*log_, [&] {
        return fmt::format(
            "goal {}: joint trajectory from a writer that is neither the planner nor the ik, "
            "refused",
            t.goal_id);
      });
      return;
    }
    if (points > kMaxTrajectoryPoints) {
      log_->warn("goal {}: joint trajectory of {} points refused (at most {})", t.goal_id, points,
                 kMaxTrajectoryPoints);
      status_.publish(
          t.goal_id, armstack_GOAL_ABORTED, armstack_REASON_INVALID_GOAL,
          fmt::format("joint trajectory of {} points; at most {}", points, kMaxTrajectoryPoints));
      return;
    }
    // uint64_t: points * dof of a hostile sample must not wrap to a match.
    const uint64_t cells = uint64_t{points} * dof;
    if (dof != robot_.joint_count() || t.positions._length != cells ||
        t.velocities._length != cells || t.accelerations._length != cells) {
      log_->warn("goal {}: malformed joint trajectory ({} points, {} joints), ignored", t.goal_id,
                 points, dof);
      status_.publish(t.goal_id, armstack_GOAL_ABORTED, armstack_REASON_INTERNAL,
                      "malformed joint trajectory");
      return;
    }
    // LIN plans come through the ik, PTP plans and stops straight from the
    // planner: a plan overtaken by a newer one must not replace it.
    if (t.plan_seq != 0 && t.plan_seq < newest_plan_) {
      log_->warn("goal {}: plan {} arrived after plan {}, dropped", t.goal_id, t.plan_seq,
                 newest_plan_);
      return;
    }
    const int64_t wall_now = dds_time();
    if (t.start_time_ns != 0 && (t.start_time_ns < wall_now - 1'000'000'000 ||
                                 t.start_time_ns > wall_now + 10'000'000'000)) {
      status_.publish(t.goal_id, armstack_GOAL_ABORTED, armstack_REASON_INTERNAL,
                      "trajectory start time is not within [now - 1 s, now + 10 s] (clocks?)");
      return;
    }
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const auto rows = static_cast<Eigen::Index>(points);
    const auto cols = static_cast<Eigen::Index>(dof);
    try {
      trajectory::SampledTrajectory trajectory(
          std::vector<double>(t.time_from_start_s._buffer, t.time_from_start_s._buffer + points),
          Eigen::Map<const RowMajor>(t.positions._buffer, rows, cols),
          Eigen::Map<const RowMajor>(t.velocities._buffer, rows, cols),
          Eigen::Map<const RowMajor>(t.accelerations._buffer, rows, cols));
      // An explicit start time (a preemption spliced onto the current
      // reference) is on the shared wall clock; track on the steady one.
      auto start = now;
      if (t.start_time_ns != 0) {
        start += std::chrono::nanoseconds(t.start_time_ns - wall_now);
        if (start < now) {
          log_->warn("goal {}: trajectory arrived {:.1f} ms after its start time", t.goal_id,
                     seconds(now - start) * 1e3);
        }
      }
      if (!std::isfinite(trajectory.duration()) || trajectory.duration() > 3600.0) {
        throw std::invalid_argument("duration must be finite and at most an hour");
      }
      // The arm follows only what stays within its joints' ranges.
      for (Eigen::Index j = 0; j < cols; ++j) {
        const auto& limits = robot_.proto.joints(static_cast<int>(j)).limits();
        const auto column = Eigen::Map<const RowMajor>(t.positions._buffer, rows, cols).col(j);
        if (limits.has_min_rad() && column.minCoeff() < limits.min_rad() - kLimitSlack_rad) {
          throw std::invalid_argument(fmt::format("joint {} goes to {:g} rad, below its limit {:g}",
                                                  j, column.minCoeff(), limits.min_rad()));
        }
        if (limits.has_max_rad() && column.maxCoeff() > limits.max_rad() + kLimitSlack_rad) {
          throw std::invalid_argument(fmt::format("joint {} goes to {:g} rad, above its limit {:g}",
                                                  j, column.maxCoeff(), limits.max_rad()));
        }
      }
      newest_plan_ = std::max(newest_plan_, t.plan_seq);
      if (pending_) {
        status_.publish(pending_->id, armstack_GOAL_PREEMPTED, armstack_REASON_PREEMPTED,
                        fmt::format("replaced by goal {} before it started", t.goal_id));
      }
      pending_ = ActiveGoal{t.goal_id, std::move(trajectory),  start, 0, std::nullopt,
                            0.0,       info.publication_handle};
    } catch (const std::invalid_argument& e) {
      status_.publish(t.goal_id, armstack_GOAL_ABORTED, armstack_REASON_INTERNAL,
                      std::string("bad joint trajectory: ") + e.what());
    }
  });
}

bool Controller::start_pending(Clock::time_point now) {
  if (!pending_ || now < pending_->start) return false;
  // A trajectory continues the reference the arm follows (a preemption is
  // spliced onto it, a new goal starts from the arm's state). One that starts
  // elsewhere was planned from a state the arm has left (the control loop
  // lost the arm meanwhile): starting it would jerk the arm there.
  if (goal_) {
    goal_->trajectory.evaluate(seconds(now - goal_->start), state_reference_);
  } else {
    state_reference_.position = hold_;
  }
  pending_->trajectory.evaluate(seconds(now - pending_->start), reference_);
  for (uint32_t j : joints_) {
    const double gap = std::abs(reference_.position[j] - state_reference_.position[j]);
    if (gap > kStartTolerance_rad) {
      status_.publish(pending_->id, armstack_GOAL_ABORTED, armstack_REASON_INTERNAL,
                      fmt::format("not started: it begins {:.3f} rad from the arm's reference on "
                                  "joint {} (planned from a state the arm has left); send it again",
                                  gap, j));
      log_->warn("goal {}: trajectory begins {:.3f} rad from the reference on joint {}: dropped",
                 pending_->id, gap, j);
      pending_.reset();
      return false;
    }
  }
  if (goal_) {
    finish(armstack_GOAL_PREEMPTED, armstack_REASON_PREEMPTED,
           fmt::format("replaced by goal {}", pending_->id));
  }
  goal_ = std::move(pending_);
  pending_.reset();
  // The instances that can still stop or replace it, as they answer now
  // (none when a test writes trajectories with no planner running).
  std::vector<std::string> sources = {"planner"};
  if (source_stages_.of(goal_->source).user_data == "ik") sources.emplace_back("ik");
  goal_sources_ = stages_.answering(sources, stage_watch_.timeout());
  goal_->start_wall_ns =
      dds_time() - std::chrono::duration_cast<std::chrono::nanoseconds>(now - goal_->start).count();
  return true;
}

void Controller::announce_start() {
  status_.publish(goal_->id, armstack_GOAL_EXECUTING, armstack_REASON_NONE,
                  fmt::format("tracking {:.3f} s", goal_->trajectory.duration()), 0.0,
                  goal_->start_wall_ns);
  log_->info("goal {}: executing over {:.3f} s", goal_->id, goal_->trajectory.duration());
}

void Controller::check_goal(Clock::time_point now) {
  const auto& tol = robot_.proto.tolerances();
  const double t = seconds(now - goal_->start);
  const double duration = goal_->trajectory.duration();
  const double progress = std::min(1.0, t / duration);
  if (progress - goal_->last_progress_report >= 0.1 && progress < 1.0) {
    goal_->last_progress_report = progress;
    status_.publish(goal_->id, armstack_GOAL_EXECUTING, armstack_REASON_NONE, "tracking", progress,
                    goal_->start_wall_ns);
  }
  if (t < duration) return;
  const auto target = goal_->trajectory.final_position();
  double worst_error = 0, worst_velocity = 0;
  for (uint32_t j : joints_) {
    worst_error = std::max(worst_error, std::abs(target[j] - joint_states_.positions()[j]));
    worst_velocity = std::max(worst_velocity, std::abs(joint_states_.velocities()[j]));
  }
  const bool settled =
      worst_error <= tol.joint_position_rad() && worst_velocity <= tol.settle_velocity();
  if (!settled) {
    goal_->settled_since.reset();
  } else if (!goal_->settled_since) {
    goal_->settled_since = now;
  } else if (seconds(now - *goal_->settled_since) >= tol.settle_time_s()) {
    return finish(
        armstack_GOAL_SUCCEEDED, armstack_REASON_NONE,
        fmt::format("settled after {:.3f} s, largest joint error {:.2e} rad", t, worst_error));
  }
  if (t > duration + tol.timeout_margin_s()) {
    finish(armstack_GOAL_ABORTED, armstack_REASON_TIMEOUT,
           fmt::format("not settled {:.1f} s after the end of the move: largest joint error "
                       "{:.2e} rad, speed {:.2e} rad/s",
                       tol.timeout_margin_s(), worst_error, worst_velocity));
  }
}

void Controller::on_trajectories() {
  const std::lock_guard lock(mutex_);
  take_trajectories(Clock::now());
  // Only when the loop is tracking already; otherwise the next tick decides.
  if (!holding_started_ || !pending_) return;
  joint_states_.update();
  // The step's time and its commands' stamp, taken together (as a tick's).
  const auto now = Clock::now();
  const int64_t tick_ns = dds_time();
  if (now < pending_->start || braking_ || !joint_states_.fresh(state_timeout_, joints_)) return;
  if (check_lost(now)) return;  // the next tick holds where the arm is
  if (!start_pending(now)) return;
  step(now, tick_ns);
  announce_start();  // after the first command: the status is not on the critical path
}

void Controller::step(Clock::time_point now, int64_t tick_ns) {
  // Measured, not nominal: a step on a trajectory's arrival falls between
  // ticks, and a late tick is late. Past the watchdog the loop brakes instead.
  const double dt =
      last_step_ ? std::clamp(seconds(now - *last_step_), 1e-6, seconds(frozen_limit_)) : period_s_;
  last_step_ = now;
  const auto dof = static_cast<Eigen::Index>(robot_.joint_count());
  const auto reference_at = [&](Clock::time_point t, trajectory::JointSample& out) {
    if (goal_) {
      goal_->trajectory.evaluate(seconds(t - goal_->start), out);
    } else {
      out.position = hold_;
      out.velocity = Eigen::VectorXd::Zero(dof);
      out.acceleration = Eigen::VectorXd::Zero(dof);
    }
  };
  // The command acts from the driver's next tick for one period: on average
  // a period from now, where the feed-forward is evaluated.
  reference_at(
      now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s_)),
      reference_);
  if (load_model_) {
    load_model_->torques(reference_.position, reference_.velocity, reference_.acceleration,
                         load_torques_);
  }
  std::optional<std::chrono::nanoseconds> evaluated_age;
  for (size_t k = 0; k < joints_.size(); ++k) {
    const uint32_t j = joints_[k];
    // The error compares the state with the reference at the instant the
    // state describes: a late state is not mistaken for a lagging arm.
    const std::chrono::nanoseconds age = joint_states_.state_age(j, now, tick_ns, state_timeout_);
    if (age != evaluated_age) {
      reference_at(now - age, state_reference_);
      evaluated_age = age;
    }
    const control::JointReference ref{reference_.position[j], reference_.velocity[j],
                                      reference_.acceleration[j]};
    const control::JointReference error_ref{state_reference_.position[j],
                                            state_reference_.velocity[j],
                                            state_reference_.acceleration[j]};
    // The state's instant on this host's steady clock, fixed when the state
    // arrives: the derivative sees each state once, at one instant, whatever
    // the wall clock does.
    if (joint_states_.state_time_ns(j) != measured_[k].stamp_ns) {
      measured_[k].stamp_ns = joint_states_.state_time_ns(j);
      measured_[k].time_s = seconds((now - age).time_since_epoch());
    }
    const control::ControlOutput out =
        loops_[k].update(ref, error_ref, joint_states_.positions()[j], measured_[k].time_s, dt,
                         load_model_ ? load_torques_[j] : 0.0);
    if (control_log_) {
      log_row_[k] = {error_ref.position,
                     error_ref.velocity,
                     error_ref.acceleration,
                     joint_states_.positions()[j],
                     joint_states_.velocities()[j],
                     out.command_nm,
                     out.feedforward_nm,
                     out.feedback_nm,
                     out.saturated,
                     joint_states_.motor_torques()[j]};
    }
    armstack_MotorCommand command{};
    command.joint = j;
    command.goal_id = goal_ ? goal_->id : 0;
    command.torque_nm = out.command_nm;
    command.reference_rad = ref.position;
    command.reference_velocity = ref.velocity;
    command.reference_acceleration = ref.acceleration;
    command.feedforward_nm = out.feedforward_nm;
    command.brake = false;
    commands_.write(command, tick_ns);
  }
  if (control_log_)
    control_log_->write(seconds(now.time_since_epoch()), goal_ ? goal_->id : 0, log_row_);
}

void Controller::brake(int64_t tick_ns) {
  for (uint32_t j : joints_) {
    armstack_MotorCommand command{};
    command.joint = j;
    command.brake = true;
    commands_.write(command, tick_ns);
  }
}

void Controller::check_trajectory_source(Clock::time_point now) {
  // The stages that can still stop or replace the goal: the planner, and the
  // ik for a LIN goal (its trajectory's writer). One that sends no health
  // for the stage timeout has stopped answering: hold where the reference
  // is. Judged only while this process has been running (a stall of its
  // own leaves the reports queued) and receives from others at all.
  stages_.update();
  static const std::vector<runtime::HealthMonitor::Instance> kNothing;
  const auto* silent = stage_watch_.lost(stages_, goal_ ? goal_sources_ : kNothing, now);
  if (silent == nullptr) return;
  const std::string lost = "the " + runtime::stage_name(silent->service);
  goal_->trajectory.evaluate(seconds(now - goal_->start), reference_);
  for (uint32_t j : joints_) hold_[j] = reference_.position[j];
  const uint64_t id = goal_->id;
  goal_.reset();
  status_.publish(id, armstack_GOAL_ABORTED, armstack_REASON_STAGE_LOST,
                  fmt::format("{} stopped answering (no health report for {:.2f} s): holding "
                              "position",
                              lost, std::chrono::duration<double>(stage_watch_.timeout()).count()));
  log_->warn("goal {}: {} stopped answering, holding position", id, lost);
}

bool Controller::check_lost(Clock::time_point now) {
  if (!holding_started_) return false;
  if (last_step_ && now - *last_step_ > frozen_limit_) {
    // Control itself was frozen past the watchdogs: the drivers have braked
    // meanwhile and the reference ran on. Start again from the arm.
    const auto frozen_ms = std::chrono::duration<double, std::milli>(now - *last_step_).count();
    log_->warn("control loop frozen for {:.0f} ms (watchdog {} ms): holding where the arm is",
               frozen_ms, frozen_limit_.count() / 1'000'000);
    lose_control(armstack_REASON_STAGE_LOST,
                 fmt::format("the controller was frozen for {:.0f} ms (watchdog {} ms): holding "
                             "where the arm is",
                             frozen_ms, frozen_limit_.count() / 1'000'000));
    return true;
  }
  if (!goal_) return false;
  for (uint32_t j : joints_) {
    // A driver braked mid-move: no command reached it within its timeout
    // (it or this loop was descheduled that long). The arm stopped while the
    // reference ran on; resuming would jerk it there.
    if (joint_states_.take_braked_since(j, goal_->start_wall_ns)) {
      log_->warn("joint {} was braked by its driver mid-move: holding where the arm is", j);
      lose_control(armstack_REASON_TIMEOUT,
                   fmt::format("joint {} braked by its driver mid-move (no command reached it "
                               "within its timeout)",
                               j));
      return true;
    }
  }
  return false;
}

void Controller::lose_control(armstack_ReasonCode reason, const std::string& why) {
  if (goal_) finish(armstack_GOAL_ABORTED, reason, why);
  if (pending_) {
    status_.publish(pending_->id, armstack_GOAL_ABORTED, reason, why + " before it started");
    pending_.reset();
  }
  holding_started_ = false;  // the next fresh tick holds where the arm is
  last_step_.reset();
}

void Controller::run(const runtime::StopSource& stop) {
  runtime::FixedRateLoop loop(robot_.proto.control_rate_hz(), std::string(name()));
  period_s_ = loop.period_s();
  if (loop.stall_injector()) {
    log_->warn("test stall injection in this loop: {}", loop.stall_injector()->describe());
  }
  const dds::DataAvailableListener intake(
      trajectories_.handle(), [this] { on_trajectories(); },
      [this](const std::string& e) { log_->error("trajectory intake: {}", e); });
  runtime::prepare_loop_thread(realtime_, *log_);
  uint64_t ticks = 0;
  while (!stop.stop_requested()) {
    loop.wait_next();
    const std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    const int64_t tick_ns = dds_time();
    joint_states_.update();
    if (ticks++ % 50 == 0) {
      check_trajectory_source(now);
      update_health();
      health_.set_loop(loop.statistics());
    }
    check_lost(now);
    const bool fresh = joint_states_.fresh(state_timeout_, joints_);
    if (!fresh && holding_started_) {
      // The watchdog: without feedback nothing can be controlled; brake now
      // rather than leave it to the drivers' own command timeout.
      braking_ = true;
      lose_control(armstack_REASON_STAGE_LOST,
                   fmt::format("the motor driver stopped answering (no joint states for {} ms): "
                               "joints braked",
                               state_timeout_.count() / 1'000'000));
    }
    if (!fresh) {
      if (braking_) brake(tick_ns);
      continue;
    }
    if (braking_) {
      braking_ = false;
      log_->info("joint states are back: releasing the brakes, holding where the arm is");
      update_health();
    }
    if (!holding_started_) {  // first feedback: hold where the arm is, bumplessly
      for (size_t k = 0; k < joints_.size(); ++k) {
        hold_[joints_[k]] = joint_states_.positions()[joints_[k]];
        loops_[k].reset(joint_states_.positions()[joints_[k]]);
      }
      holding_started_ = true;
    }
    take_trajectories(now);  // in case the listener left one for the tick
    const bool started = start_pending(now);
    step(now, tick_ns);
    if (started) announce_start();
    if (goal_) check_goal(now);
  }
  log_->info("loop statistics: {}", runtime::format(loop.statistics(), period_s_ * 1e6));
}

}  // namespace armstack::services
