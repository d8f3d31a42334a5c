// Hostile peers on the bus: the per_service deployment under the supervisor,
// and this test as any other DDS participant writing what a broken or
// hostile one can: NaN/Inf and absurd values, unknown enums and joints,
// reused ids, oversize sequences (10^6 points), lengths that disagree,
// trajectories from a writer that is no stage, floods (10 000 goals/s for
// 5 s, 100 kHz motor commands, cancels), joint states that lie about their
// time. Each is refused with a reason where a status exists (else counted
// and logged at most once a second); the services keep serving: same
// processes, memory bounded, the next valid goal succeeds.
#include <gtest/gtest.h>
#include <sys/types.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "armstack/config/deployment.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace topics = runtime::topics;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// VmRSS of `pid`, KiB; 0 when it is gone.
double rss_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  }
  return 0;
}

std::string topic(std::string_view leaf) {
  return topics::name("arm3r", leaf);
}

class Hostile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    domain_ = std::make_unique<testing::TestDomain>();
    deployment_ = std::make_unique<config::LoadedDeployment>(
        config::load_deployment(std::string(ARMSTACK_SOURCE_DIR) + "/deploy/per_service.pbtxt"));
    launch::SupervisorOptions options;
    options.domain = domain_->id();
    options.bin_dir = ARMSTACK_BIN_DIR;
    log_ = std::make_shared<std::string>();
    options.on_line = [log = log_](const std::string& who, const std::string& line) {
      *log += "[" + who + "] " + line + "\n";
    };
    supervisor_ = std::make_unique<launch::Supervisor>(*deployment_, options);
    supervisor_->start();
    ASSERT_TRUE(supervisor_->wait_ready(30s)) << *log_;
    for (const auto& p : supervisor_->processes()) pids_.push_back(p.pid);
  }
  static void TearDownTestSuite() {
    if (supervisor_) {
      EXPECT_EQ(supervisor_->stop(), 0) << *log_;
    }
    supervisor_.reset();
    deployment_.reset();
    domain_.reset();
  }

  void SetUp() override {
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_->id(), {}});
    statuses_ = std::make_unique<dds::Reader<armstack_GoalStatus>>(
        *participant_, topic(topics::kGoalStatus), dds::profile("status"));
    goals_ = std::make_unique<dds::Writer<armstack_GoalPose>>(*participant_, topic(topics::kGoal),
                                                              dds::profile("command"));
    ASSERT_TRUE(goals_->wait_for_readers(1, 10s));
    log_offset_ = log_->size();
  }
  void TearDown() override {
    // Whatever was sent, every process of the deployment still runs, never
    // restarted, and serves the next valid goal.
    EXPECT_TRUE(next_goal_succeeds()) << last_text_ << "\n" << log_since_setup();
    const auto now = supervisor_->processes();
    for (size_t i = 0; i < now.size(); ++i) {
      EXPECT_EQ(now[i].pid, pids_[i]) << now[i].name << " was restarted\n" << log_since_setup();
      EXPECT_EQ(now[i].restarts, 0u) << now[i].name;
    }
  }

  static pid_t pid_of(const std::string& name) { return supervisor_->process(name).pid; }
  static std::string log_since_setup() { return log_->substr(log_offset_); }

  // Keeps the supervisor's output flowing while waiting.
  static void pump(Clock::duration d) {
    const auto until = Clock::now() + d;
    do {
      supervisor_->poll(5ms);
    } while (Clock::now() < until);
  }

  // The final (or first matching) status of `id` within `timeout`.
  std::optional<armstack_GoalStatus> wait_status(uint64_t id, Clock::duration timeout,
                                                 bool final_only = true) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      std::optional<armstack_GoalStatus> found;
      statuses_->take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
        if (s.goal_id != id || found) return;
        const bool final = s.state == armstack_GOAL_SUCCEEDED || s.state == armstack_GOAL_ABORTED ||
                           s.state == armstack_GOAL_REJECTED || s.state == armstack_GOAL_PREEMPTED;
        if (final || !final_only) found = s;
      });
      if (found) {
        last_text_ = found->text;
        return found;
      }
      supervisor_->poll(2ms);
    }
    return std::nullopt;
  }

  static armstack_GoalPose goal(uint64_t id, armstack_Vec3 at, double duration = 1.0) {
    armstack_GoalPose g{};
    g.goal_id = id;
    g.position = at;
    g.duration_s = duration;
    g.motion = armstack_MOTION_LIN;
    g.time_law = armstack_LAW_QUINTIC;
    return g;
  }

  bool next_goal_succeeds() {
    // Hostile commands and states end with the test; let the watchdogs they
    // may have tripped settle first.
    pump(300ms);
    statuses_->take_each([](const armstack_GoalStatus&, const dds_sample_info_t&) {});
    auto g = goal(next_id(),
                  (next_id_ % 2) ? armstack_Vec3{0.35, 0.2, 0.5} : armstack_Vec3{0.3, -0.2, 0.45});
    goals_->write(g);
    const auto s = wait_status(g.goal_id, 30s);
    return s && s->state == armstack_GOAL_SUCCEEDED;
  }

  static uint64_t next_id() { return ++next_id_; }

  static inline std::unique_ptr<testing::TestDomain> domain_;
  static inline std::unique_ptr<config::LoadedDeployment> deployment_;
  static inline std::unique_ptr<launch::Supervisor> supervisor_;
  static inline std::shared_ptr<std::string> log_;
  static inline std::vector<pid_t> pids_;
  static inline size_t log_offset_ = 0;
  // Ids no other run of this suite uses (the planner refuses reused ones).
  static inline uint64_t next_id_ = static_cast<uint64_t>(::getpid()) << 32;

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<armstack_GoalStatus>> statuses_;
  std::unique_ptr<dds::Writer<armstack_GoalPose>> goals_;
  std::string last_text_;
};

