// armstack goal / cancel / program: talking to the planner.
#include <spdlog/fmt/fmt.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "armstack/config/program.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace topics = runtime::topics;

int exit_code_for(armstack_GoalState state) {
  switch (state) {
    case armstack_GOAL_SUCCEEDED:
      return kOk;
    case armstack_GOAL_REJECTED:
      return kRejected;
    default:
      return kAborted;
  }
}

const std::map<std::string, armstack_MotionType> kMotions = {{"lin", armstack_MOTION_LIN},
                                                             {"ptp", armstack_MOTION_PTP}};
const std::map<std::string, armstack_TimeLawType> kLaws = {
    {"quintic", armstack_LAW_QUINTIC},
    {"trapezoidal", armstack_LAW_TRAPEZOIDAL},
    {"scurve", armstack_LAW_SCURVE}};

// A session with the planner of one robot: participant, status reader,
// health, joint states.
class PlannerSession {
 public:
  PlannerSession(const BusOptions& bus, bool json)
      : bus_(bus),
        json_(json),
        robot_(find_robot_config(bus.robot)),
        name_(robot_name(bus, robot_)),
        participant_(make_participant(bus)),
        statuses_(*participant_, topics::name(name_, topics::kGoalStatus), dds::profile("status")),
        health_(*participant_, name_) {
    if (robot_) {
      joint_states_.emplace(*participant_, name_, robot_->joint_count());
      kinematics_ = model::make_kinematics(*robot_);
    }
  }

  const dds::Participant& participant() const { return *participant_; }
  const std::string& name() const { return name_; }
  const std::optional<config::RobotConfig>& robot() const { return robot_; }

  void say(const std::string& line) const {
    if (!json_) std::cout << line << std::endl;
  }

  // The planner reports ready only when the whole chain behind it is.
  template <class Writer>
  bool wait_until_ready(const Writer& writer, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (!health_.ready("planner") || writer.matched() == 0) {
      if (Clock::now() > deadline) {
        std::string detail = "no planner seen";
        for (const auto& [key, e] : health_.entries()) {
          if (e.service == "planner") detail = "planner says: " + e.detail;
        }
        std::cerr << "armstack: no ready planner for robot '" << name_ << "' on domain "
                  << bus_.domain << " within " << timeout_s << " s (" << detail
                  << "); start the services (scripts/demo shows how) or check --robot/--domain\n";
        return false;
      }
      std::this_thread::sleep_for(10ms);
      health_.update();
    }
    // A logger (the logger service, or `armstack record --robot`) subscribes
    // to a new writer only after it has discovered it and looked up its
    // type, so a message sent at the first match would be missing from its
    // recording: wait for its reader too, briefly. Services report health
    // every 100 ms: listen one round more, and until every health writer
    // already matched has been heard from (at most 1 s), to see a logger.
    const auto listening = Clock::now();
    const auto loggers_ready = [&] {
      return health_.ready_count("logger") + health_.ready_count("recorder");
    };
    while (Clock::now() < listening + 1s &&
           (Clock::now() < listening + 150ms || health_.unheard_writers() > 0) &&
           loggers_ready() == 0) {
      std::this_thread::sleep_for(10ms);
      health_.update();
    }
    const size_t loggers = loggers_ready();
    if (loggers == 0) return true;
    const size_t readers = health_.ready_count("planner") + loggers;
    const auto logger_deadline = std::min<decltype(deadline)>(deadline, Clock::now() + 5s);
    while (writer.matched() < readers) {
      if (Clock::now() > logger_deadline) {
        std::cerr << "armstack: warning: a logger runs on domain " << bus_.domain
                  << " but has not subscribed within 5 s; this message may be missing from "
                     "its recording\n";
        break;
      }
      std::this_thread::sleep_for(10ms);
    }
    return true;
  }

