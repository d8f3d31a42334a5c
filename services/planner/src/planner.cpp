#include "armstack/services/planner.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "armstack/dds/listener.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

planning::Motion motion_of(armstack_MotionType m) {
  return m == armstack_MOTION_PTP ? planning::Motion::ptp : planning::Motion::lin;
}

planning::Law law_of(armstack_TimeLawType l) {
  switch (l) {
    case armstack_LAW_TRAPEZOIDAL:
      return planning::Law::trapezoidal;
    case armstack_LAW_SCURVE:
      return planning::Law::scurve;
    default:
      return planning::Law::quintic;
  }
}

template <class Seq, class T>
void borrow(Seq& seq, std::vector<T>& v) {
  seq._buffer = v.data();
  seq._length = seq._maximum = static_cast<uint32_t>(v.size());
  seq._release = false;
}

// Row-major copy of a (points x joints) matrix, as the topic carries it.
std::vector<double> row_major(const Eigen::MatrixXd& m) {
  std::vector<double> out(static_cast<size_t>(m.size()));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      out.data(), m.rows(), m.cols()) = m;
  return out;
}

// What a goal's enums may hold; empty when all are known, else the problem.
std::string unknown_enums(armstack_MotionType motion, armstack_TimeLawType law,
                          std::optional<armstack_TrajectoryMode> mode) {
  if (motion != armstack_MOTION_LIN && motion != armstack_MOTION_PTP) {
    return fmt::format("unknown motion type {} (0 LIN, 1 PTP)", static_cast<int>(motion));
  }
  if (law != armstack_LAW_QUINTIC && law != armstack_LAW_TRAPEZOIDAL &&
      law != armstack_LAW_SCURVE) {
    return fmt::format("unknown time law {} (0 quintic, 1 trapezoidal, 2 S-curve)",
                       static_cast<int>(law));
  }
  if (mode && *mode != armstack_TRAJ_STRETCH && *mode != armstack_TRAJ_REJECT) {
    return fmt::format("unknown trajectory mode {} (0 stretch, 1 reject)", static_cast<int>(*mode));
  }
  return {};
}

}  // namespace

bool Planner::RecentIds::insert(uint64_t id) {
  if (!set_.insert(id).second) return false;
  order_.push_back(id);
  if (order_.size() > kRemembered) {
    set_.erase(order_.front());
    order_.pop_front();
  }
  return true;
}

Planner::Planner(const runtime::ServiceContext& context)
    : robot_(context.robot),
      log_(context.log),
      planner_(context.robot),
      participant_(context.participant),
      goals_(context.participant, topics::name(robot_.name(), topics::kGoal),
             dds::profile("command")),
      cancels_(context.participant, topics::name(robot_.name(), topics::kCancel),
               dds::profile("command")),
      programs_(context.participant, topics::name(robot_.name(), topics::kProgram),
                dds::profile("command")),
      statuses_(context.participant, topics::name(robot_.name(), topics::kGoalStatus),
                dds::profile("status")),
      gripper_states_(context.participant, topics::name(robot_.name(), topics::kGripperState),
                      dds::profile("state")),
      cartesian_(context.participant, topics::name(robot_.name(), topics::kCartesianTrajectory),
                 dds::profile("trajectory")),
      // Named, so a controller that loses this writer can say which stage it was.
      joint_(context.participant, topics::name(robot_.name(), topics::kJointTrajectory),
             dds::with_user_data(dds::profile("trajectory"), "planner")),
      gripper_commands_(context.participant, topics::name(robot_.name(), topics::kGripperCommand),
                        dds::profile("command")),
      status_(context.participant, robot_.name(), "planner"),
      joint_states_(context.participant, robot_.name(), robot_.joint_count()),
      downstream_(context.participant, robot_.name()),
      stage_timeout_(std::chrono::duration_cast<std::chrono::milliseconds>(
          std::chrono::duration<double>(robot_.proto.watchdogs().stage_timeout_s()))),
      stage_watch_("planner", stage_timeout_) {
  joint_states_.log_refusals_to(log_);
  const auto& p = robot_.proto.planner();
  log_->info(
      "planner for {}: LIN and PTP moves, speed <= {} m/s, acceleration <= {} m/s^2, "
      "one point every {} s, preemption {} s ahead",
      robot_.name(), p.max_speed_m_s(), p.max_acceleration_m_s2(), p.sample_period_s(),
      p.preempt_lead_s());
}

