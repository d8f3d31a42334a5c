// The control chain as separate processes: tracking accuracy over whole moves
// (from the controller's --control-log), and the watchdogs: a controller
// without joint states brakes and says so, a driver without commands brakes,
// a controller whose trajectory source dies holds; all recover.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "armstack/config/robot.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

enum Service { kDriver, kController, kIk, kPlanner };

class ControlChain : public ::testing::Test {
 protected:
  void start(const std::string& robot_file) {
    config_ = testing::source_path("deploy/robots/" + robot_file);
    robot_ = config::load_robot(config_);
    env_ = {{"ARMSTACK_DOMAIN", std::to_string(domain_.id())}};
    logs_ = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(logs_);
    control_log_ = logs_ + "/control.csv";
    for (const char* service :
         {"armstack_motor_driver", "armstack_controller", "armstack_ik", "armstack_planner"}) {
      std::vector<std::string> argv{testing::bin(service), "--robot", config_, "--domain",
                                    std::to_string(domain_.id())};
      if (std::string(service) == "armstack_controller") {
        argv.insert(argv.end(), {"--control-log", control_log_});
      }
      processes_.emplace_back(argv, env_, logs_ + "/" + service + ".log");
    }
    participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_.id(), {}});
    states_ = std::make_unique<dds::Reader<armstack_JointState>>(
        *participant_, runtime::topics::name(robot_.name(), runtime::topics::kJointState),
        dds::profile("state"));
    statuses_ = std::make_unique<dds::Reader<armstack_GoalStatus>>(
        *participant_, runtime::topics::name(robot_.name(), runtime::topics::kGoalStatus),
        dds::profile("status"));
    health_ = std::make_unique<runtime::HealthMonitor>(*participant_, robot_.name());
    wait_until([&] { return health_->ready("planner"); }, 20s, "services ready");
  }

  void TearDown() override {
    for (auto& p : processes_) ::kill(p.pid(), SIGCONT);  // never leave one stopped
    for (auto it = processes_.rbegin(); it != processes_.rend(); ++it) {
      if (!it->poll()) {
        EXPECT_EQ(it->stop(), 0) << it->name() << ":\n" << it->output();
      }
    }
  }

  template <class Predicate>
  void wait_until(Predicate done, std::chrono::milliseconds timeout, const std::string& what) {
    const auto deadline = Clock::now() + timeout;
    while (true) {
      health_->update();
      if (done()) return;
      ASSERT_LT(Clock::now(), deadline) << "timed out waiting for " << what << "\n" << logs();
      std::this_thread::sleep_for(5ms);
    }
  }

  std::string logs() const {
    std::string text;
    for (const auto& p : processes_) text += "---- " + p.name() + "\n" + p.output();
    return text;
  }

  testing::CommandResult cli(std::vector<std::string> args) {
    args.insert(args.begin(), testing::bin("armstack"));
    args.insert(args.end(), {"--robot", config_, "--domain", std::to_string(domain_.id())});
    return testing::run_command(args, env_, 90s);
  }

  // The health entry of `service` (any instance), or nullptr.
  const runtime::HealthMonitor::Entry* entry(const std::string& service) {
    for (const auto& [key, e] : health_->entries()) {
      if (e.service == service && Clock::now() - e.received < 1s) return &e;
    }
    return nullptr;
  }

  // Latest braked flags of every joint, after fresh samples of each.
  std::vector<bool> braked_flags() {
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

  // The latest status of goal `id` (waits up to `timeout` for one matching `done`).
  std::optional<armstack_GoalState> wait_status(uint64_t id, armstack_GoalState wanted,
                                                std::chrono::milliseconds timeout,
                                                std::string* text = nullptr) {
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

  // RMS and largest Cartesian tracking error (measured vs reference joint
  // positions through FK) over the control-log rows of goal `id`.
  std::pair<double, double> tracking_error_m(uint64_t id) {
    std::ifstream in(control_log_);
    std::string line;
    std::vector<std::string> header;
    while (std::getline(in, line)) {
      if (line.rfind('#', 0) == 0) continue;
      std::stringstream s(line);
      for (std::string c; std::getline(s, c, ',');) header.push_back(c);
      break;
    }
    const auto column = [&](const std::string& name) {
      const auto it = std::find(header.begin(), header.end(), name);
      return it == header.end() ? -1 : static_cast<int>(it - header.begin());
    };
    const auto kinematics = model::make_kinematics(robot_);
    const auto dof = static_cast<Eigen::Index>(robot_.joint_count());
    double sum = 0, worst = 0;
    int rows = 0;
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream s(line);
      for (std::string c; std::getline(s, c, ',');) v.push_back(std::stod(c));
      if (static_cast<uint64_t>(v[static_cast<size_t>(column("goal_id"))]) != id) continue;
      Eigen::VectorXd q(dof), q_ref(dof);
      for (Eigen::Index j = 0; j < dof; ++j) {
        q[j] = v[static_cast<size_t>(column("q_" + std::to_string(j)))];
        q_ref[j] = v[static_cast<size_t>(column("q_ref_" + std::to_string(j)))];
      }
      const auto p = kinematics->forward(q), p_ref = kinematics->forward(q_ref);
      if (!p || !p_ref) continue;
      const double e = (*p - *p_ref).norm();
      sum += e * e;
      worst = std::max(worst, e);
      ++rows;
    }
    EXPECT_GT(rows, 100) << "control log rows of goal " << id;
    return {rows > 0 ? std::sqrt(sum / rows) : NAN, worst};
  }

  testing::TestDomain domain_;
  std::string config_, logs_, control_log_;
  config::RobotConfig robot_;
  std::map<std::string, std::string> env_;
  std::vector<testing::Process> processes_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<armstack_JointState>> states_;
  std::unique_ptr<dds::Reader<armstack_GoalStatus>> statuses_;
  std::unique_ptr<runtime::HealthMonitor> health_;
};

