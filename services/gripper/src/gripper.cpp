#include "armstack/services/gripper.hpp"

#include <algorithm>

#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::services {

namespace topics = runtime::topics;

namespace {
const config::Gripper& gripper_of(const config::RobotConfig& robot) {
  if (!robot.proto.has_gripper()) {
    throw config::ConfigError(robot.path.string() + ": robot '" + robot.name() +
                              "' has no gripper { } block; add one to simulate a gripper");
  }
  return robot.proto.gripper();
}
}  // namespace

Gripper::Gripper(const runtime::ServiceContext& context)
    : log_(context.log),
      max_width_(gripper_of(context.robot).max_width_m()),
      speed_(gripper_of(context.robot).speed_m_s()),
      commands_(context.participant, topics::name(context.robot.name(), topics::kGripperCommand),
                dds::profile("command")),
      states_(context.participant, topics::name(context.robot.name(), topics::kGripperState),
              dds::profile("state")) {
  log_->info("gripper sim for {}: opens to {} m at {} m/s", context.robot.name(), max_width_,
             speed_);
}

void Gripper::run(const runtime::StopSource& stop) {
  runtime::FixedRateLoop loop(100.0, std::string(name()));
  const double dt = loop.period_s();
  double width = max_width_;  // starts open
  double target = max_width_;
  uint64_t goal_id = 0;
  health_.set(runtime::ServiceState::ready);
  while (!stop.stop_requested()) {
    loop.wait_next();
    commands_.take_each([&](const armstack_GripperCommand& c, const dds_sample_info_t&) {
      target = c.close ? 0.0 : max_width_;
      goal_id = c.goal_id;
      log_->info("command {}: {}", c.goal_id, c.close ? "close" : "open");
    });
    const double step = speed_ * dt;
    width = width < target ? std::min(target, width + step) : std::max(target, width - step);
    armstack_GripperState state{};
    state.goal_id = goal_id;
    state.width_m = width;
    state.closed = width <= 0.0;
    state.opened = width >= max_width_;
    states_.write(state);
  }
}

}  // namespace armstack::services