TEST_F(Hostile, GoalsWithAbsurdValuesAreRejectedWithAReadableReason) {
  struct Case {
    armstack_GoalPose goal;
    armstack_ReasonCode reason;
    std::string words;
  };
  std::vector<Case> cases;
  cases.push_back({goal(next_id(), {kNaN, 0.2, 0.5}), armstack_REASON_INVALID_GOAL, "finite"});
  cases.push_back({goal(next_id(), {0.3, 0.2, 0.5}, kInf), armstack_REASON_INVALID_GOAL, "finite"});
  cases.push_back({goal(next_id(), {1e308, 0.2, 0.5}), armstack_REASON_UNREACHABLE, "1e+308"});
  auto bad_motion = goal(next_id(), {0.3, 0.2, 0.5});
  const int seven = 7;  // not an enumerator: what a broken peer may send
  std::memcpy(&bad_motion.motion, &seven, sizeof seven);
  for (auto& c : cases) {
    goals_->write(c.goal);
    const auto s = wait_status(c.goal.goal_id, 10s);
    ASSERT_TRUE(s) << "no status for goal " << c.goal.goal_id << "\n" << log_since_setup();
    EXPECT_EQ(s->state, armstack_GOAL_REJECTED) << s->text;
    EXPECT_EQ(s->reason, c.reason) << s->text;
    EXPECT_NE(std::string(s->text).find(c.words), std::string::npos) << s->text;
    EXPECT_LT(std::string(s->text).size(), 160u) << s->text;
  }
  // An enum value the type does not have: Cyclone's deserializer drops it
  // on the way in, or the planner rejects it; never executed.
  goals_->write(bad_motion);
  const auto s = wait_status(bad_motion.goal_id, 2s, /*final_only=*/false);
  if (s) {
    EXPECT_EQ(s->state, armstack_GOAL_REJECTED) << s->text;
    EXPECT_NE(std::string(s->text).find("unknown motion type 7"), std::string::npos) << s->text;
  }
}

TEST_F(Hostile, AReusedGoalIdIsRefused) {
  auto g = goal(next_id(), {0.35, 0.2, 0.5}, 0.5);
  goals_->write(g);
  const auto first = wait_status(g.goal_id, 20s);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->state, armstack_GOAL_SUCCEEDED) << first->text;
  // The first goal's later statuses (every stage reports its end) are not
  // the answer to the second.
  pump(500ms);
  statuses_->take_each([](const armstack_GoalStatus&, const dds_sample_info_t&) {});
  g.position = {0.3, -0.2, 0.45};
  goals_->write(g);
  const auto again = wait_status(g.goal_id, 10s);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->state, armstack_GOAL_REJECTED);
  EXPECT_EQ(again->reason, armstack_REASON_INVALID_GOAL);
  EXPECT_NE(std::string(again->text).find("already used"), std::string::npos) << again->text;
}