TEST_F(ControlChain, Arm3RLinMoveTracksWithinAMillimetre) {
  start("arm3r.pbtxt");
  const auto r =
      cli({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "2.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  const json result = json::parse(r.out);
  processes_[kController].stop();  // flushes the control log
  const auto [rms, worst] = tracking_error_m(result["goal_id"].get<uint64_t>());
  RecordProperty("rms_tracking_error_mm", std::to_string(rms * 1e3));
  RecordProperty("max_tracking_error_mm", std::to_string(worst * 1e3));
  std::printf("3R LIN move, 2 s: RMS Cartesian tracking error %.4f mm, largest %.4f mm\n",
              rms * 1e3, worst * 1e3);
  EXPECT_LT(rms, 1e-3);
  EXPECT_LT(worst, 2e-3);
}

TEST_F(ControlChain, FiveBarPaperMoveAToBTracksWithinAMillimetre) {
  start("fivebar.pbtxt");
  // The paper's move: A = (0, 0.25) to B = (0.04, 0.29) in 5 s, LIN.
  auto r = cli({"goal", "--xyz", "0.0", "0.25", "0", "--duration", "1.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  r = cli({"goal", "--xyz", "0.04", "0.29", "0", "--duration", "5.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  const json result = json::parse(r.out);
  processes_[kController].stop();
  const auto [rms, worst] = tracking_error_m(result["goal_id"].get<uint64_t>());
  RecordProperty("rms_tracking_error_mm", std::to_string(rms * 1e3));
  std::printf("five-bar A->B, 5 s: RMS Cartesian tracking error %.4f mm, largest %.4f mm\n",
              rms * 1e3, worst * 1e3);
  EXPECT_LT(rms, 1e-3);
  EXPECT_LT(worst, 2e-3);
}

TEST_F(ControlChain, ControllerWithoutJointStatesBrakesReportsAndRecovers) {
  start("arm3r.pbtxt");
  ASSERT_EQ(::kill(processes_[kDriver].pid(), SIGSTOP), 0);
  wait_until(
      [&] {
        const auto* c = entry("controller");
        return c != nullptr && c->state == runtime::ServiceState::degraded &&
               c->detail.find("braked") != std::string::npos;
      },
      3s, "the controller to report braked joints");
  ASSERT_EQ(::kill(processes_[kDriver].pid(), SIGCONT), 0);
  // The brake commands sent meanwhile reach the driver when it resumes.
  wait_until([&] { return health_->ready("controller", 200ms); }, 5s, "the controller to recover");
  const auto r =
      cli({"goal", "--xyz", "0.3", "0.2", "0.6", "--duration", "1.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
}

TEST_F(ControlChain, DriverWithoutCommandsBrakesAndReleasesWhenTheyReturn) {
  start("arm3r.pbtxt");
  for (bool b : braked_flags()) ASSERT_FALSE(b) << "braked before the controller stopped";
  ASSERT_EQ(::kill(processes_[kController].pid(), SIGSTOP), 0);
  std::this_thread::sleep_for(300ms);  // > watchdogs.command_timeout_s (0.1 s)
  for (bool b : braked_flags()) EXPECT_TRUE(b) << "a joint is not braked";
  ASSERT_EQ(::kill(processes_[kController].pid(), SIGCONT), 0);
  std::this_thread::sleep_for(300ms);
  for (bool b : braked_flags()) EXPECT_FALSE(b) << "a joint stayed braked";
}

TEST_F(ControlChain, ControllerHoldsWhenTheTrajectorySourceDies) {
  start("arm3r.pbtxt");
  const auto r = cli({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "4.0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  const uint64_t id = json::parse(r.out)["goal_id"];
  ASSERT_EQ(wait_status(id, armstack_GOAL_EXECUTING, 5s), armstack_GOAL_EXECUTING) << logs();
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(::kill(processes_[kIk].pid(), SIGKILL), 0);  // LIN trajectories come from the ik
  std::string text;
  // The trajectory QoS lease is 500 ms.
  ASSERT_EQ(wait_status(id, armstack_GOAL_ABORTED, 3s, &text), armstack_GOAL_ABORTED) << logs();
  EXPECT_NE(text.find("source"), std::string::npos) << text;
  (void)processes_[kIk].wait(1s);
}

}  // namespace
}  // namespace armstack