template <class Fn>
void Planner::guarded(uint64_t id, const char* what, Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    log_->error("{} {}: {}", what, id, e.what());
    status_.publish(id, armstack_GOAL_REJECTED, armstack_REASON_INTERNAL,
                    std::string("planner error: ") + e.what());
  }
}

void Planner::update_health() {
  joint_states_.update();
  downstream_.update();
  std::string why;
  if (!joint_states_.fresh(500ms)) {
    why = "waiting for joint states of all joints (motor drivers running?)";
  } else if (cartesian_.matched() == 0) {
    why = "waiting for an ik service to subscribe to " + cartesian_.topic_name();
  } else if (!downstream_.ready("ik", stage_timeout_)) {
    why = "waiting for the ik service to report ready";
  } else if (joint_.matched() == 0) {
    why = "waiting for a controller to subscribe to " + joint_.topic_name();
  } else if (!downstream_.ready_for_all_joints("controller", robot_.joint_count(),
                                               stage_timeout_)) {
    why = "waiting for controllers of every joint to report ready";
  }
  health_.report_readiness(why, *log_);
  not_ready_ = why;
}

void Planner::run(const runtime::StopSource& stop) {
  // Goals are planned on arrival (the goal's critical path); everything else
  // is served from this thread.
  const dds::DataAvailableListener intake(
      goals_.handle(),
      [this] {
        const std::lock_guard lock(mutex_);
        // Only the newest goal of a burst is planned: each would replace the
        // one before, and a flood must not queue work without bound.
        std::vector<armstack_GoalPose> burst;
        goals_.take_each(
            [&](const armstack_GoalPose& g, const dds_sample_info_t&) { burst.push_back(g); });
        for (size_t i = 0; i + 1 < burst.size(); ++i) {
          const auto& g = burst[i];
          if (!known_ids_.insert(g.goal_id)) continue;  // reused: its statuses were sent
          status_.publish(
              g.goal_id, armstack_GOAL_PREEMPTED, armstack_REASON_PREEMPTED,
              fmt::format("replaced by goal {} before it was planned", burst.back().goal_id));
        }
        if (burst.size() > 1) {
          bursts_.warn(*log_, [&] {
            return fmt::format("{} goals at once: only the newest, {}, is planned", burst.size(),
                               burst.back().goal_id);
          });
        }
        if (!burst.empty()) {
          const auto& g = burst.back();
          guarded(g.goal_id, "goal", [&] { on_goal(g); });
        }
      },
      [this](const std::string& e) { log_->error("goal intake: {}", e); });
  dds::WaitSet waitset(participant_);
  waitset.attach(cancels_.condition(), 2);
  waitset.attach(programs_.condition(), 3);
  waitset.attach(statuses_.condition(), 4);
  waitset.attach(gripper_states_.condition(), 5);
  while (!stop.stop_requested()) {
    waitset.wait(20ms);
    const std::lock_guard lock(mutex_);
    update_health();
    statuses_.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      guarded(s.goal_id, "status", [&] { on_status(s); });
    });
    gripper_states_.take_each([&](const armstack_GripperState& s, const dds_sample_info_t&) {
      guarded(s.goal_id, "gripper state", [&] { on_gripper(s); });
    });
    cancels_.take_each([&](const armstack_CancelRequest& c, const dds_sample_info_t&) {
      guarded(c.goal_id, "cancel", [&] { on_cancel(c); });
    });
    programs_.take_each([&](const armstack_Program& p, const dds_sample_info_t&) {
      guarded(p.program_id, "program", [&] { on_program(p); });
    });
    check_program_timers();
    check_stages();
  }
}

void Planner::watch_stages() {
  // Every instance that answers now and serves the goal: one that goes
  // silent is lost even when a restarted instance answers in its place (the
  // new one knows nothing of the goal).
  std::vector<std::string> services = {"controller", "motor_driver"};
  if (active_ && active_->via_ik && !active_->is_stop) services.emplace_back("ik");
  if (program_ && program_->index < program_->steps.size() &&
      program_->steps[program_->index].type == armstack_STEP_GRIPPER) {
    services.emplace_back("gripper");
  }
  watched_ = downstream_.answering(services, stage_timeout_);
}

