#include "armstack/services/motor_driver.hpp"

#include <algorithm>
#include <cmath>

#include "armstack/dds/listener.hpp"
#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/arm_load.hpp"

namespace armstack::services {

namespace {
// Keep-last 64 per joint, not the profile's 1: the listener takes each
// sample as it arrives, but samples that arrive while it runs (several
// writers, several threads) wait in the history, and a flood's must not
// displace the controller's there.
// In the partitions of the driver's joints: a controller's commands travel
// in its joints' partitions (runtime::topics::joint_partition).
dds::QosProfile command_reader_profile(const std::vector<std::string>& partitions) {
  dds::QosProfile p = dds::profile("control");
  p.history_depth = 64;
  p.partitions = partitions;
  return p;
}
}  // namespace

namespace topics = runtime::topics;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

MotorDriver::MotorDriver(const runtime::ServiceContext& context)
    : robot_(context.robot),
      log_(context.log),
      commands_(context.participant, topics::name(robot_.name(), topics::kMotorCommand),
                command_reader_profile(
                    topics::joint_partitions(context.joints, context.robot.joint_count()))),
      states_(context.participant, topics::name(robot_.name(), topics::kJointState),
              dds::profile("state")),
      slot_of_joint_(robot_.joint_count(), -1),
      partition_of_joint_(topics::joint_partitions({}, robot_.joint_count())),
      realtime_(context.realtime),
      command_timeout_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(robot_.proto.watchdogs().command_timeout_s()))) {
  const plant::LoadModel load = load_model(robot_, 1.0);
  const bool has_load = !std::holds_alternative<plant::NoLoad>(load);
  const bool all_joints = context.joints.size() == robot_.joint_count();
  const auto n = static_cast<Eigen::Index>(robot_.joint_count());
  command_ = q_ = qd_ = held_ = qdd_others_ = previous_velocities_ = others_q_ =
      Eigen::VectorXd::Zero(n);
  previous_state_ns_.assign(robot_.joint_count(), 0);
  std::vector<plant::DriveParams> drives;
  for (uint32_t j = 0; j < robot_.joint_count(); ++j) {
    drives.push_back(config::drive_params(robot_.proto.joints(static_cast<int>(j))));
  }
  for (uint32_t j : context.joints) {
    const auto& joint = robot_.proto.joints(static_cast<int>(j));
    Joint entry{j, plant::Drive(drives[j]), std::nullopt, {}, true};
    entry.drive.reset(joint.initial_position_rad());
    if (has_load && !all_joints) entry.load.emplace(load, static_cast<int>(j));
    slot_of_joint_[j] = static_cast<int>(joints_.size());
    joints_.push_back(std::move(entry));
    intake_.emplace_back();
    log_->info(
        "joint {} ({}): J_eq {} kg m^2, B_eq {} N m s/rad, gear ratio {}, torque limit {} "
        "N m, starts at {} rad",
        j, joint.name(), joint.drive().j_eq(), joint.drive().b_eq(), joint.drive().gear_ratio(),
        joint.drive().torque_limit_nm(), joint.initial_position_rad());
  }
  if (all_joints) {
    plant_.emplace(drives, load, plant::ArmPlantOptions{robot_.proto.driver_substeps()});
    if (plant_->reset(config::initial_positions(robot_)) != plant::PlantStatus::ok) {
      throw std::runtime_error("the arm cannot start at its initial positions: " +
                               plant_->last_error());
    }
  } else if (has_load) {
    others_.emplace(context.participant, robot_.name(), robot_.joint_count());
  }
  log_->info("motor driver sim for {} at {} Hz: {}", robot_.name(), robot_.proto.driver_rate_hz(),
             !has_load    ? "independent drives, no arm load"
             : all_joints ? "coupled arm dynamics, " +
                                std::to_string(robot_.proto.driver_substeps()) + " sub-steps"
                          : "arm load from the other joints' published states");
}

