#pragma once
// Simulated motor drivers: a geared DC drive per joint under the latest motor
// command, publishing joint states at a fixed rate. Without fresh commands the
// brake holds the joint.
//
// Faithful to time: a real arm keeps moving while its driver is descheduled,
// so every tick integrates the time that really passed since the last one
// (CLOCK_MONOTONIC), in equal sub-steps of at most min(one period, 1 ms), each
// joint under the command it held (commands taken at a tick act from that
// tick on) or under its brake from the moment that command is older than the
// watchdog's command timeout, counted from the command's stamp against the
// sender's clock offset (runtime::StampAge: a command that waited while this
// driver was descheduled or stopped is stale). A late tick
// therefore catches up instead of leaving the simulated arm behind the
// controller's clock, and each joint state is stamped with the instant it
// describes (stamp.source_time_ns, on the wall clock, dds_time()). A tick
// integrates for at most a tenth of a period of CPU and the rest waits for the
// next one (after a stall the lag shrinks tick by tick); on a host too slow to
// simulate in real time the lag stops shrinking, and beyond kMaxLag the time
// is dropped (logged).
//
// One command source per joint, and only a controller: commands from a
// writer that does not say it is one (its USER_DATA, "controller") are
// refused, and so are those from a second controller while the joint's
// controller is active, counted and logged, never mixed in; a controller
// takes over once the previous one has been silent for the command timeout
// (a restarted controller). Commands are taken as they arrive (a listener):
// taken once a tick, a flood's samples would displace the controller's from
// the reader's history before the tick, brake the arm, and hand the joint
// to the flood's writer once the controller seemed silent.
//
// The arm's rigid-body load (robot config `load { … }`):
// - a driver serving every joint integrates the coupled arm exactly
//   (plant::ArmPlant: M(q) couples the joints);
// - a driver serving some joints (one process per joint) loads each of them
//   with plant::JointLoadModel from the other joints' latest states on DDS:
//   their positions carried from their states' instants to each sub-step at
//   their published velocities, and their accelerations from velocity
//   differences over their states' instants; its own acceleration is solved
//   implicitly. The approximation's error is the others' lag of about a
//   period (see libs/plant/arm_plant.hpp; ~1e-4 rad over a 2 s move in its
//   tests).
#include <chrono>
#include <memory>
#include <optional>
#include <vector>

#include "armstack/dds/topic.hpp"
#include "armstack/plant/arm_plant.hpp"
#include "armstack/runtime/pi_mutex.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/runtime/stamp_age.hpp"
#include "armstack/runtime/throttled_log.hpp"
#include "armstack/services/joint_state_cache.hpp"

namespace armstack::services {

class MotorDriver final : public runtime::Service {
 public:
  explicit MotorDriver(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "motor_driver"; }
  void run(const runtime::StopSource& stop) override;

 private:
  using Clock = std::chrono::steady_clock;

  // A joint's latest command as the loop uses it: taken from the intake at a
  // tick, it acts from that tick on.
  struct Command {
    double torque = 0;
    Clock::time_point received{};  // {} = brake commanded
  };

  struct Joint {
    uint32_t index;
    plant::Drive drive;  // used when the joints are not all here (else plant_)
    std::optional<plant::JointLoadModel> load;
    Command command;
    bool braked = true;
  };

  // One joint's side of the intake, written by the listener under
  // intake_mutex_.
  struct JointIntake {
    // The controller commanding this joint (its writer) and when it last
    // did: commands from another writer are refused while it is active.
    dds_instance_handle_t source = 0;
    Clock::time_point source_heard{};
    runtime::StampAge command_age;
    std::optional<Command> latest;  // arrived since the last tick
  };

  // The listener's callback: takes every command that arrived.
  void receive_commands();
  // At a tick: the commands received since the last one.
  void apply_commands();
  // Integrates from sim_time_ to `now` (see the top of this file); `now` and
  // `now_ns` are the same instant on the steady and wall clocks.
  void advance_to(Clock::time_point now, int64_t now_ns);
  // Brakes each joint whose command is older than the timeout at time `t`
  // (logging changes); true when every joint is braked.
  bool update_brakes(Clock::time_point t);
  void estimate_others();  // the other joints' states, for a per-joint load
  void step_coupled(double dt);
  void step_separately(double dt, int64_t at_ns);  // at_ns: the sub-step's middle
  void publish_states(int64_t time_ns);

  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  dds::Reader<armstack_MotorCommand> commands_;
  dds::Writer<armstack_JointState> states_;
  std::vector<Joint> joints_;
  runtime::PiMutex intake_mutex_;    // the 1 kHz loop and the command listener
  std::vector<JointIntake> intake_;  // one per entry of joints_
  dds::MatchedWriters command_writers_{commands_.handle()};  // under intake_mutex_
  std::vector<int> slot_of_joint_;  // robot joint index -> entry in joints_, -1 when not ours
  std::vector<std::string> partition_of_joint_;  // "joint<j>" for every joint of the robot
  runtime::RealtimeMode realtime_;
  Clock::duration command_timeout_;
  Clock::duration max_substep_{};  // one period of the loop, at most 1 ms
  Clock::time_point sim_time_{};   // the instant the simulated arm is at
  // How far the simulated arm may lag the clock when a host is too slow to
  // integrate it in real time (a tick integrates for a tenth of a period):
  // a lag beyond it that does not shrink is dropped, counted and logged.
  static constexpr Clock::duration kMaxLag = std::chrono::milliseconds(20);
  Clock::duration previous_lag_{};
  Clock::duration dropped_{};
  Clock::time_point last_drop_warning_{};
  std::optional<plant::ArmPlant> plant_;   // every joint here
  std::optional<JointStateCache> others_;  // some joints here, with a load
  // The others' previous velocities and state times, for their accelerations.
  Eigen::VectorXd previous_velocities_;
  std::vector<int64_t> previous_state_ns_;
  // Workspace, one entry per robot joint, sized once (no allocation per tick).
  Eigen::VectorXd command_, q_, qd_, held_, qdd_others_, others_q_;
  bool load_error_logged_ = false;
  // Refused commands, each kind logged at most once a second (under
  // intake_mutex_).
  runtime::ThrottledLog unknown_joint_, non_finite_, not_a_controller_, outside_partition_,
      second_source_;
};

}  // namespace armstack::services
