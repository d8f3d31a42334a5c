// Goal lifecycle across processes: preemption keeps the reference
// continuous, cancel stops the arm, programs run end to end, bad programs
// move nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "armstack/config/robot.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/testing/joint_states.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/service_chain.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// Every motor command of the run, taken by a thread of its own.
class CommandRecorder {
 public:
  CommandRecorder(const dds::Participant& p, const std::string& robot)
      : reader_(p, runtime::topics::name(robot, runtime::topics::kMotorCommand),
                dds::QosProfile{"record",
                                dds::Reliability::reliable,
                                dds::Durability::volatile_,
                                20000,
                                {},
                                {},
                                false,
                                {},
                                dds::every_partition()}),
        thread_([this] {
          while (!stop_) {
            reader_.take_each([&](const armstack_MotorCommand& c, const dds_sample_info_t&) {
              std::lock_guard lock(mutex_);
              commands_.push_back(c);
            });
            std::this_thread::sleep_for(1ms);
          }
        }) {}
  ~CommandRecorder() {
    stop_ = true;
    thread_.join();
  }
  std::vector<armstack_MotorCommand> joint(uint32_t j) {
    std::lock_guard lock(mutex_);
    std::vector<armstack_MotorCommand> out;
    for (const auto& c : commands_) {
      if (c.joint == j) out.push_back(c);
    }
    return out;
  }

 private:
  dds::Reader<armstack_MotorCommand> reader_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<armstack_MotorCommand> commands_;
  std::thread thread_;
};

class Motion : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_ = config::load_robot(config_);
    env_ = {{"ARMSTACK_DOMAIN", std::to_string(domain_.id())}};
    const std::string logs = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name();
    testing::ServiceChainOptions chain;
    chain.robot_path = config_;
    chain.domain = domain_.id();
    chain.env = env_;
    chain.logs = logs;
    chain.gripper = true;
    chain_ = std::make_unique<testing::ServiceChain>(chain);
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_.id(), {}});
    states_ = std::make_unique<services::JointStateCache>(*participant_, robot_.name(), 3);
    recorder_ = std::make_unique<CommandRecorder>(*participant_, robot_.name());
    // Every status of the test's goals, not just the newest 64 (one keyless instance).
    dds::QosProfile every_status = dds::profile("status");
    every_status.history_depth = 10000;
    statuses_ = std::make_unique<dds::Reader<armstack_GoalStatus>>(
        *participant_, runtime::topics::name(robot_.name(), runtime::topics::kGoalStatus),
        every_status);
    ASSERT_TRUE(chain_->wait_ready(20s)) << "services not ready\n" << chain_->logs();
  }

  void TearDown() override {
    recorder_.reset();
    if (chain_) {
      EXPECT_EQ(chain_->stop(), "") << chain_->logs();
    }
  }

  testing::CommandResult cli(std::vector<std::string> args) {
    args.insert(args.begin(), testing::bin("armstack"));
    args.insert(args.end(), {"--robot", config_, "--domain", std::to_string(domain_.id())});
    return testing::run_command(args, env_, 90s);
  }

  // Blocks until the controller reports `id` executing with progress >= p.
  void wait_progress(uint64_t id, double p) {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    bool reached = false;
    while (!reached) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no progress " << p;
      statuses_->take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
        if (s.goal_id == id && s.state == armstack_GOAL_EXECUTING && s.progress >= p)
          reached = true;
      });
      std::this_thread::sleep_for(1ms);
    }
  }

  Eigen::VectorXd positions_after(int samples) {
    return testing::positions_after(*states_, samples);
  }

  // Largest acceleration implied by consecutive commands: change of the
  // commanded joint velocity over the time between them. A jump in velocity
  // shows as hundreds of rad/s^2; a controller delayed by load does not.
  double largest_implied_acceleration() {
    double worst = 0;
    for (uint32_t j = 0; j < 3; ++j) {
      const auto commands = recorder_->joint(j);
      // At 1 kHz a multi-second run records thousands; an empty record would
      // make the continuity check pass by itself.
      EXPECT_GT(commands.size(), 1000u) << "joint " << j;
      for (size_t i = 1; i < commands.size(); ++i) {
        const double dt = static_cast<double>(commands[i].stamp.source_time_ns -
                                              commands[i - 1].stamp.source_time_ns) *
                          1e-9;
        if (dt <= 0) continue;
        worst = std::max(
            worst,
            std::abs(commands[i].reference_velocity - commands[i - 1].reference_velocity) / dt);
      }
    }
    return worst;
  }

  // The planner keeps every joint within its acceleration limit (12 rad/s^2
  // at most); allow for timestamp jitter.
  double acceleration_bound() const {
    double a = 0;
    for (const auto& joint : robot_.proto.joints())
      a = std::max(a, joint.limits().max_acceleration());
    return 1.5 * a;
  }

  testing::TestDomain domain_;
  std::string config_ = testing::source_path("deploy/robots/arm3r.pbtxt");
  config::RobotConfig robot_;
  std::map<std::string, std::string> env_;
  std::unique_ptr<testing::ServiceChain> chain_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<services::JointStateCache> states_;
  std::unique_ptr<CommandRecorder> recorder_;
  std::unique_ptr<dds::Reader<armstack_GoalStatus>> statuses_;
};