  // Prints every status of `id` until a final one; nullopt after `timeout_s`.
  std::optional<armstack_GoalStatus> follow(uint64_t id, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    dds::WaitSet waitset(*participant_);
    waitset.attach(statuses_.condition(), 1);
    std::optional<armstack_GoalStatus> final_status;
    // The planner owns the goal: if it stops answering, nobody will end the
    // goal (or the program), so say so instead of waiting out the timeout.
    const auto stage_timeout = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::duration<double>(robot_ ? robot_->proto.watchdogs().stage_timeout_s() : 1.0));
    // The planner that has the goal: a restarted one does not know it.
    health_.update();
    const auto planners = health_.answering({"planner"}, stage_timeout);
    runtime::StageWatch watch("planner", stage_timeout);
    while (!final_status && Clock::now() < deadline) {
      waitset.wait(20ms);
      health_.update();
      if (watch.lost(health_, planners, Clock::now()) != nullptr) {
        const bool all_silent = health_.since_newest_other_than("planner") >= 4 * stage_timeout;
        armstack_GoalStatus lost{};
        lost.goal_id = id;
        lost.state = armstack_GOAL_ABORTED;
        lost.reason = armstack_REASON_STAGE_LOST;
        const std::string text = fmt::format(
            "the planner stopped answering (no health report for {:.2f} s{}); the goal's end is "
            "unknown",
            std::chrono::duration<double>(all_silent ? 4 * stage_timeout : stage_timeout).count(),
            all_silent ? ", nor from any other service" : "");
        std::snprintf(lost.stage, sizeof lost.stage, "%s", "armstack");
        std::snprintf(lost.text, sizeof lost.text, "%s", text.c_str());
        say("goal " + std::to_string(id) + ": aborted (armstack) reason stage_lost: " + text);
        final_status = lost;
        break;
      }
      statuses_.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
        if (s.goal_id != id || final_status) return;
        const bool progress_only = s.state == armstack_GOAL_EXECUTING && s.progress > 0 &&
                                   std::string_view(s.stage) == "controller";
        std::string line = "goal " + std::to_string(s.goal_id) + ": " +
                           std::string(services::to_string(s.state)) + " (" + s.stage + ")";
        if (s.reason != armstack_REASON_NONE) {
          line += " reason " + std::string(services::to_string(s.reason));
        }
        if (progress_only) {
          line += " " + std::to_string(static_cast<int>(std::lround(s.progress * 100))) + "%";
        } else if (s.text[0] != '\0') {
          line += std::string(": ") + s.text;
        }
        say(line);
        if (robot_ ? services::ends_goal(s, robot_->joint_count())
                   : services::is_terminal(s.state)) {
          final_status = s;
        }
      });
    }
    return final_status;
  }

  // The result as JSON; with a config, the reached pose from the joint
  // states the drivers report now.
  nlohmann::json result(const armstack_GoalStatus& s, std::optional<Eigen::Vector3d> target,
                        double elapsed) {
    nlohmann::json out = {{"goal_id", s.goal_id},
                          {"state", services::to_string(s.state)},
                          {"reason", services::to_string(s.reason)},
                          {"stage", s.stage},
                          {"text", s.text},
                          {"elapsed_s", elapsed}};
    if (target) out["goal"] = {target->x(), target->y(), target->z()};
    if (s.state != armstack_GOAL_SUCCEEDED || !kinematics_) return out;
    const auto state_deadline = Clock::now() + 2s;
    joint_states_->update();
    while (!joint_states_->fresh(50ms) && Clock::now() < state_deadline) {
      std::this_thread::sleep_for(5ms);
      joint_states_->update();
    }
    const Eigen::VectorXd& q = joint_states_->positions();
    const auto reached = kinematics_->forward(q);
    if (!reached) return out;
    out["reached"] = {reached->x(), reached->y(), reached->z()};
    out["joint_positions"] = std::vector<double>(q.data(), q.data() + q.size());
    char line[200];
    if (target) {
      const double error_mm = (*reached - *target).norm() * 1e3;
      out["error_mm"] = error_mm;
      std::snprintf(line, sizeof line,
                    "reached (%.5f, %.5f, %.5f) m, error %.4f mm, %.3f s after sending",
                    reached->x(), reached->y(), reached->z(), error_mm, elapsed);
    } else {
      std::snprintf(line, sizeof line, "ended at (%.5f, %.5f, %.5f) m, %.3f s after sending",
                    reached->x(), reached->y(), reached->z(), elapsed);
    }
    say(line);
    return out;
  }

 private:
  BusOptions bus_;
  bool json_;
  std::optional<config::RobotConfig> robot_;
  std::string name_;
  std::unique_ptr<dds::Participant> participant_;
  dds::Reader<armstack_GoalStatus> statuses_;
  runtime::HealthMonitor health_;
  std::optional<services::JointStateCache> joint_states_;
  std::unique_ptr<model::RobotKinematics> kinematics_;
};

// Shared by goal and program: follow to the end, print, exit code.
int finish(PlannerSession& session, uint64_t id, Clock::time_point sent, double timeout_s,
           const std::optional<Eigen::Vector3d>& target, bool json) {
  const auto final_status = session.follow(id, timeout_s);
  if (!final_status) {
    std::cerr << "armstack: no final status for " << id << " within " << timeout_s << " s\n";
    return kTimeout;
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - sent).count();
  const auto out = session.result(*final_status, target, elapsed);
  if (json) std::cout << out.dump() << "\n";
  return exit_code_for(final_status->state);
}

