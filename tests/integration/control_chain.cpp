#include "control_chain.hpp"

#include <algorithm>
#include <filesystem>
#include <thread>

#include "armstack/runtime/topics.hpp"

namespace armstack::testing {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

void ControlChainTest::start(const std::string& robot_file,
                             const std::map<std::string, std::string>& extra_env,
                             bool with_gripper) {
  config_ = source_path("deploy/robots/" + robot_file);
  robot_ = config::load_robot(config_);
  env_ = extra_env;
  env_["ARMSTACK_DOMAIN"] = std::to_string(domain_.id());
  std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(name.begin(), name.end(), '/', '_');
  logs_ = (std::filesystem::path(ARMSTACK_TEST_OUTPUT_DIR) / "logs" / name).string();
  std::filesystem::create_directories(logs_);
  control_log_ = logs_ + "/control.csv";
  ServiceChainOptions chain;
  chain.robot_path = config_;
  chain.domain = domain_.id();
  chain.env = env_;
  chain.logs = logs_;
  chain.gripper = with_gripper;
  chain.arguments[kController] = {"--control-log", control_log_};
  chain_ = std::make_unique<ServiceChain>(chain);
  participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_.id(), {}});
  states_ = std::make_unique<dds::Reader<armstack_JointState>>(
      *participant_, runtime::topics::name(robot_.name(), runtime::topics::kJointState),
      dds::profile("state"));
  statuses_ = std::make_unique<dds::Reader<armstack_GoalStatus>>(
      *participant_, runtime::topics::name(robot_.name(), runtime::topics::kGoalStatus),
      dds::profile("status"));
  health_ = std::make_unique<runtime::HealthMonitor>(*participant_, robot_.name());
  wait_until(
      [&] { return health_->ready("planner") && (!with_gripper || health_->ready("gripper")); },
      20s, "services ready");
  ASSERT_TRUE(chain_->wait_ready(20s)) << logs();
}

void ControlChainTest::TearDown() {
  if (chain_) {
    const std::string problems = chain_->stop();  // thaws a frozen one first
    EXPECT_EQ(problems, "") << chain_->logs();
  }
}

std::string ControlChainTest::logs() const {
  return chain_ ? chain_->logs() : std::string();
}

CommandResult ControlChainTest::cli(std::vector<std::string> args) {
  args.insert(args.begin(), bin("armstack"));
  args.insert(args.end(), {"--robot", config_, "--domain", std::to_string(domain_.id())});
  return run_command(args, env_, 90s);
}

const runtime::HealthMonitor::Entry* ControlChainTest::entry(const std::string& service) {
  for (const auto& [key, e] : health_->entries()) {
    if (e.service == service && Clock::now() - e.received < 1s) return &e;
  }
  return nullptr;
}

std::vector<bool> ControlChainTest::braked_flags() {
  std::vector<bool> braked(robot_.joint_count());
  std::vector<bool> seen(robot_.joint_count());
  const auto deadline = Clock::now() + 5s;
  while (std::find(seen.begin(), seen.end(), false) != seen.end() && Clock::now() < deadline) {
    states_->take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
      if (s.joint < braked.size()) {
        braked[s.joint] = s.braked;
        seen[s.joint] = true;
      }
    });
    std::this_thread::sleep_for(1ms);
  }
  return braked;
}

bool ControlChainTest::wait_braked(bool braked, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const auto flags = braked_flags();
    if (std::all_of(flags.begin(), flags.end(), [&](bool b) { return b == braked; })) return true;
  }
  return false;
}

std::optional<armstack_GoalState> ControlChainTest::wait_status(uint64_t id,
                                                                armstack_GoalState wanted,
                                                                std::chrono::milliseconds timeout,
                                                                std::string* text) {
  const auto deadline = Clock::now() + timeout;
  std::optional<armstack_GoalState> last;
  while (Clock::now() < deadline) {
    statuses_->take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      if (s.goal_id != id) return;
      if (!last || *last != wanted) {
        last = s.state;
        if (text != nullptr) *text = s.text;
      }
    });
    if (last == wanted) return last;
    std::this_thread::sleep_for(2ms);
  }
  return last;
}

TrackingError ControlChainTest::tracking_error(std::optional<uint64_t> id) {
  const TrackingError out = services::tracking_error(control_log_, robot_, id);
  EXPECT_GT(out.rows, 100) << "control log rows of goal " << (id ? std::to_string(*id) : "any");
  return out;
}

}  // namespace armstack::testing