std::string Planner::lost_stage() {
  static const std::vector<runtime::HealthMonitor::Instance> kNothing;
  const auto* e =
      stage_watch_.lost(downstream_, active_ || program_ ? watched_ : kNothing, Clock::now());
  if (e == nullptr) return {};
  const size_t n = robot_.joint_count();
  const std::string who = runtime::stage_name(e->service);
  std::string joints;
  for (size_t j = 0; j < n; ++j) {
    if (e->joint_mask & (1u << j)) joints += (joints.empty() ? "" : ", ") + std::to_string(j);
  }
  const std::string what = e->state == runtime::ServiceState::stopping
                               ? "it is stopping"
                               : fmt::format("no health report for {:.2f} s",
                                             std::chrono::duration<double>(stage_timeout_).count());
  return e->joint_mask != 0 && !covers_all(e->joint_mask, n)
             ? fmt::format("the {} of joint {} stopped answering ({})", who, joints, what)
             : fmt::format("the {} stopped answering ({})", who, what);
}

void Planner::check_stages() {
  const std::string lost = lost_stage();
  if (lost.empty()) return;
  if (active_ && active_->is_stop && !program_) {
    // A stop that cannot be tracked any more: the drivers brake by themselves.
    log_->warn("controlled stop {}: {}", active_->id, lost);
    active_.reset();
    return;
  }
  log_->warn("{}: ending {} {}", lost, program_ ? "program" : "goal",
             program_ ? program_->id : active_->id);
  stop_active(armstack_REASON_STAGE_LOST, lost);
}

void Planner::reject(uint64_t id, armstack_ReasonCode reason, const std::string& text) {
  log_->warn("goal {} rejected ({}): {}", id, to_string(reason), text);
  status_.publish(id, armstack_GOAL_REJECTED, reason, text);
}

planning::StartState Planner::start_state(int64_t& start_time_ns) {
  start_time_ns = 0;
  joint_states_.update();
  if (active_) {
    const double lead_s =
        std::max(robot_.proto.planner().preempt_lead_s(), 2 * planning_time_s_ + 0.005);
    const auto lead_ns = static_cast<int64_t>(lead_s * 1e9);
    const int64_t switch_ns = dds_time() + lead_ns;
    const double tau = static_cast<double>(switch_ns - active_->start_wall_ns) * 1e-9;
    if (tau < active_->joints.duration()) {
      trajectory::JointSample ref;
      active_->joints.evaluate(tau, ref);
      start_time_ns = switch_ns;
      return {ref.position, ref.velocity, ref.acceleration};
    }
    // The active plan has ended: start where it ends, at rest.
    return planning::StartState::at_rest(active_->joints.final_position());
  }
  return planning::StartState::at_rest(joint_states_.positions());
}

std::string Planner::start_motion(const MoveRequest& move) {
  // Readiness as of the loop's last check (at most 20 ms old): checking here
  // would put two DDS takes on every goal's critical path.
  if (!not_ready_.empty()) {
    reject(move.id, armstack_REASON_NOT_READY, not_ready_);
    return not_ready_;
  }
  // A preemption takes over at a set instant; planning that ends after it
  // would make the arm jump, so plan again from a later instant (the lead
  // follows the planning time just measured).
  int64_t start_time_ns = 0;
  planning::StartState start;
  std::optional<kinematics::Expected<planning::PlannedMotion>> plan;
  for (int attempt = 0; attempt < 3; ++attempt) {
    start = start_state(start_time_ns);
    planning::MotionRequest request;
    request.start = start;
    request.target = move.target;
    request.motion = move.motion;
    request.law = move.law;
    request.duration = move.duration;
    request.on_limit = move.on_limit;
    const auto planning_started = Clock::now();
    plan = planner_.plan(request);
    const double took = std::chrono::duration<double>(Clock::now() - planning_started).count();
    planning_time_s_ = std::max(0.9 * planning_time_s_, took);
    if (start_time_ns == 0 || dds_time() + 2'000'000 < start_time_ns) break;
    log_->warn(
        "goal {}: planning took {:.1f} ms, past the take-over time; planning again further ahead",
        move.id, took * 1e3);
  }
  if (!*plan) {
    reject(move.id, reason_for(plan->error().code), plan->error().message);
    return plan->error().message;
  }
  // The trajectory first: it is on the goal's critical path, the status and
  // the log line are not (statuses of different stages are not ordered anyway).
  publish(move, **plan, start, start_time_ns);
  watch_stages();
  status_.publish(move.id, armstack_GOAL_ACCEPTED, armstack_REASON_NONE, (*plan)->summary);
  log_->info("goal {} accepted: {}", move.id, (*plan)->summary);
  return {};
}