struct GoalOptions {
  BusOptions bus;
  std::vector<double> xyz;
  double duration = 0;
  std::string motion = "lin", law = "quintic";
  bool wait = false, json = false, reject_on_limits = false;
  double ready_timeout = 15, timeout = 0;
};

int run_goal(const GoalOptions& o) {
  PlannerSession session(o.bus, o.json);
  dds::Writer<armstack_GoalPose> goals(
      session.participant(), topics::name(session.name(), topics::kGoal), dds::profile("command"));
  if (!session.wait_until_ready(goals, o.ready_timeout)) return kTimeout;
  const Eigen::Vector3d target(o.xyz[0], o.xyz[1], o.xyz[2]);
  armstack_GoalPose goal{};
  goal.goal_id = services::new_goal_id();
  goal.position = {target.x(), target.y(), target.z()};
  goal.duration_s = o.duration;
  goal.mode = o.reject_on_limits ? armstack_TRAJ_REJECT : armstack_TRAJ_STRETCH;
  goal.motion = kMotions.at(o.motion);
  goal.time_law = kLaws.at(o.law);
  const auto sent = Clock::now();
  goals.write(goal);
  session.say("goal " + std::to_string(goal.goal_id) + " sent to " + goals.topic_name());
  if (!o.wait) {
    // Make sure the planner has it before this process (and its writer) goes.
    dds::check(dds_wait_for_acks(goals.handle(), DDS_SECS(5)),
               "wait for the planner to receive the goal");
    if (o.json)
      std::cout << nlohmann::json{{"goal_id", goal.goal_id}, {"state", "sent"}}.dump() << "\n";
    return kOk;
  }
  const double timeout = o.timeout > 0 ? o.timeout : std::max(o.duration, 0.0) + 30.0;
  return finish(session, goal.goal_id, sent, timeout, target, o.json);
}

struct CancelOptions {
  BusOptions bus;
  uint64_t goal_id = 0;
  bool json = false;
  double timeout = 5;
};

int run_cancel(const CancelOptions& o) {
  PlannerSession session(o.bus, o.json);
  dds::Writer<armstack_CancelRequest> cancels(session.participant(),
                                              topics::name(session.name(), topics::kCancel),
                                              dds::profile("command"));
  // A cancel matters most when something is wrong downstream: it needs only
  // the planner to listen, not the whole chain to be ready.
  if (!cancels.wait_for_readers(1, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::duration<double>(o.timeout)))) {
    std::cerr << "armstack cancel: no planner for robot '" << session.name() << "' on domain "
              << o.bus.domain << " within " << o.timeout << " s\n";
    return kTimeout;
  }
  armstack_CancelRequest cancel{};
  cancel.goal_id = o.goal_id;
  cancels.write(cancel);
  dds::check(dds_wait_for_acks(cancels.handle(), DDS_SECS(5)),
             "wait for the planner to receive the cancel");
  session.say(o.goal_id == 0 ? "cancel sent for the active goal"
                             : "cancel sent for goal " + std::to_string(o.goal_id));
  if (o.json) std::cout << nlohmann::json{{"state", "sent"}, {"goal_id", o.goal_id}}.dump() << "\n";
  return kOk;
}

struct ProgramOptions {
  BusOptions bus;
  std::string file;
  bool wait = false, json = false, check_only = false;
  double ready_timeout = 15, timeout = 600;
};

