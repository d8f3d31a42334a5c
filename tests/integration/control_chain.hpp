#pragma once
// The control chain as separate processes (motor driver, controller with a
// --control-log, ik, planner, and the gripper for robots with one) on a
// private domain under the supervisor (testing::ServiceChain), with the
// helpers the control and stall tests share.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "armstack/config/robot.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/services/control_log.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/service_chain.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack::testing {

using services::TrackingError;

class ControlChainTest : public ::testing::Test {
 protected:
  // The processes' names in the chain's deployment.
  static constexpr const char* kDriver = "motor_driver";
  static constexpr const char* kController = "controller";
  static constexpr const char* kIk = "ik";
  static constexpr const char* kPlanner = "planner";

  // Starts the chain for deploy/robots/<robot_file> with `extra_env` added to
  // every service's environment, and waits until the planner (and the
  // gripper, when started) is ready.
  void start(const std::string& robot_file,
             const std::map<std::string, std::string>& extra_env = {}, bool with_gripper = false);
  void TearDown() override;

  template <class Predicate>
  void wait_until(Predicate done, std::chrono::milliseconds timeout, const std::string& what) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      health_->update();
      if (done()) return;
      ASSERT_LT(std::chrono::steady_clock::now(), deadline)
          << "timed out waiting for " << what << "\n"
          << logs();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  [[nodiscard]] std::string logs() const;
  CommandResult cli(std::vector<std::string> args);
  // The health entry of `service` (any instance), or nullptr.
  const runtime::HealthMonitor::Entry* entry(const std::string& service);
  // Latest braked flags of every joint, after fresh samples of each.
  std::vector<bool> braked_flags();
  // Polls braked_flags() until every joint's flag is `braked` (up to `timeout`).
  bool wait_braked(bool braked, std::chrono::milliseconds timeout);
  // The latest status of goal `id`, waiting up to `timeout` for `wanted`.
  std::optional<armstack_GoalState> wait_status(uint64_t id, armstack_GoalState wanted,
                                                std::chrono::milliseconds timeout,
                                                std::string* text = nullptr);
  // services::tracking_error of this run's control log (goal `id`, or every
  // goal), expecting more than 100 rows. The controller must have stopped
  // (it flushes its log).
  TrackingError tracking_error(std::optional<uint64_t> id = std::nullopt);

  TestDomain domain_;
  std::string config_, logs_, control_log_;
  config::RobotConfig robot_;
  std::map<std::string, std::string> env_;
  std::unique_ptr<ServiceChain> chain_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<armstack_JointState>> states_;
  std::unique_ptr<dds::Reader<armstack_GoalStatus>> statuses_;
  std::unique_ptr<runtime::HealthMonitor> health_;
};

}  // namespace armstack::testing