void MotorDriver::receive_commands() {
  const std::lock_guard lock(intake_mutex_);
  commands_.take_each([&](const armstack_MotorCommand& c, const dds_sample_info_t& info) {
    // The clocks are read once the command is here: one read before the
    // take could precede a command sent during a stall in between.
    const auto now = Clock::now();
    const int64_t now_ns = dds_time();
    if (c.joint >= robot_.joint_count()) {
      unknown_joint_.warn(*log_, [&] {
        return fmt::format("a command for joint {} refused: the robot has {} joints", c.joint,
                           robot_.joint_count());
      });
      return;
    }
    if (slot_of_joint_[c.joint] < 0) return;  // another driver's joint
    if (!c.brake && !std::isfinite(c.torque_nm)) {
      non_finite_.warn(*log_, [&] {
        return fmt::format("joint {}: a non-finite torque command refused", c.joint);
      });
      return;
    }
    const auto& writer = command_writers_.of(info.publication_handle);
    if (writer.user_data != "controller") {
      not_a_controller_.warn(*log_, [&] {
        return fmt::format(
            "joint {}: commands from a writer that is not a controller refused (its USER_DATA "
            "must say \"controller\")",
            c.joint);
      });
      return;
    }
    // The partition is what DDS-Security grants a controller: a command for
    // joint j counts only from a writer in joint j's partition.
    const std::string& wanted = partition_of_joint_[c.joint];
    if (std::find(writer.partitions.begin(), writer.partitions.end(), wanted) ==
        writer.partitions.end()) {
      outside_partition_.warn(*log_, [&] {
        return fmt::format(
            "joint {}: commands from a writer outside partition {} refused (a controller writes "
            "each joint's commands in that joint's partition)",
            c.joint, wanted);
      });
      return;
    }
    JointIntake& joint = intake_[static_cast<size_t>(slot_of_joint_[c.joint])];
    if (joint.source != info.publication_handle) {
      const bool active = joint.source != 0 && now - joint.source_heard < command_timeout_;
      if (active) {
        second_source_.warn(*log_, [&] {
          return fmt::format(
              "joint {}: commands from a second writer refused (the joint's "
              "controller is active; is another controller running?)",
              c.joint);
        });
        return;
      }
      if (joint.source != 0) log_->info("joint {}: a new controller commands it", c.joint);
      joint.source = info.publication_handle;
    }
    joint.source_heard = now;
    // The watchdog counts from when the command was sent (its stamp, against
    // the sender's clock offset: runtime::StampAge): one that waited while
    // this driver was descheduled or stopped is as old as it is.
    const auto age = std::chrono::duration_cast<Clock::duration>(
        joint.command_age.age(c.stamp.source_time_ns, now_ns));
    joint.latest = Command{c.brake ? 0.0 : c.torque_nm, c.brake ? Clock::time_point{} : now - age};
  });
}

void MotorDriver::apply_commands() {
  const std::lock_guard lock(intake_mutex_);
  for (size_t i = 0; i < joints_.size(); ++i) {
    if (!intake_[i].latest) continue;
    joints_[i].command = *intake_[i].latest;
    intake_[i].latest.reset();
  }
}

bool MotorDriver::update_brakes(Clock::time_point t) {
  bool all_braked = true;
  for (Joint& joint : joints_) {
    // The watchdog: commands older than this engage the brake.
    const bool braked = t - joint.command.received > command_timeout_;
    if (braked != joint.braked) {
      log_->info("joint {}: brake {}", joint.index,
                 braked ? "engaged (no fresh commands)" : "released");
      joint.braked = braked;
    }
    all_braked = all_braked && braked;
  }
  return all_braked;
}