int run_program(const ProgramOptions& options) {
  ProgramOptions o = options;
  if (o.bus.robot.empty()) {
    o.bus.robot = config::program_robot(o.file);  // the robot the program names
    if (o.bus.robot.empty()) {
      throw config::ConfigError(o.file +
                                ": the program names no robot: add robot: \"NAME\" to "
                                "it, or give --robot NAME");
    }
  }
  // Checked before anything is sent: a bad program moves nothing.
  const auto robot = find_robot_config(o.bus.robot);
  if (!robot) {
    throw config::ConfigError(
        "program run needs the robot's config to check the program: give "
        "--robot CONFIG (a .pbtxt path or a name in deploy/robots)");
  }
  const config::LoadedProgram program = config::load_program(o.file, *robot);
  if (o.check_only) {
    std::cout << o.file << ": program '" << program.proto.name() << "' is valid, "
              << program.steps.size() << " steps\n";
    return kOk;
  }
  PlannerSession session(o.bus, o.json);
  dds::Writer<armstack_Program> programs(session.participant(),
                                         topics::name(session.name(), topics::kProgram),
                                         dds::profile("command"));
  if (!session.wait_until_ready(programs, o.ready_timeout)) return kTimeout;
  std::vector<armstack_ProgramStep> steps;
  for (const auto& s : program.steps) {
    armstack_ProgramStep step{};
    step.type = s.kind == config::ResolvedStep::move      ? armstack_STEP_MOVE
                : s.kind == config::ResolvedStep::gripper ? armstack_STEP_GRIPPER
                                                          : armstack_STEP_WAIT;
    std::strncpy(step.label, s.label.c_str(), sizeof step.label - 1);
    step.target = {s.target.x(), s.target.y(), s.target.z()};
    step.motion = s.motion == config::LIN ? armstack_MOTION_LIN : armstack_MOTION_PTP;
    step.time_law = s.law == config::TRAPEZOIDAL ? armstack_LAW_TRAPEZOIDAL
                    : s.law == config::S_CURVE   ? armstack_LAW_SCURVE
                                                 : armstack_LAW_QUINTIC;
    step.duration_s = s.duration_s;
    step.gripper_close = s.close;
    steps.push_back(step);
  }
  armstack_Program message{};
  message.program_id = services::new_goal_id();
  std::strncpy(message.name, program.proto.name().c_str(), sizeof message.name - 1);
  message.steps._buffer = steps.data();
  message.steps._length = message.steps._maximum = static_cast<uint32_t>(steps.size());
  message.steps._release = false;
  const auto sent = Clock::now();
  programs.write(message);
  session.say("program '" + program.proto.name() + "' (" + std::to_string(steps.size()) +
              " steps) sent as " + std::to_string(message.program_id));
  if (!o.wait) {
    dds::check(dds_wait_for_acks(programs.handle(), DDS_SECS(5)),
               "wait for the planner to receive the program");
    if (o.json)
      std::cout << nlohmann::json{{"goal_id", message.program_id}, {"state", "sent"}}.dump()
                << "\n";
    return kOk;
  }
  return finish(session, message.program_id, sent, o.timeout, std::nullopt, o.json);
}

}  // namespace

Run add_goal_command(CLI::App& app) {
  auto o = std::make_shared<GoalOptions>();
  add_bus_options(app, o->bus);
  app.add_option("--xyz", o->xyz, "goal position X Y Z in m (five-bar: Z ignored)")
      ->expected(3)
      ->required();
  app.add_option("--duration", o->duration,
                 "move duration in s (default: the fastest within the limits)")
      ->check(non_negative());
  app.add_option("--motion", o->motion, "lin (straight line) or ptp (joint space)")
      ->check(CLI::IsMember({"lin", "ptp"}));
  app.add_option("--law", o->law, "time law: quintic, trapezoidal or scurve")
      ->check(CLI::IsMember({"quintic", "trapezoidal", "scurve"}));
  app.add_flag("--wait", o->wait, "follow the goal's status until it ends");
  app.add_flag("--json", o->json, "print the final status as JSON");
  app.add_flag("--reject-on-limits", o->reject_on_limits,
               "reject instead of slowing down when the duration breaks a limit");
  app.add_option("--ready-timeout", o->ready_timeout, "s to wait for a ready planner (default 15)");
  app.add_option("--timeout", o->timeout, "s to wait for the end (default: duration + 30)");
  return [o] { return run_goal(*o); };
}

Run add_cancel_command(CLI::App& app) {
  auto o = std::make_shared<CancelOptions>();
  add_bus_options(app, o->bus);
  app.add_option("--goal", o->goal_id, "goal or program id to cancel (default: the active one)");
  app.add_flag("--json", o->json, "print JSON");
  app.add_option("--timeout", o->timeout, "s to wait for a ready planner (default 5)");
  return [o] { return run_cancel(*o); };
}

Run add_program_command(CLI::App& app) {
  auto o = std::make_shared<ProgramOptions>();
  app.require_subcommand(1);
  CLI::App* run = app.add_subcommand("run", "check a program file and run it on the planner");
  add_bus_options(*run, o->bus, /*robot_required=*/false);  // default: the program's robot
  run->add_option("file", o->file, "program (.pbtxt)")->required()->check(CLI::ExistingFile);
  run->add_flag("--wait", o->wait, "follow the program until it ends");
  run->add_flag("--json", o->json, "print the final status as JSON");
  run->add_flag("--check", o->check_only, "only check the program; send nothing");
  run->add_option("--ready-timeout", o->ready_timeout,
                  "s to wait for a ready planner (default 15)");
  run->add_option("--timeout", o->timeout, "s to wait for the end (default 600)");
  return [o] { return run_program(*o); };
}

}  // namespace armstack::cli