TEST_F(Motion, PreemptionKeepsTheReferenceVelocityContinuous) {
  // 4 s: after 40 % the second goal's command has 2.4 s to start and send
  // (slow under the sanitizer build), and the first is still moving.
  const auto first = cli({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "4", "--json"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const uint64_t first_id = json::parse(first.out)["goal_id"];
  wait_progress(first_id, 0.4);  // mid-move, near peak speed
  const auto second =
      cli({"goal", "--xyz", "0.2", "-0.3", "0.5", "--motion", "lin", "--wait", "--json"});
  ASSERT_EQ(second.exit_code, 0) << second.out << second.err;
  const json j = json::parse(second.out);
  EXPECT_EQ(j["state"], "succeeded");
  EXPECT_LT(j["error_mm"].get<double>(), 1.0);
  // The first goal was still running: it was preempted (else this tested
  // nothing but two moves in a row).
  bool preempted = false;
  statuses_->take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
    preempted |= s.goal_id == first_id && s.state == armstack_GOAL_PREEMPTED;
  });
  EXPECT_TRUE(preempted) << "goal " << first_id << " was not preempted";
  EXPECT_LT(largest_implied_acceleration(), acceleration_bound());
}

TEST_F(Motion, CancelBringsTheArmToAControlledStop) {
  // 5 s: the cancel command's own start-up (discovery, the planner's
  // readiness) has seconds to spare on a busy host.
  const auto first = cli({"goal", "--xyz", "-0.2", "0.45", "0.5", "--duration", "5", "--json"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const uint64_t id = json::parse(first.out)["goal_id"];
  wait_progress(id, 0.3);
  ASSERT_EQ(cli({"cancel"}).exit_code, 0);
  // The canceled goal ends aborted with reason canceled.
  bool canceled = false;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!canceled && std::chrono::steady_clock::now() < deadline) {
    statuses_->take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      canceled |= s.goal_id == id && s.state == armstack_GOAL_ABORTED &&
                  s.reason == armstack_REASON_CANCELED;
    });
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(canceled);
  // Within 2 s (3000 more state samples) the arm is at rest, short of the goal.
  const Eigen::VectorXd stopped = positions_after(6000);
  EXPECT_LT(states_->velocities().cwiseAbs().maxCoeff(), 0.01);
  const auto reached = model::make_kinematics(robot_)->forward(stopped);
  ASSERT_TRUE(reached.has_value());
  EXPECT_GT((*reached - Eigen::Vector3d(-0.2, 0.45, 0.5)).norm(), 0.05);
  EXPECT_LT(largest_implied_acceleration(), acceleration_bound());
}

TEST_F(Motion, PickAndPlaceProgramRunsEndToEnd) {
  const auto result =
      cli({"program", "run", testing::source_path("deploy/programs/pick_and_place.pbtxt"), "--wait",
           "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const json j = json::parse(result.out.substr(result.out.rfind('{')));
  EXPECT_EQ(j["state"], "succeeded");
  // It ends at P1.
  const auto reached = model::make_kinematics(robot_)->forward(positions_after(30));
  ASSERT_TRUE(reached.has_value());
  EXPECT_LT((*reached - Eigen::Vector3d(0.45, 0.0, 0.55)).norm(), 1e-3);
}

TEST_F(Motion, BadProgramsAreRefusedWithFileAndLineAndNothingMoves) {
  const Eigen::VectorXd before = positions_after(3);
  const std::string dir = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/programs";
  std::filesystem::create_directories(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"name: \"p\"\npoints { name: \"A\" x: 0.4 y: 0 z: 0.5 }\nsteps { move { to: \"B\" } }\n",
       ":3:"},                                                   // unknown point
      {"name: \"p\"\nsteps { }\n", ":2:"},                       // step without action
      {"name: \"p\"\nsteps { wait { seconds: -1 } }\n", ":2:"},  // bad step
      {"name: \"p\"\nsteps { move { to: \"A\" }\n", ":3:"},      // syntax error (missing brace)
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string file = dir + "/bad" + std::to_string(i) + ".pbtxt";
    std::ofstream(file) << cases[i].first;
    const auto r = cli({"program", "run", file, "--wait"});
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.err.find(file + cases[i].second), std::string::npos) << r.err;
  }
  const Eigen::VectorXd after = positions_after(300);
  // 1 µrad: the held arm still settles by ~1e-8 rad after start-up (seen
  // under the sanitizer build), while any commanded move goes far beyond.
  EXPECT_LT((after - before).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(recorder_->joint(0).empty() || recorder_->joint(0).back().goal_id == 0);
}

}  // namespace
}  // namespace armstack