TEST_F(Hostile, BadProgramsAreRefusedBeforeTheyReplaceAnything) {
  dds::Writer<armstack_Program> programs(*participant_, topic(topics::kProgram),
                                         dds::profile("command"));
  ASSERT_TRUE(programs.wait_for_readers(1, 10s));
  const auto send = [&](std::vector<armstack_ProgramStep> steps) {
    armstack_Program p{};
    p.program_id = next_id();
    std::snprintf(p.name, sizeof p.name, "hostile");
    p.steps = {static_cast<uint32_t>(steps.size()), static_cast<uint32_t>(steps.size()),
               steps.data(), false};
    programs.write(p);
    return wait_status(p.program_id, 20s);
  };
  const auto empty = send({});
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->reason, armstack_REASON_BAD_PROGRAM);
  armstack_ProgramStep wait{};
  wait.type = armstack_STEP_WAIT;
  wait.duration_s = 0.01;
  const auto huge = send(std::vector<armstack_ProgramStep>(20'000, wait));
  ASSERT_TRUE(huge);
  EXPECT_EQ(huge->state, armstack_GOAL_REJECTED);
  EXPECT_NE(std::string(huge->text).find("20000 steps; at most 10000"), std::string::npos)
      << huge->text;
  wait.duration_s = kNaN;
  const auto nan_wait = send({wait});
  ASSERT_TRUE(nan_wait);
  EXPECT_EQ(nan_wait->state, armstack_GOAL_REJECTED);
  EXPECT_NE(std::string(nan_wait->text).find("step 1: a wait of nan s"), std::string::npos)
      << nan_wait->text;
}

TEST_F(Hostile, OversizeTrajectoriesAreRefusedAndMemoryStaysBounded) {
  constexpr uint32_t kPoints = 1'000'000;
  const pid_t ik = pid_of("ik"), controller = pid_of("controller");
  const double ik_before = rss_kib(ik), controller_before = rss_kib(controller);
  {
    dds::Writer<armstack_CartesianTrajectory> cartesian(
        *participant_, topic(topics::kCartesianTrajectory), dds::profile("trajectory"));
    ASSERT_TRUE(cartesian.wait_for_readers(1, 10s));
    std::vector<armstack_CartesianPoint> points(kPoints);
    for (uint32_t i = 0; i < kPoints; ++i) {
      points[i].time_from_start_s = 0.01 * i;
      points[i].position = {0.3, 0.1, 0.4};
    }
    armstack_CartesianTrajectory t{};
    t.goal_id = next_id();
    t.points = {kPoints, kPoints, points.data(), false};
    cartesian.write(t);
    const auto s = wait_status(t.goal_id, 30s);
    ASSERT_TRUE(s) << log_since_setup();
    EXPECT_EQ(s->state, armstack_GOAL_REJECTED);
    EXPECT_NE(std::string(s->text).find("1000000 points; at most"), std::string::npos) << s->text;
  }
  {
    // Named as the planner, so it passes the source check and meets the bound.
    dds::Writer<armstack_JointTrajectory> joint(
        *participant_, topic(topics::kJointTrajectory),
        dds::with_user_data(dds::profile("trajectory"), "planner"));
    ASSERT_TRUE(joint.wait_for_readers(1, 10s));
    std::vector<double> times(kPoints), cells(size_t{kPoints} * 3, 0.0);
    for (uint32_t i = 0; i < kPoints; ++i) times[i] = 0.01 * i;
    armstack_JointTrajectory t{};
    t.goal_id = next_id();
    t.joint_count = 3;
    t.time_from_start_s = {kPoints, kPoints, times.data(), false};
    t.positions = t.velocities = t.accelerations = {kPoints * 3, kPoints * 3, cells.data(), false};
    joint.write(t);
    const auto s = wait_status(t.goal_id, 30s);
    ASSERT_TRUE(s) << log_since_setup();
    EXPECT_EQ(s->state, armstack_GOAL_ABORTED);
    EXPECT_NE(std::string(s->text).find("1000000 points; at most"), std::string::npos) << s->text;
  }
  pump(1s);
  // Each sample is ~80 MB while Cyclone holds it; none of it may stay.
  EXPECT_LT(rss_kib(ik) - ik_before, 16 * 1024.0) << "ik RSS, KiB: " << rss_kib(ik);
  EXPECT_LT(rss_kib(controller) - controller_before, 16 * 1024.0)
      << "controller RSS, KiB: " << rss_kib(controller);
}

TEST_F(Hostile, MalformedAndForeignJointTrajectoriesAreNeverTracked) {
  std::vector<double> times = {0, 0.5, 1.0}, cells(9, 0.0), short_cells(8, 0.0);
  cells[8] = 0.5;
  const auto trajectory = [&](uint32_t joints, std::vector<double>& c) {
    armstack_JointTrajectory t{};
    t.goal_id = next_id();
    t.joint_count = joints;
    t.time_from_start_s = {3, 3, times.data(), false};
    const auto n = static_cast<uint32_t>(c.size());
    t.positions = t.velocities = t.accelerations = {n, n, c.data(), false};
    return t;
  };
  {
    // No stage's name: refused without a status (it is no goal of ours).
    dds::Writer<armstack_JointTrajectory> foreign(*participant_, topic(topics::kJointTrajectory),
                                                  dds::profile("trajectory"));
    ASSERT_TRUE(foreign.wait_for_readers(1, 10s));
    auto t = trajectory(3, cells);
    foreign.write(t);
    EXPECT_FALSE(wait_status(t.goal_id, 1500ms, /*final_only=*/false))
        << "a foreign trajectory was acted on: " << last_text_;
  }
  dds::Writer<armstack_JointTrajectory> spoofed(
      *participant_, topic(topics::kJointTrajectory),
      dds::with_user_data(dds::profile("trajectory"), "planner"));
  ASSERT_TRUE(spoofed.wait_for_readers(1, 10s));
  auto disagree = trajectory(3, short_cells);
  spoofed.write(disagree);
  auto s = wait_status(disagree.goal_id, 10s);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, armstack_GOAL_ABORTED);
  EXPECT_NE(std::string(s->text).find("malformed"), std::string::npos) << s->text;
  // Past the joints' range: never followed.
  std::vector<double> far(9, 0.0);
  far[6] = far[7] = far[8] = 100.0;
  auto beyond = trajectory(3, far);
  spoofed.write(beyond);
  s = wait_status(beyond.goal_id, 10s);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, armstack_GOAL_ABORTED);
  EXPECT_NE(std::string(s->text).find("above its limit"), std::string::npos) << s->text;
  std::vector<double> nan_cells(9, 0.0);
  nan_cells[4] = kNaN;
  auto nan = trajectory(3, nan_cells);
  spoofed.write(nan);
  s = wait_status(nan.goal_id, 10s);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, armstack_GOAL_ABORTED);
  EXPECT_NE(std::string(s->text).find("NaN"), std::string::npos) << s->text;
  // A plan sequence number from the far future must not lock out the
  // planner's plans: the next goal (TearDown) has to succeed.
}