void MotorDriver::advance_to(Clock::time_point now, int64_t now_ns) {
  if (others_) estimate_others();
  // A tick integrates for at most a tenth of a period of CPU (at least one
  // sub-step): what is left waits for the next tick (the states then describe
  // a slightly older instant, and say so). A catch-up after a stall thus
  // spreads over a few ticks, and several drivers sharing a starved host (a
  // per-joint deployment) never take the CPU from everything else at their
  // SCHED_FIFO priority.
  const auto budget_end = Clock::now() + max_substep_ / 10;
  bool stepped = false;
  while (sim_time_ < now) {
    if (update_brakes(sim_time_)) {
      // Braked joints do not move, and no command can arrive before the
      // next tick: nothing to integrate up to now.
      if (plant_) {
        qd_.setZero();
        (void)plant_->reset(plant_->joint_positions(), qd_);
      } else {
        for (Joint& joint : joints_) joint.drive.reset(joint.drive.state().joint_position, 0.0);
      }
      sim_time_ = now;
      break;
    }
    if (stepped && Clock::now() >= budget_end) break;
    stepped = true;
    // Equal sub-steps of at most max_substep_ up to `now`, re-judging the
    // brakes at the start of each.
    const Clock::duration left = now - sim_time_;
    const auto substeps = (left + max_substep_ - Clock::duration(1)) / max_substep_;
    const Clock::duration h = left / substeps;
    const Clock::time_point end = sim_time_ + h;
    const double dt = std::chrono::duration<double>(h).count();
    if (plant_) {
      step_coupled(dt);
    } else {
      // The sub-step's middle on the wall clock, where the others' states
      // are carried to.
      step_separately(dt, now_ns - std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       now - (sim_time_ + h / 2))
                                       .count());
    }
    sim_time_ = substeps == 1 ? now : end;
  }
  // After a stall the lag shrinks tick by tick. One that stays beyond
  // kMaxLag without shrinking means this host cannot integrate the arm in
  // real time: let the simulated arm lose the time (as stepping one period
  // per tick did) rather than lag further, and say so.
  const Clock::duration lag = now - sim_time_;
  const bool falling_behind = lag > kMaxLag && previous_lag_ > kMaxLag && lag >= previous_lag_;
  previous_lag_ = lag;
  if (falling_behind) {
    dropped_ += lag - kMaxLag;
    sim_time_ = now - kMaxLag;
    previous_lag_ = kMaxLag;
    if (now - last_drop_warning_ > 1s) {
      log_->warn(
          "the simulation runs slower than real time here: {:.1f} ms of simulated time "
          "dropped so far (the arm pauses meanwhile)",
          std::chrono::duration<double, std::milli>(dropped_).count());
      last_drop_warning_ = now;
    }
  }
}

void MotorDriver::step_coupled(double dt) {
  for (const Joint& joint : joints_)
    command_[joint.index] = joint.braked ? 0.0 : joint.command.torque;
  held_ = plant_->joint_positions();
  if (!plant::advanced(plant_->step(command_, plant::CommandMode::torque, dt))) {
    if (!load_error_logged_) {
      log_->error("the arm cannot move on ({}): holding it", plant_->last_error());
      load_error_logged_ = true;
    }
    return;
  }
  load_error_logged_ = false;
  bool any_braked = false;
  for (const Joint& joint : joints_) any_braked = any_braked || joint.braked;
  if (!any_braked) return;
  // A brake locks its joint where it is: the others move on.
  q_ = plant_->joint_positions();
  qd_ = plant_->joint_velocities();
  for (const Joint& joint : joints_) {
    if (!joint.braked) continue;
    q_[joint.index] = held_[joint.index];  // exactly: no creep under gravity
    qd_[joint.index] = 0.0;
  }
  (void)plant_->reset(q_, qd_);
}

void MotorDriver::estimate_others() {
  others_->update();
  others_q_ = others_->positions();
  qd_ = others_->velocities();
  // Each other joint's acceleration from its last two states, on their own
  // times; held until a newer state comes.
  for (uint32_t j = 0; j < robot_.joint_count(); ++j) {
    const int64_t t = others_->state_time_ns(j);
    if (t == previous_state_ns_[j]) continue;
    const double dt = static_cast<double>(t - previous_state_ns_[j]) * 1e-9;
    const auto i = static_cast<Eigen::Index>(j);
    qdd_others_[i] =
        previous_state_ns_[j] != 0 && dt > 0 ? (qd_[i] - previous_velocities_[i]) / dt : 0.0;
    previous_velocities_[i] = qd_[i];
    previous_state_ns_[j] = t;
  }
}

