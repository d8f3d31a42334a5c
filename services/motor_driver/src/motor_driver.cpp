#include "armstack/services/motor_driver.hpp"

#include <cmath>

#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

MotorDriver::MotorDriver(const runtime::ServiceContext& context)
    : robot_(context.robot),
      log_(context.log),
      commands_(context.participant, topics::name(robot_.name(), topics::kMotorCommand),
                dds::profile("control")),
      states_(context.participant, topics::name(robot_.name(), topics::kJointState),
              dds::profile("state")),
      slot_of_joint_(robot_.joint_count(), -1),
      realtime_(context.realtime),
      command_timeout_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(robot_.proto.watchdogs().command_timeout_s()))) {
  for (uint32_t j : context.joints) {
    const auto& joint = robot_.proto.joints(static_cast<int>(j));
    Joint entry{j, plant::Drive(config::drive_params(joint))};
    entry.drive.reset(joint.initial_position_rad());
    slot_of_joint_[j] = static_cast<int>(joints_.size());
    joints_.push_back(entry);
    log_->info(
        "joint {} ({}): J_eq {} kg m^2, B_eq {} N m s/rad, gear ratio {}, torque limit {} "
        "N m, starts at {} rad",
        j, joint.name(), joint.drive().j_eq(), joint.drive().b_eq(), joint.drive().gear_ratio(),
        joint.drive().torque_limit_nm(), joint.initial_position_rad());
  }
  log_->info("motor driver sim for {} at {} Hz", robot_.name(), robot_.proto.driver_rate_hz());
}

void MotorDriver::take_commands(Clock::time_point now) {
  commands_.take_each([&](const armstack_MotorCommand& c, const dds_sample_info_t&) {
    if (c.joint >= slot_of_joint_.size() || slot_of_joint_[c.joint] < 0) return;
    if (!std::isfinite(c.torque_nm)) {
      log_->warn("joint {}: non-finite torque command ignored", c.joint);
      return;
    }
    Joint& joint = joints_[static_cast<size_t>(slot_of_joint_[c.joint])];
    joint.torque_command = c.brake ? 0.0 : c.torque_nm;
    joint.command_received = c.brake ? Clock::time_point{} : now;
  });
}

void MotorDriver::run(const runtime::StopSource& stop) {
  runtime::FixedRateLoop loop(robot_.proto.driver_rate_hz());
  const double dt = loop.period_s();
  runtime::prepare_loop_thread(realtime_, *log_);
  health_.set(runtime::ServiceState::ready);
  uint64_t ticks = 0;
  while (!stop.stop_requested()) {
    loop.wait_next();
    const auto now = Clock::now();
    take_commands(now);
    for (Joint& joint : joints_) {
      // The watchdog: commands older than this engage the brake.
      const bool braked = now - joint.command_received > command_timeout_;
      if (braked != joint.braked) {
        log_->info("joint {}: brake {}", joint.index,
                   braked ? "engaged (no fresh commands)" : "released");
        joint.braked = braked;
      }
      if (braked) {
        // The brake locks the joint where it is.
        joint.drive.reset(joint.drive.state().joint_position, 0.0);
      } else {
        (void)joint.drive.step(joint.torque_command, plant::CommandMode::torque, 0.0, dt);
      }
      const plant::DriveMeasurement measured = joint.drive.measure();
      armstack_JointState state{};
      state.joint = joint.index;
      state.position_rad = measured.joint_position;
      state.velocity = measured.joint_velocity;
      state.motor_torque_nm = braked ? 0.0 : joint.drive.state().motor_torque;
      state.current_a = joint.drive.state().current;
      state.braked = braked;
      states_.write(state);
    }
    if (++ticks % 100 == 0) health_.set_loop(loop.statistics());
  }
  log_->info("loop statistics: {}", runtime::format(loop.statistics(), dt * 1e6));
}

}  // namespace armstack::services
