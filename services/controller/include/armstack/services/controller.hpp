#pragma once
// Tracks the joint trajectory at a fixed rate: one PID + feed-forward loop
// per joint (independent joint control), motor commands out, goal status
// (executing / succeeded / aborted / preempted) from here.
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include "armstack/control/joint_controller.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/pi_mutex.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/runtime/throttled_log.hpp"
#include "armstack/services/arm_load.hpp"
#include "armstack/services/control_log.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/trajectory/sampled.hpp"

namespace armstack::services {

class Controller final : public runtime::Service {
 public:
  explicit Controller(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "controller"; }
  void run(const runtime::StopSource& stop) override;

 private:
  struct ActiveGoal {
    uint64_t id = 0;
    trajectory::SampledTrajectory trajectory;
    std::chrono::steady_clock::time_point start;  // when tracking starts (may be in the future)
    int64_t start_wall_ns = 0;                    // the same on the wall clock (dds_time)
    std::optional<std::chrono::steady_clock::time_point> settled_since;
    double last_progress_report = 0;   // EXECUTING at 0 % is sent on receipt
    dds_instance_handle_t source = 0;  // the writer that sent the trajectory
  };

  void update_health();
  // Trajectory intake, on the listener's thread: a trajectory due now gets its
  // first command at once instead of at the next tick (up to a period later).
  void on_trajectories();
  void take_trajectories(std::chrono::steady_clock::time_point now);
  // Makes a pending trajectory whose start time has come the active goal.
  bool start_pending(std::chrono::steady_clock::time_point now);
  void announce_start();  // EXECUTING status of the goal just started
  // One control step at `now`; commands carry its wall time `tick_ns`. The
  // PID integrates over the time since the previous step (at most
  // frozen_limit_) and compares each joint's state with the reference at the
  // instant that state describes; the feed-forward is the reference a period
  // after `now`, when the command acts on average.
  void step(std::chrono::steady_clock::time_point now, int64_t tick_ns);
  void check_goal(std::chrono::steady_clock::time_point now);
  void finish(armstack_GoalState state, armstack_ReasonCode reason, const std::string& text);
  // Watchdogs. No joint states: brake every joint this controller drives
  // (commands with brake set), abort the goal; released, bumplessly, when
  // states return. The planner, or the ik of a LIN goal, silent on the
  // health topic for the stage timeout mid-goal: hold the reference where
  // it is and abort the goal.
  void brake(int64_t tick_ns);
  // Aborts the goal and any pending one with `why`; the next tick with fresh
  // states holds the arm where it is (bumpless), as at start.
  void lose_control(armstack_ReasonCode reason, const std::string& why);
  // Control was lost if this controller did not step for longer than
  // frozen_limit_, or a driver braked one of its joints during the goal:
  // then lose_control() and true.
  bool check_lost(std::chrono::steady_clock::time_point now);
  void check_trajectory_source(std::chrono::steady_clock::time_point now);

  // The loop thread and the trajectory listener share everything below.
  // Priority inheritance: the listener holding it runs at the loop's
  // SCHED_FIFO priority while the loop waits.
  runtime::PiMutex mutex_;
  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<uint32_t> joints_;
  dds::Reader<armstack_JointTrajectory> trajectories_;
  dds::Writer<armstack_MotorCommand> commands_;
  GoalStatusWriter status_;
  JointStateCache joint_states_;
  std::vector<control::JointController> loops_;  // one per entry of joints_
  bool holding_started_ = false;
  Eigen::VectorXd hold_;  // joint positions held without a goal
  std::optional<ActiveGoal> goal_;
  std::optional<ActiveGoal> pending_;  // received, waiting for its start time
  // The other stages' health: a goal whose planner or ik stops answering
  // is held (check_trajectory_source).
  runtime::HealthMonitor stages_;
  runtime::StageWatch stage_watch_;
  std::vector<runtime::HealthMonitor::Instance> goal_sources_;  // planner (and ik) of goal_
  // The stage ("planner", "ik") of each trajectory writer, from its USER_DATA.
  dds::MatchedWriters source_stages_{trajectories_.handle()};
  runtime::ThrottledLog foreign_trajectories_;
  uint64_t newest_plan_ = 0;                 // plans with a lower plan_seq arrived late: dropped
  trajectory::JointSample reference_;        // at the command's instant
  trajectory::JointSample state_reference_;  // at a joint state's instant
  double period_s_ = 0;
  runtime::RealtimeMode realtime_;
  std::chrono::nanoseconds state_timeout_;
  // Longest gap between steps that the loop rides out: past it the drivers
  // have braked (command timeout) or the states are stale, so the goal ends.
  std::chrono::nanoseconds frozen_limit_;
  bool braking_ = false;
  std::optional<ArmLoad> load_model_;  // gravity and inertia feed-forward
  Eigen::VectorXd load_torques_;
  std::unique_ptr<ControlLog> control_log_;
  std::vector<ControlLogJoint> log_row_;
  std::chrono::steady_clock::time_point started_;
  // Per entry of joints_: the last state's stamp and its instant on the
  // steady clock, as given to loops_.
  struct Measured {
    int64_t stamp_ns = 0;
    double time_s = 0;
  };
  std::vector<Measured> measured_;
  // A new trajectory must begin within this of the reference it takes over.
  static constexpr double kStartTolerance_rad = 0.02;
  std::optional<std::chrono::steady_clock::time_point> last_step_;
};

}  // namespace armstack::services