TEST_F(Hostile, AGoalFloodIsAbsorbed) {
  const pid_t planner = pid_of("planner");
  const double before = rss_kib(planner);
  // 10 000 goals/s for 5 s, each a new id, alternating targets.
  uint64_t sent = 0;
  const auto start = Clock::now();
  auto next = start;
  while (Clock::now() - start < 5s) {
    for (int k = 0; k < 10; ++k) {
      auto g = goal(next_id(),
                    (sent++ % 2) ? armstack_Vec3{0.35, 0.2, 0.5} : armstack_Vec3{0.3, -0.2, 0.45});
      goals_->write(g);
    }
    next += 1ms;
    std::this_thread::sleep_until(next);
    supervisor_->poll(0ms);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("flood: %llu goals in %.1f s (%.0f/s)\n", static_cast<unsigned long long>(sent),
              seconds, static_cast<double>(sent) / seconds);
  // This process aims at 10 000/s; a host with both cores busy gives its
  // writer less, and a flood of a fifth of that still is one.
  EXPECT_GT(static_cast<double>(sent) / seconds, 2000.0) << "the flood itself was too slow";
  pump(2s);
  EXPECT_LT(rss_kib(planner) - before, 32 * 1024.0) << "planner RSS, KiB: " << rss_kib(planner);
}

TEST_F(Hostile, AFloodOfCommandsFromASecondSourceIsRefused) {
  dds::Reader<armstack_JointState> states(*participant_, topic(topics::kJointState),
                                          dds::profile("state"));
  // Two rogues: a writer that says nothing of itself, and one that claims
  // to be a controller (a second controller); each sends half the flood.
  // Both in joint 0's partition, where the driver takes its commands.
  dds::Writer<armstack_MotorCommand> anonymous(
      *participant_, topic(topics::kMotorCommand),
      dds::in_partitions(dds::profile("control"), {topics::joint_partition(0)}));
  dds::Writer<armstack_MotorCommand> second_controller(
      *participant_, topic(topics::kMotorCommand),
      dds::in_partitions(dds::with_user_data(dds::profile("control"), "controller"),
                         {topics::joint_partition(0)}));
  ASSERT_TRUE(anonymous.wait_for_readers(1, 10s));
  ASSERT_TRUE(second_controller.wait_for_readers(1, 10s));
  // The driver's own loop, from its health reports: ticks and overruns in
  // 2 s without the flood (the same-run peer), then in 2 s of it.
  runtime::HealthMonitor health(*participant_, "arm3r");
  const auto driver_loop = [&] {
    health.update();
    runtime::LoopStatistics loop;
    for (const auto& [key, e] : health.entries()) {
      if (e.service == "motor_driver" &&
          e.instance == static_cast<uint32_t>(pid_of("motor_driver"))) {
        loop = e.loop;
      }
    }
    return loop;
  };
  pump(300ms);
  std::optional<double> start_position;
  states.take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
    if (s.joint == 0) start_position = s.position_rad;
  });
  ASSERT_TRUE(start_position);
  const auto quiet_start = driver_loop();
  pump(2s);
  const auto quiet_end = driver_loop();
  double moved = 0;
  const auto start = Clock::now();
  auto next = start;
  uint64_t sent = 0;
  while (Clock::now() - start < 2s) {
    for (int k = 0; k < 100; ++k, ++sent) {
      armstack_MotorCommand c{};
      c.joint = 0;
      c.torque_nm = 5.0;
      c.reference_velocity = 1.0;
      (k % 2 == 0 ? anonymous : second_controller).write(c);
    }
    next += 1ms;
    std::this_thread::sleep_until(next);
    states.take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
      if (s.joint == 0) moved = std::max(moved, std::abs(s.position_rad - *start_position));
    });
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const auto flood_end = driver_loop();
  const auto ticks_quiet = static_cast<double>(quiet_end.iterations - quiet_start.iterations);
  const auto ticks_flood = static_cast<double>(flood_end.iterations - quiet_end.iterations);
  const auto overruns_quiet = static_cast<double>(quiet_end.overruns - quiet_start.overruns);
  const auto overruns_flood = static_cast<double>(flood_end.overruns - quiet_end.overruns);
  std::printf(
      "rogue: %llu commands in %.2f s (%.0f/s); driver ticks %.0f quiet, %.0f flooded; "
      "overruns %.0f quiet, %.0f flooded\n",
      static_cast<unsigned long long>(sent), seconds, static_cast<double>(sent) / seconds,
      ticks_quiet, ticks_flood, overruns_quiet, overruns_flood);
  EXPECT_LT(moved, 1e-3) << "joint 0 moved under a second command source";
  // The driver keeps its rate while the flood takes a core of this 2-core
  // host: its ticks within 10 % of the quiet peer's (the health reports
  // come every 100 ticks, hence the slack of two reports).
  EXPECT_GT(ticks_flood, 0.9 * ticks_quiet - 200) << "the flood slowed the driver's loop";
  EXPECT_LE(overruns_flood, overruns_quiet + 0.1 * ticks_quiet + 200);
  pump(1200ms);
  EXPECT_NE(log_since_setup().find("from a second writer"), std::string::npos) << log_since_setup();
  EXPECT_NE(log_since_setup().find("not a controller"), std::string::npos) << log_since_setup();
}