void Planner::publish(const MoveRequest& move, const planning::PlannedMotion& plan,
                      const planning::StartState& start, int64_t start_time_ns) {
  std::vector<double> times = plan.times;
  // Validate before anything is published (throws on a bad plan).
  trajectory::SampledTrajectory joints(times, plan.q, plan.qd, plan.qdd);
  active_ = ActivePlan{move.id,
                       std::move(joints),
                       start_time_ns != 0 ? start_time_ns : dds_time(),
                       0,
                       plan.motion == planning::Motion::lin,
                       move.is_stop};
  ++plan_seq_;
  if (plan.motion == planning::Motion::lin) {
    std::vector<armstack_CartesianPoint> points(times.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      points[i] = {times[i],
                   {plan.p(r, 0), plan.p(r, 1), plan.p(r, 2)},
                   {plan.v(r, 0), plan.v(r, 1), plan.v(r, 2)},
                   {plan.a(r, 0), plan.a(r, 1), plan.a(r, 2)}};
    }
    std::vector<double> seed(start.q.data(), start.q.data() + start.q.size());
    armstack_CartesianTrajectory out{};
    out.goal_id = move.id;
    out.goal_stamp = move.stamp;
    out.start_time_ns = start_time_ns;
    out.plan_seq = plan_seq_;
    borrow(out.start_joints, seed);
    borrow(out.points, points);
    cartesian_.write(out);
    return;
  }
  // PTP and stops are already in joint space: straight to the controller.
  std::vector<double> q = row_major(plan.q), qd = row_major(plan.qd), qdd = row_major(plan.qdd);
  armstack_JointTrajectory out{};
  out.goal_id = move.id;
  out.goal_stamp = move.stamp;
  out.start_time_ns = start_time_ns;
  out.plan_seq = plan_seq_;
  out.joint_count = static_cast<uint32_t>(plan.q.cols());
  borrow(out.time_from_start_s, times);
  borrow(out.positions, q);
  borrow(out.velocities, qd);
  borrow(out.accelerations, qdd);
  joint_.write(out);
}

void Planner::on_goal(const armstack_GoalPose& goal) {
  if (!known_ids_.insert(goal.goal_id)) {
    // Its statuses would be mistaken for the earlier goal's.
    reject(goal.goal_id, armstack_REASON_INVALID_GOAL,
           fmt::format("goal id {} was already used; give every goal a new id", goal.goal_id));
    return;
  }
  if (const auto bad = unknown_enums(goal.motion, goal.time_law, goal.mode); !bad.empty()) {
    reject(goal.goal_id, armstack_REASON_INVALID_GOAL, bad);
    return;
  }
  if (program_) {
    end_program(armstack_GOAL_PREEMPTED, armstack_REASON_PREEMPTED,
                fmt::format("replaced by goal {}", goal.goal_id));
  }
  MoveRequest move;
  move.id = goal.goal_id;
  move.stamp = goal.stamp;
  move.target = {goal.position.x, goal.position.y, goal.position.z};
  move.motion = motion_of(goal.motion);
  move.law = law_of(goal.time_law);
  move.duration = goal.duration_s;
  move.on_limit =
      goal.mode == armstack_TRAJ_REJECT ? planning::OnLimit::reject : planning::OnLimit::stretch;
  start_motion(move);
}

void Planner::on_cancel(const armstack_CancelRequest& cancel) {
  const uint64_t target = program_ ? program_->id : (active_ ? active_->id : 0);
  if (target == 0 || (cancel.goal_id != 0 && cancel.goal_id != target)) {
    idle_cancels_.warn(*log_, [&] {
      return fmt::format("cancel of goal {}: nothing active to stop", cancel.goal_id);
    });
    return;
  }
  stop_active(armstack_REASON_CANCELED, "canceled");
}

void Planner::stop_active(armstack_ReasonCode reason, const std::string& why) {
  const uint64_t target = program_ ? program_->id : (active_ ? active_->id : 0);
  if (target == 0) return;
  const std::string summary = publish_stop(target);
  const std::string text = why + summary;
  if (program_) {
    end_program(armstack_GOAL_ABORTED, reason, text);
  } else {
    status_.publish(target, armstack_GOAL_ABORTED, reason, text);
  }
  log_->info("goal {} {}", target, text);
}

