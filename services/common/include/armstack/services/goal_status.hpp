#pragma once
// Publishing goal status from any stage, and naming goal states and reasons.
#include <string>
#include <string_view>
#include <vector>

#include "armstack/dds/topic.hpp"
#include "armstack/kinematics/expected.hpp"
#include "armstack/runtime/joint_mask.hpp"

namespace armstack::services {

std::string_view to_string(armstack_GoalState state);
std::string_view to_string(armstack_ReasonCode reason);
bool is_terminal(armstack_GoalState state);
// Whether `status` ends its goal: terminal, and not one controller of several
// (per-joint processes) succeeding, since the planner says when every joint has.
bool ends_goal(const armstack_GoalStatus& status, size_t joint_count);
// A new goal or program id: random, non-zero, 53 bits (exact as a JSON number).
uint64_t new_goal_id();
armstack_ReasonCode reason_for(kinematics::ErrorCode code);

class GoalStatusWriter {
 public:
  // `joint_mask`: the joints this stage answers for (0 = all).
  GoalStatusWriter(const dds::Participant& participant, const std::string& robot, std::string stage,
                   uint32_t joint_mask = 0);
  void publish(uint64_t goal_id, armstack_GoalState state, armstack_ReasonCode reason,
               const std::string& text, double progress = 0.0, int64_t trajectory_start_ns = 0);
  [[nodiscard]] dds::Writer<armstack_GoalStatus>& writer() { return writer_; }

 private:
  dds::Writer<armstack_GoalStatus> writer_;
  std::string stage_;
  uint32_t joint_mask_;
};

using runtime::covers_all;
using runtime::joint_mask;

}  // namespace armstack::services
