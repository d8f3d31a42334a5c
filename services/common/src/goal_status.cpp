#include "armstack/services/goal_status.hpp"

#include <unistd.h>

#include <cstring>
#include <random>

#include "armstack/runtime/topics.hpp"

namespace armstack::services {

bool ends_goal(const armstack_GoalStatus& status, size_t joint_count) {
  const bool partial = status.state == armstack_GOAL_SUCCEEDED &&
                       std::string_view(status.stage) != "planner" &&
                       !covers_all(status.joint_mask, joint_count);
  return is_terminal(status.state) && !partial;
}

uint64_t new_goal_id() {
  std::random_device entropy;
  std::mt19937_64 rng((static_cast<uint64_t>(entropy()) << 32) ^ entropy() ^
                      static_cast<uint64_t>(getpid()));
  uint64_t id = 0;
  while (id == 0) id = rng() >> 11;
  return id;
}

std::string_view to_string(armstack_GoalState state) {
  switch (state) {
    case armstack_GOAL_ACCEPTED:
      return "accepted";
    case armstack_GOAL_REJECTED:
      return "rejected";
    case armstack_GOAL_EXECUTING:
      return "executing";
    case armstack_GOAL_SUCCEEDED:
      return "succeeded";
    case armstack_GOAL_ABORTED:
      return "aborted";
    case armstack_GOAL_PREEMPTED:
      return "preempted";
  }
  return "unknown";
}

std::string_view to_string(armstack_ReasonCode reason) {
  switch (reason) {
    case armstack_REASON_NONE:
      return "none";
    case armstack_REASON_UNREACHABLE:
      return "unreachable";
    case armstack_REASON_SINGULAR:
      return "singular";
    case armstack_REASON_OUT_OF_LIMITS:
      return "out_of_limits";
    case armstack_REASON_INVALID_GOAL:
      return "invalid_goal";
    case armstack_REASON_NOT_READY:
      return "not_ready";
    case armstack_REASON_TIMEOUT:
      return "timeout";
    case armstack_REASON_PREEMPTED:
      return "preempted";
    case armstack_REASON_CANCELED:
      return "canceled";
    case armstack_REASON_BAD_PROGRAM:
      return "bad_program";
    case armstack_REASON_INTERNAL:
      return "internal";
    case armstack_REASON_STAGE_LOST:
      return "stage_lost";
  }
  return "unknown";
}

bool is_terminal(armstack_GoalState state) {
  return state == armstack_GOAL_REJECTED || state == armstack_GOAL_SUCCEEDED ||
         state == armstack_GOAL_ABORTED || state == armstack_GOAL_PREEMPTED;
}

armstack_ReasonCode reason_for(kinematics::ErrorCode code) {
  switch (code) {
    case kinematics::ErrorCode::unreachable:
      return armstack_REASON_UNREACHABLE;
    case kinematics::ErrorCode::singular:
      return armstack_REASON_SINGULAR;
    case kinematics::ErrorCode::out_of_limits:
      return armstack_REASON_OUT_OF_LIMITS;
    case kinematics::ErrorCode::invalid_input:
      return armstack_REASON_INVALID_GOAL;
  }
  return armstack_REASON_INTERNAL;
}

GoalStatusWriter::GoalStatusWriter(const dds::Participant& participant, const std::string& robot,
                                   std::string stage, uint32_t joint_mask)
    : writer_(participant, runtime::topics::name(robot, runtime::topics::kGoalStatus),
              dds::profile("status")),
      stage_(std::move(stage)),
      joint_mask_(joint_mask) {}

void GoalStatusWriter::publish(uint64_t goal_id, armstack_GoalState state,
                               armstack_ReasonCode reason, const std::string& text, double progress,
                               int64_t trajectory_start_ns) {
  armstack_GoalStatus sample{};
  sample.goal_id = goal_id;
  sample.state = state;
  sample.reason = reason;
  std::strncpy(sample.text, text.c_str(), sizeof sample.text - 1);
  std::strncpy(sample.stage, stage_.c_str(), sizeof sample.stage - 1);
  sample.progress = progress;
  sample.trajectory_start_ns = trajectory_start_ns;
  sample.joint_mask = joint_mask_;
  writer_.write(sample);
}

}  // namespace armstack::services