void MotorDriver::step_separately(double dt, int64_t at_ns) {
  if (others_) {
    // The others where they are at `at_ns`: carried from their states'
    // instants at their velocities (a catch-up integrates the past), by at
    // most the command timeout.
    const double limit_s = std::chrono::duration<double>(command_timeout_).count();
    for (uint32_t j = 0; j < robot_.joint_count(); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      const int64_t stamp = others_->state_time_ns(j);
      const double shift =
          stamp == 0 ? 0.0
                     : std::clamp(static_cast<double>(at_ns - stamp) * 1e-9, -limit_s, limit_s);
      q_[i] = others_q_[i] + qd_[i] * shift;
    }
  }
  for (Joint& joint : joints_) {
    if (joint.braked) {
      joint.drive.reset(joint.drive.state().joint_position, 0.0);
      continue;
    }
    double load = 0.0;
    if (joint.load) {
      const auto torque = joint.load->load_torque(q_, qd_, qdd_others_, joint.drive,
                                                  joint.command.torque, plant::CommandMode::torque);
      if (torque) {
        load = *torque;
      } else if (!load_error_logged_) {
        log_->warn("joint {}: no arm load ({}); stepping without it", joint.index,
                   torque.error().message);
        load_error_logged_ = true;
      }
    }
    (void)joint.drive.step(joint.command.torque, plant::CommandMode::torque, load, dt);
  }
}

void MotorDriver::publish_states(int64_t time_ns) {
  for (Joint& joint : joints_) {
    const auto j = static_cast<int>(joint.index);
    const plant::DriveMeasurement measured = plant_ ? plant_->measure(j) : joint.drive.measure();
    const plant::DriveState& state = plant_ ? plant_->drive(j).state() : joint.drive.state();
    armstack_JointState out{};
    out.joint = joint.index;
    out.position_rad = measured.joint_position;
    out.velocity = measured.joint_velocity;
    out.motor_torque_nm = joint.braked ? 0.0 : state.motor_torque;
    out.current_a = state.current;
    out.braked = joint.braked;
    states_.write(out, time_ns);  // stamped with the instant it describes
  }
}

void MotorDriver::run(const runtime::StopSource& stop) {
  runtime::FixedRateLoop loop(robot_.proto.driver_rate_hz(), std::string(name()));
  max_substep_ = std::min<Clock::duration>(std::chrono::nanoseconds(loop.period_ns()), 1ms);
  if (loop.stall_injector()) {
    log_->warn("test stall injection in this loop: {}", loop.stall_injector()->describe());
  }
  runtime::prepare_loop_thread(realtime_, *log_);
  health_.set(runtime::ServiceState::ready);
  uint64_t ticks = 0;
  sim_time_ = Clock::now();
  std::optional<dds::DataAvailableListener> intake;
  intake.emplace(
      commands_.handle(), [this] { receive_commands(); },
      [this](const std::string& e) { log_->error("command intake: {}", e); });
  while (!stop.stop_requested()) {
    loop.wait_next();
    const auto now = Clock::now();
    const int64_t now_ns = dds_time();
    advance_to(now, now_ns);  // under the commands held since the last tick
    // Stamped with the instant they describe (sim_time_ on the wall clock).
    publish_states(now_ns -
                   std::chrono::duration_cast<std::chrono::nanoseconds>(now - sim_time_).count());
    apply_commands();  // these act from now on
    update_brakes(now);
    if (++ticks % 100 == 0) health_.set_loop(loop.statistics());
  }
  intake.reset();  // no callback runs from here on
  log_->info("loop statistics: {}", runtime::format(loop.statistics(), loop.period_s() * 1e6));
  if (dropped_ > Clock::duration::zero()) {
    log_->warn("simulated time dropped because the host was too slow: {:.1f} ms",
               std::chrono::duration<double, std::milli>(dropped_).count());
  }
  const uint64_t refused = unknown_joint_.total() + non_finite_.total() +
                           not_a_controller_.total() + outside_partition_.total() +
                           second_source_.total();
  if (refused > 0) {
    log_->warn(
        "commands refused: {} for unknown joints, {} non-finite, {} from writers that are not "
        "controllers, {} outside their joint's partition, {} from a second controller",
        unknown_joint_.total(), non_finite_.total(), not_a_controller_.total(),
        outside_partition_.total(), second_source_.total());
  }
}

}  // namespace armstack::services