std::string Planner::publish_stop(uint64_t target) {
  int64_t start_time_ns = 0;
  const planning::StartState start = start_state(start_time_ns);
  const auto stop = planner_.plan_stop(start);
  if (!stop) {
    active_.reset();
    return ", but no stop could be planned: " + stop.error().message;
  }
  MoveRequest move;
  move.id = target ^ 0x5707000000000ULL;  // the stop is a motion of its own
  move.motion = planning::Motion::ptp;
  move.is_stop = true;
  publish(move, *stop, start, start_time_ns);
  return ": " + stop->summary;
}

void Planner::on_status(const armstack_GoalStatus& s) {
  // Our own statuses come back too; the ik (rejects) and the controllers
  // (start, end) tell what happened to a plan.
  if (std::string_view(s.stage) == "planner") return;
  bool plan_done = false, plan_failed = false;
  if (active_ && s.goal_id == active_->id) {
    if (s.state == armstack_GOAL_EXECUTING && s.trajectory_start_ns != 0) {
      active_->start_wall_ns = s.trajectory_start_ns;
    } else if (s.state == armstack_GOAL_SUCCEEDED) {
      // With a controller per joint, the goal is done when all are.
      active_->settled_joints |= s.joint_mask == 0 ? ~0u : s.joint_mask;
      plan_done = covers_all(active_->settled_joints, robot_.joint_count());
    } else if (is_terminal(s.state)) {
      plan_failed = true;
    }
  }
  if (plan_done) {
    status_.publish(s.goal_id, armstack_GOAL_SUCCEEDED, armstack_REASON_NONE,
                    std::string("every joint settled: ") + s.text, 1.0);
  }
  // One joint's controller (of several) gave up on the move: the others
  // would go on tracking it alone, off the path. Stop them.
  const bool others_running = plan_failed && !active_->is_stop && s.joint_mask != 0 &&
                              !covers_all(s.joint_mask, robot_.joint_count());
  if (others_running) {
    log_->warn("goal {}: the controller of joints {:#x} ended it ({}); stopping the other joints{}",
               s.goal_id, s.joint_mask, to_string(s.state), publish_stop(s.goal_id));
  } else if (plan_done || plan_failed) {
    active_.reset();
  }
  if (!program_ || s.goal_id != program_->step_goal) return;
  if (plan_done) {
    ++program_->index;
    advance_program();
  } else if (is_terminal(s.state) && s.state != armstack_GOAL_SUCCEEDED) {
    end_program(armstack_GOAL_ABORTED, s.reason,
                fmt::format("step {} ({}) {}: {}", program_->index + 1,
                            program_->steps[program_->index].label, to_string(s.state), s.text));
  }
}

void Planner::on_gripper(const armstack_GripperState& g) {
  if (!program_ || g.goal_id != program_->step_goal) return;
  const auto& step = program_->steps[program_->index];
  if (step.type != armstack_STEP_GRIPPER) return;
  if ((step.gripper_close && g.closed) || (!step.gripper_close && g.opened)) {
    ++program_->index;
    advance_program();
  }
}

void Planner::on_program(const armstack_Program& p) {
  // A bad program is refused before it replaces the running one.
  if (!known_ids_.insert(p.program_id)) {
    reject(
        p.program_id, armstack_REASON_INVALID_GOAL,
        fmt::format("program id {} was already used; give every program a new id", p.program_id));
    return;
  }
  if (p.steps._length == 0) {
    reject(p.program_id, armstack_REASON_BAD_PROGRAM, "program has no steps");
    return;
  }
  if (p.steps._length > kMaxProgramSteps) {
    reject(p.program_id, armstack_REASON_BAD_PROGRAM,
           fmt::format("program has {} steps; at most {}", p.steps._length, kMaxProgramSteps));
    return;
  }
  for (uint32_t i = 0; i < p.steps._length; ++i) {
    const armstack_ProgramStep& step = p.steps._buffer[i];
    std::string bad;
    if (step.type == armstack_STEP_MOVE) {
      bad = unknown_enums(step.motion, step.time_law, std::nullopt);
    } else if (step.type != armstack_STEP_GRIPPER && step.type != armstack_STEP_WAIT) {
      bad = fmt::format("unknown step type {} (0 move, 1 gripper, 2 wait)",
                        static_cast<int>(step.type));
    } else if (step.type == armstack_STEP_WAIT &&
               !(std::isfinite(step.duration_s) && step.duration_s >= 0 &&
                 step.duration_s <= 3600)) {
      bad = fmt::format("a wait of {:g} s; give 0 to 3600 s", step.duration_s);
    }
    if (!bad.empty()) {
      reject(p.program_id, armstack_REASON_BAD_PROGRAM, fmt::format("step {}: {}", i + 1, bad));
      return;
    }
  }
  if (program_) {
    end_program(armstack_GOAL_PREEMPTED, armstack_REASON_PREEMPTED,
                fmt::format("replaced by program {}", p.program_id));
  }
  ProgramRun run;
  run.id = p.program_id;
  run.name = p.name;
  run.steps.assign(p.steps._buffer, p.steps._buffer + p.steps._length);
  program_ = std::move(run);
  log_->info("program {} '{}' accepted: {} steps", p.program_id, p.name, p.steps._length);
  status_.publish(p.program_id, armstack_GOAL_ACCEPTED, armstack_REASON_NONE,
                  fmt::format("program '{}' with {} steps", p.name, p.steps._length));
  advance_program();
}

