// The four services as separate processes on a private domain; goals
// injected with the armstack CLI, checked against the joint states the
// drivers publish (forward kinematics computed here, independently).
#include <gtest/gtest.h>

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

class Pipeline : public ::testing::Test {
 protected:
  explicit Pipeline(const std::string& robot_file, bool all_in_one = false)
      : config_path_(testing::source_path("deploy/robots/" + robot_file)),
        all_in_one_(all_in_one) {}

  void SetUp() override {
    robot_ = config::load_robot(config_path_);
    env_ = {{"ARMSTACK_DOMAIN", std::to_string(domain_.id())}};
    const std::string logs = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name();
    testing::ServiceChainOptions chain;
    chain.robot_path = config_path_;
    chain.domain = domain_.id();
    chain.env = env_;
    chain.logs = logs;
    chain.all_in_one = all_in_one_;
    chain.gripper = robot_.proto.has_gripper();
    chain_ = std::make_unique<testing::ServiceChain>(chain);
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_.id(), {}});
    states_ = std::make_unique<services::JointStateCache>(*participant_, robot_.name(),
                                                          robot_.joint_count());
    // Event: the planner reports ready only once the whole chain is connected.
    ASSERT_TRUE(chain_->wait_ready(20s)) << "services not ready:\n" << logs_text();
  }

  void TearDown() override {
    // Stopped in reverse order by PID; every service must exit cleanly (code 0).
    if (chain_) {
      EXPECT_EQ(chain_->stop(), "") << logs_text();
    }
  }

  std::string logs_text() const { return chain_ ? chain_->logs() : std::string(); }

  testing::CommandResult goal(double x, double y, double z, double duration,
                              std::vector<std::string> extra = {"--wait"}) {
    return cli({"goal", "--robot", config_path_, "--xyz", std::to_string(x), std::to_string(y),
                std::to_string(z), "--duration", std::to_string(duration), "--json"},
               extra);
  }

  testing::CommandResult cli(std::vector<std::string> args,
                             const std::vector<std::string>& extra = {}) {
    args.insert(args.begin(), testing::bin("armstack"));
    args.insert(args.end(), {"--domain", std::to_string(domain_.id())});
    args.insert(args.end(), extra.begin(), extra.end());
    return testing::run_command(args, env_, 90s);
  }

  // Latest joint positions after `samples` more state updates of every joint.
  Eigen::VectorXd positions_after(int samples) {
    return testing::positions_after(*states_, samples);
  }

  testing::TestDomain domain_;
  std::string config_path_;
  bool all_in_one_;
  config::RobotConfig robot_;
  std::map<std::string, std::string> env_;
  std::unique_ptr<testing::ServiceChain> chain_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<services::JointStateCache> states_;
};

class GoalPipeline : public Pipeline {
 protected:
  GoalPipeline() : Pipeline("arm3r.pbtxt") {}
};

// The same service classes hosted in one process, one participant.
class AllInOnePipeline : public Pipeline {
 protected:
  AllInOnePipeline() : Pipeline("arm3r.pbtxt", true) {}
};

TEST_F(AllInOnePipeline, ReachesGoalWithinOneMillimetre) {
  const Eigen::Vector3d target(0.3, -0.2, 0.6);
  const auto result = goal(target.x(), target.y(), target.z(), 1.0);
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err << logs_text();
  EXPECT_EQ(nlohmann::json::parse(result.out)["state"], "succeeded");
  const auto reached = model::make_kinematics(robot_)->forward(positions_after(30));
  EXPECT_LT((*reached - target).norm(), 1e-3);
}

class FiveBarPipeline : public Pipeline {
 protected:
  FiveBarPipeline() : Pipeline("fivebar.pbtxt") {}
};

TEST_F(GoalPipeline, ReachesGoalWithinOneMillimetreAndSucceedsInTime) {
  const Eigen::Vector3d target(0.35, 0.25, 0.55);
  const double duration = 1.5;
  const auto result = goal(target.x(), target.y(), target.z(), duration);
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err << logs_text();
  const auto json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["state"], "succeeded");
  EXPECT_LE(json["elapsed_s"].get<double>(), duration + 2.0);
  // Independent check: FK of the joint states the drivers publish.
  const auto kinematics = model::make_kinematics(robot_);
  const auto reached = kinematics->forward(positions_after(30));
  ASSERT_TRUE(reached.has_value());
  EXPECT_LT((*reached - target).norm(), 1e-3) << "reached " << reached->transpose();
  EXPECT_LT(json["error_mm"].get<double>(), 1.0);
}

TEST_F(GoalPipeline, UnreachableGoalIsRejectedWithAReasonAndNothingMoves) {
  const Eigen::VectorXd before = positions_after(3);
  const auto result = goal(2.0, 0.0, 0.4, 1.0);  // 2 m away; the arm reaches 0.65 m
  EXPECT_EQ(result.exit_code, 2) << result.out << result.err;
  const auto json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["state"], "rejected");
  EXPECT_EQ(json["reason"], "unreachable");
  EXPECT_EQ(json["stage"], "planner");
  EXPECT_FALSE(json["text"].get<std::string>().empty());
  // 300 more state samples (100 per joint at 1 kHz): the arm stays put.
  const Eigen::VectorXd after = positions_after(300);
  // 1 µrad: the held arm still settles by ~1e-8 rad after start-up (seen
  // under the sanitizer build), while any commanded move goes far beyond.
  EXPECT_LT((after - before).cwiseAbs().maxCoeff(), 1e-6) << after.transpose();
}

TEST_F(GoalPipeline, IkServiceAnswersOneShotRequestsLikeTheLocalSolver) {
  const auto ask = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv{
        testing::bin("armstack"),     "ik",    "--robot", config_path_, "--domain",
        std::to_string(domain_.id()), "--json"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::run_command(argv, env_, 30s);
  };
  for (const std::vector<std::string>& target :
       {std::vector<std::string>{"--xyz", "0.3", "0.2", "0.6", "--vel", "0.1", "0", "-0.05"},
        std::vector<std::string>{"--xyz", "3", "0", "0"}}) {
    auto remote_args = target;
    remote_args.push_back("--remote");
    const auto local = ask(target);
    const auto remote = ask(remote_args);
    EXPECT_EQ(remote.exit_code, local.exit_code) << remote.err;
    // Same doubles, bit for bit, through DDS.
    EXPECT_EQ(remote.out, local.out) << remote.err;
    EXPECT_FALSE(local.out.empty());
  }
}

// The paper's move: A(0, 0.25 m) -> B(0.04, 0.29 m) in 5 s.
TEST_F(FiveBarPipeline, PaperMoveFromAToBIn5Seconds) {
  const auto kinematics = model::make_kinematics(robot_);
  const auto start = kinematics->forward(positions_after(3));
  ASSERT_TRUE(start.has_value());
  EXPECT_LT((*start - Eigen::Vector3d(0.0, 0.25, 0.0)).norm(), 1e-6);
  const auto result = goal(0.04, 0.29, 0.0, 5.0);
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err << logs_text();
  const auto json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["state"], "succeeded");
  EXPECT_LE(json["elapsed_s"].get<double>(), 7.0);
  const auto reached = kinematics->forward(positions_after(20));
  ASSERT_TRUE(reached.has_value());
  EXPECT_LT((*reached - Eigen::Vector3d(0.04, 0.29, 0.0)).norm(), 1e-3);
}

}  // namespace
}  // namespace armstack