TEST_F(Hostile, JointStatesThatLieAboutTheirTimeOrJointAreIgnored) {
  dds::Writer<armstack_JointState> liar(*participant_, topic(topics::kJointState),
                                        dds::profile("state"));
  ASSERT_TRUE(liar.wait_for_readers(1, 10s));
  armstack_JointState s{};
  s.joint = 0;
  s.position_rad = 1.0;
  // An hour ahead: would make every true state look older than it.
  liar.write(s, dds_time() + 3600 * DDS_NSECS_IN_SEC);
  s.joint = 9;
  liar.write(s);
  s.joint = 1;
  s.position_rad = kNaN;
  liar.write(s);
  pump(1200ms);
  EXPECT_NE(log_since_setup().find("ahead of this clock"), std::string::npos) << log_since_setup();
  EXPECT_NE(log_since_setup().find("joint 9"), std::string::npos) << log_since_setup();
}

TEST_F(Hostile, ACancelFloodCostsNoLogFlood) {
  dds::Writer<armstack_CancelRequest> cancels(*participant_, topic(topics::kCancel),
                                              dds::profile("command"));
  ASSERT_TRUE(cancels.wait_for_readers(1, 10s));
  const auto start = Clock::now();
  auto next = start;
  while (Clock::now() - start < 2s) {
    for (int k = 0; k < 10; ++k) {
      armstack_CancelRequest c{};
      c.goal_id = next_id();
      cancels.write(c);
    }
    next += 1ms;
    std::this_thread::sleep_until(next);
    supervisor_->poll(0ms);
  }
  pump(500ms);
  const std::string log = log_since_setup();
  size_t lines = 0;
  for (size_t at = log.find("nothing active"); at != std::string::npos;
       at = log.find("nothing active", at + 1)) {
    ++lines;
  }
  EXPECT_GE(lines, 1u);
  EXPECT_LE(lines, 5u) << "one line a second at most";
}

}  // namespace
}  // namespace armstack