void Planner::advance_program() {
  if (!program_) return;
  ProgramRun& run = *program_;
  run.deadline.reset();
  if (run.index >= run.steps.size()) {
    return end_program(armstack_GOAL_SUCCEEDED, armstack_REASON_NONE,
                       fmt::format("all {} steps done", run.steps.size()));
  }
  const armstack_ProgramStep& step = run.steps[run.index];
  run.step_goal = run.id + run.index + 1;
  const double progress = static_cast<double>(run.index) / static_cast<double>(run.steps.size());
  status_.publish(run.id, armstack_GOAL_EXECUTING, armstack_REASON_NONE,
                  fmt::format("step {}/{}: {}", run.index + 1, run.steps.size(), step.label),
                  progress);
  switch (step.type) {
    case armstack_STEP_MOVE: {
      MoveRequest move;
      move.id = run.step_goal;
      move.target = {step.target.x, step.target.y, step.target.z};
      move.motion = motion_of(step.motion);
      move.law = law_of(step.time_law);
      move.duration = step.duration_s;
      const std::string error = start_motion(move);
      if (!error.empty()) {
        return end_program(armstack_GOAL_ABORTED, armstack_REASON_BAD_PROGRAM,
                           fmt::format("step {} ({}): {}", run.index + 1, step.label, error));
      }
      // Its end is reported by the controller; never wait forever for it.
      const double limit = (active_ ? active_->joints.duration() : 0.0) +
                           robot_.proto.tolerances().timeout_margin_s() + 5.0;
      run.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(limit));
      return;
    }
    case armstack_STEP_GRIPPER: {
      if (gripper_commands_.matched() == 0) {
        return end_program(armstack_GOAL_ABORTED, armstack_REASON_NOT_READY,
                           fmt::format("step {} ({}): no gripper on this robot is running",
                                       run.index + 1, step.label));
      }
      armstack_GripperCommand command{};
      command.goal_id = run.step_goal;
      command.close = step.gripper_close;
      gripper_commands_.write(command);
      watch_stages();
      run.deadline = Clock::now() + 5s;
      return;
    }
    case armstack_STEP_WAIT: {
      watch_stages();
      const double seconds =
          std::isfinite(step.duration_s)
              ? std::clamp(step.duration_s, 0.0, robot_.proto.planner().max_duration_s())
              : 0.0;
      run.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(seconds));
      return;
    }
  }
}

void Planner::check_program_timers() {
  if (!program_ || !program_->deadline || Clock::now() < *program_->deadline) return;
  const auto& step = program_->steps[program_->index];
  if (step.type == armstack_STEP_WAIT) {
    ++program_->index;
    return advance_program();
  }
  end_program(
      armstack_GOAL_ABORTED, armstack_REASON_TIMEOUT,
      fmt::format("step {} ({}): no end reported in time", program_->index + 1, step.label));
}

void Planner::end_program(armstack_GoalState state, armstack_ReasonCode reason,
                          const std::string& text) {
  if (!program_) return;
  const auto level = state == armstack_GOAL_SUCCEEDED ? spdlog::level::info : spdlog::level::warn;
  log_->log(level, "program {} '{}' {}: {}", program_->id, program_->name, to_string(state), text);
  status_.publish(program_->id, state, reason, text, state == armstack_GOAL_SUCCEEDED ? 1.0 : 0.0);
  program_.reset();
}

}  // namespace armstack::services
