// armstack goal: publish a goal pose; with --wait follow its status to the end.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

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

struct GoalOptions {
  BusOptions bus;
  std::vector<double> xyz;
  double duration = 0;  // 0 = planner default
  bool wait = false;
  bool json = false;
  bool reject_on_limits = false;
  double ready_timeout = 15;
  double timeout = 0;  // 0 = duration + 15 s
};

uint64_t new_goal_id() {
  std::random_device entropy;
  std::mt19937_64 rng((static_cast<uint64_t>(entropy()) << 32) ^ entropy() ^
                      static_cast<uint64_t>(getpid()));
  uint64_t id = 0;
  while (id == 0) id = rng() >> 11;  // 53 bits: exact in JSON numbers
  return id;
}

int exit_code_for(armstack_GoalState state) {
  switch (state) {
    case armstack_GOAL_SUCCEEDED: return kOk;
    case armstack_GOAL_REJECTED: return kRejected;
    default: return kAborted;
  }
}

int run_goal(const GoalOptions& o) {
  const auto robot = find_robot_config(o.bus.robot);
  const std::string name = robot_name(o.bus, robot);
  const Eigen::Vector3d target(o.xyz[0], o.xyz[1], o.xyz.size() > 2 ? o.xyz[2] : 0.0);
  auto participant = make_participant(o.bus);
  dds::Writer<armstack_GoalPose> goals(*participant, topics::name(name, topics::kGoal),
                                       dds::profile("command"));
  dds::Reader<armstack_GoalStatus> statuses(*participant, topics::name(name, topics::kGoalStatus),
                                            dds::profile("status"));
  runtime::HealthMonitor health(*participant, name);
  std::optional<services::JointStateCache> joint_states;
  std::unique_ptr<model::RobotKinematics> kinematics;
  if (robot) {
    joint_states.emplace(*participant, name, robot->joint_count());
    kinematics = model::make_kinematics(*robot);
  }
  const auto say = [&](const std::string& line) {
    if (!o.json) std::cout << line << std::endl;
  };

  // The planner reports ready only when the whole chain behind it is.
  const auto ready_deadline = Clock::now() + std::chrono::duration<double>(o.ready_timeout);
  while (!health.ready("planner") || goals.matched() == 0) {
    if (Clock::now() > ready_deadline) {
      std::string detail = "no planner seen";
      for (const auto& [key, e] : health.entries()) {
        if (e.service == "planner") detail = "planner says: " + e.detail;
      }
      std::cerr << "armstack goal: no ready planner for robot '" << name << "' on domain "
                << o.bus.domain << " within " << o.ready_timeout << " s (" << detail
                << "); start the services (scripts/demo shows how) or check --robot/--domain\n";
      return kTimeout;
    }
    std::this_thread::sleep_for(10ms);
    health.update();
  }

  armstack_GoalPose goal{};
  goal.goal_id = new_goal_id();
  goal.position = {target.x(), target.y(), target.z()};
  goal.duration_s = o.duration;
  goal.mode = o.reject_on_limits ? armstack_TRAJ_REJECT : armstack_TRAJ_STRETCH;
  const auto sent = Clock::now();
  goals.write(goal);
  say("goal " + std::to_string(goal.goal_id) + " sent to " + goals.topic_name());
  if (!o.wait) {
    // Make sure the planner has it before the process (and its writer) goes.
    dds::check(dds_wait_for_acks(goals.handle(), DDS_SECS(5)), "wait for the planner to receive the goal");
    if (o.json) std::cout << nlohmann::json{{"goal_id", goal.goal_id}, {"state", "sent"}}.dump() << "\n";
    return kOk;
  }

  const double timeout = o.timeout > 0 ? o.timeout : std::max(o.duration, 0.0) + 15.0;
  const auto deadline = sent + std::chrono::duration<double>(timeout);
  dds::WaitSet waitset(*participant);
  waitset.attach(statuses.condition(), 1);
  std::optional<armstack_GoalStatus> final_status;
  while (!final_status) {
    if (Clock::now() > deadline) {
      std::cerr << "armstack goal: no final status for goal " << goal.goal_id << " within "
                << timeout << " s\n";
      return kTimeout;
    }
    waitset.wait(100ms);
    statuses.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      if (s.goal_id != goal.goal_id || final_status) return;
      std::string line = "goal " + std::to_string(s.goal_id) + ": " +
                         std::string(services::to_string(s.state)) + " (" + s.stage + ")";
      if (s.reason != armstack_REASON_NONE) {
        line += " reason " + std::string(services::to_string(s.reason));
      }
      if (s.state == armstack_GOAL_EXECUTING && s.progress > 0) {
        line += " " + std::to_string(static_cast<int>(std::lround(s.progress * 100))) + "%";
      }
      if (s.text[0] != '\0' && !(s.state == armstack_GOAL_EXECUTING && s.progress > 0)) {
        line += std::string(": ") + s.text;
      }
      say(line);
      if (services::is_terminal(s.state)) final_status = s;
    });
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - sent).count();
  nlohmann::json result = {
      {"goal_id", goal.goal_id},
      {"state", services::to_string(final_status->state)},
      {"reason", services::to_string(final_status->reason)},
      {"stage", final_status->stage},
      {"text", final_status->text},
      {"goal", {target.x(), target.y(), target.z()}},
      {"elapsed_s", elapsed},
  };
  if (final_status->state == armstack_GOAL_SUCCEEDED && kinematics) {
    // Forward kinematics of the joint states as the drivers report them now.
    const auto state_deadline = Clock::now() + 2s;
    joint_states->update();
    while (!joint_states->fresh(50ms) && Clock::now() < state_deadline) {
      std::this_thread::sleep_for(5ms);
      joint_states->update();
    }
    const auto reached = kinematics->forward(joint_states->positions());
    if (reached) {
      const double error_mm = (*reached - target).norm() * 1e3;
      result["reached"] = {reached->x(), reached->y(), reached->z()};
      result["error_mm"] = error_mm;
      std::vector<double> q(joint_states->positions().data(),
                            joint_states->positions().data() + joint_states->positions().size());
      result["joint_positions"] = q;
      char line[200];
      std::snprintf(line, sizeof line,
                    "reached (%.5f, %.5f, %.5f) m, error %.4f mm, %.3f s after sending",
                    reached->x(), reached->y(), reached->z(), error_mm, elapsed);
      say(line);
    }
  }
  if (o.json) std::cout << result.dump() << "\n";
  return exit_code_for(final_status->state);
}

}  // namespace

Run add_goal_command(CLI::App& app) {
  auto options = std::make_shared<GoalOptions>();
  add_bus_options(app, options->bus);
  app.add_option("--xyz", options->xyz, "goal position X Y Z in m (five-bar: Z ignored)")
      ->expected(3)
      ->required();
  app.add_option("--duration", options->duration, "move duration in s (default: planner's)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--wait", options->wait, "follow the goal's status until it ends");
  app.add_flag("--json", options->json, "print the final status as JSON");
  app.add_flag("--reject-on-limits", options->reject_on_limits,
               "reject instead of slowing down when the duration breaks a limit");
  app.add_option("--ready-timeout", options->ready_timeout,
                 "s to wait for a ready planner (default 15)");
  app.add_option("--timeout", options->timeout, "s to wait for the end (default: duration + 15)");
  return [options] { return run_goal(*options); };
}

}  // namespace armstack::cli
