#pragma once
// Goals and robot programs in, planned motions out. LIN moves go to the ik
// service as Cartesian trajectories; PTP moves and controlled stops go to
// the controller as joint trajectories. A new goal takes over from the
// reference the controller follows at that instant (continuous velocity).
#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_set>

#include "armstack/planning/motion_planner.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/runtime/throttled_log.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/trajectory/sampled.hpp"

namespace armstack::services {

class Planner final : public runtime::Service {
 public:
  explicit Planner(const runtime::ServiceContext& context);
  [[nodiscard]] std::string_view name() const override { return "planner"; }
  void run(const runtime::StopSource& stop) override;

 private:
  // What the controller is (or is about to be) tracking.
  struct ActivePlan {
    uint64_t id = 0;
    trajectory::SampledTrajectory joints;
    // When tracking starts: exact when the plan set it or the controller
    // reported it; until then, provisionally, the time it was published.
    int64_t start_wall_ns = 0;
    uint32_t settled_joints = 0;  // joints whose controller reported success
    bool via_ik = false;          // a LIN move: the ik service computes its joints
    bool is_stop = false;         // a controlled stop (after a cancel or a lost stage)
  };
  struct MoveRequest {
    uint64_t id = 0;
    armstack_SampleStamp stamp{};
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    planning::Motion motion = planning::Motion::lin;
    planning::Law law = planning::Law::quintic;
    double duration = 0;
    planning::OnLimit on_limit = planning::OnLimit::stretch;
    bool is_stop = false;
  };
  struct ProgramRun {
    uint64_t id = 0;
    std::string name;
    std::vector<armstack_ProgramStep> steps;
    size_t index = 0;
    uint64_t step_goal = 0;  // id of the current step's motion or gripper command
    std::optional<std::chrono::steady_clock::time_point> deadline;  // wait step / gripper timeout
  };

  void update_health();
  void on_goal(const armstack_GoalPose& goal);
  void on_cancel(const armstack_CancelRequest& cancel);
  // Ends the active goal or program as aborted with `reason` and `why`, and
  // brings the arm to a controlled stop from the reference it follows (what
  // the controllers still running execute).
  void stop_active(armstack_ReasonCode reason, const std::string& why);
  // Plans a controlled stop from the reference the controllers follow and
  // publishes it (the active plan becomes the stop); ": <summary>", or why
  // no stop could be planned.
  std::string publish_stop(uint64_t target);
  // Supervision: a stage the active goal or program depends on (controllers
  // and drivers of every joint, the ik for a LIN move, the gripper during a
  // gripper step) that sent no health report for the stage timeout has
  // stopped answering: stop_active() naming it.
  void check_stages();
  // What stopped answering, as a sentence; empty when every stage answers
  // (or nothing is active). Called every loop iteration.
  [[nodiscard]] std::string lost_stage();
  // The instances (service, pid) the active motion or program step depends
  // on, as answering now: taken when it starts.
  void watch_stages();
  std::vector<runtime::HealthMonitor::Instance> watched_;
  void on_program(const armstack_Program& program);
  void on_status(const armstack_GoalStatus& status);
  void on_gripper(const armstack_GripperState& state);
  // Plans and publishes; publishes ACCEPTED or REJECTED. Returns the error text, empty on success.
  std::string start_motion(const MoveRequest& move);
  // Where the next motion starts: the controller's reference `lead` from now
  // when a plan is running, else the measured joints at rest.
  planning::StartState start_state(int64_t& start_time_ns);
  void publish(const MoveRequest& move, const planning::PlannedMotion& plan,
               const planning::StartState& start, int64_t start_time_ns);
  void reject(uint64_t id, armstack_ReasonCode reason, const std::string& text);
  void advance_program();
  void end_program(armstack_GoalState state, armstack_ReasonCode reason, const std::string& text);
  void check_program_timers();
  // Runs one handler; an exception rejects `id` instead of ending the service.
  template <class Fn>
  void guarded(uint64_t id, const char* what, Fn&& fn);

  // The ids of the last goals and programs: a reused id is refused (its
  // statuses would be taken for the earlier goal's).
  class RecentIds {
   public:
    static constexpr size_t kRemembered = 4096;
    bool insert(uint64_t id);  // false when `id` is among the remembered

   private:
    std::unordered_set<uint64_t> set_;
    std::deque<uint64_t> order_;
  };
  // A program longer than this is refused (a hostile or broken peer's).
  static constexpr uint32_t kMaxProgramSteps = 10000;

  std::mutex mutex_;  // the loop thread and the goal listener share the members below
  RecentIds known_ids_;
  runtime::ThrottledLog bursts_, idle_cancels_;
  const config::RobotConfig& robot_;
  std::shared_ptr<spdlog::logger> log_;
  planning::MotionPlanner planner_;
  const dds::Participant& participant_;
  dds::Reader<armstack_GoalPose> goals_;
  dds::Reader<armstack_CancelRequest> cancels_;
  dds::Reader<armstack_Program> programs_;
  dds::Reader<armstack_GoalStatus> statuses_;
  dds::Reader<armstack_GripperState> gripper_states_;
  dds::Writer<armstack_CartesianTrajectory> cartesian_;
  dds::Writer<armstack_JointTrajectory> joint_;
  dds::Writer<armstack_GripperCommand> gripper_commands_;
  GoalStatusWriter status_;
  JointStateCache joint_states_;
  runtime::HealthMonitor downstream_;
  std::string not_ready_ = "starting up";  // why goals cannot be served now; empty when ready
  std::optional<ActivePlan> active_;
  // Longest recent planning time, s: a preemption takes over at least twice
  // this far ahead, so its trajectory arrives before it is due.
  double planning_time_s_ = 0;
  // Numbers every published plan so the controller drops stale ones. Starts
  // at the wall-clock microsecond of start-up: a restarted planner counts on
  // above its predecessor.
  uint64_t plan_seq_ = static_cast<uint64_t>(dds_time() / 1000);
  std::optional<ProgramRun> program_;
  std::chrono::milliseconds stage_timeout_;
  runtime::StageWatch stage_watch_;
};

}  // namespace armstack::services
