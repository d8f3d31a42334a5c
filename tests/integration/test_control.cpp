// The control chain as separate processes: tracking accuracy over whole moves
// (from the controller's --control-log), and the watchdogs: a controller
// without joint states brakes and says so, a driver without commands brakes,
// a controller whose trajectory source dies holds; all recover.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "armstack/runtime/topics.hpp"
#include "control_chain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

class ControlChain : public testing::ControlChainTest {};

TEST_F(ControlChain, Arm3RLinMoveTracksWithinAMillimetre) {
  start("arm3r.pbtxt");
  const auto r =
      cli({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "2.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  const json result = json::parse(r.out);
  EXPECT_EQ(chain_->stop_process(kController), 0);  // flushes the control log
  const auto [rms, worst, rows] = tracking_error(result["goal_id"].get<uint64_t>());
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
  EXPECT_EQ(chain_->stop_process(kController), 0);
  const auto [rms, worst, rows] = tracking_error(result["goal_id"].get<uint64_t>());
  RecordProperty("rms_tracking_error_mm", std::to_string(rms * 1e3));
  std::printf("five-bar A->B, 5 s: RMS Cartesian tracking error %.4f mm, largest %.4f mm\n",
              rms * 1e3, worst * 1e3);
  EXPECT_LT(rms, 1e-3);
  EXPECT_LT(worst, 2e-3);
}

TEST_F(ControlChain, ControllerWithoutJointStatesBrakesReportsAndRecovers) {
  start("arm3r.pbtxt");
  chain_->signal(kDriver, SIGSTOP);
  wait_until(
      [&] {
        const auto* c = entry("controller");
        return c != nullptr && c->state == runtime::ServiceState::degraded &&
               c->detail.find("braked") != std::string::npos;
      },
      3s, "the controller to report braked joints");
  chain_->signal(kDriver, SIGCONT);
  // The brake commands sent meanwhile reach the driver when it resumes.
  wait_until([&] { return health_->ready("controller", 200ms); }, 5s, "the controller to recover");
  const auto r =
      cli({"goal", "--xyz", "0.3", "0.2", "0.6", "--duration", "1.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
}

TEST_F(ControlChain, DriverWithoutCommandsBrakesAndReleasesWhenTheyReturn) {
  start("arm3r.pbtxt");
  for (bool b : braked_flags()) ASSERT_FALSE(b) << "braked before the controller stopped";
  chain_->signal(kController, SIGSTOP);
  // watchdogs.command_timeout_s is 0.1 s; waited for, not slept on.
  EXPECT_TRUE(wait_braked(true, 5s)) << "a joint is not braked";
  chain_->signal(kController, SIGCONT);
  EXPECT_TRUE(wait_braked(false, 5s)) << "a joint stayed braked";
}

TEST_F(ControlChain, ControllerHoldsWhenTheTrajectorySourceDies) {
  start("arm3r.pbtxt");
  const auto r = cli({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "4.0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  const uint64_t id = json::parse(r.out)["goal_id"];
  ASSERT_EQ(wait_status(id, armstack_GOAL_EXECUTING, 5s), armstack_GOAL_EXECUTING) << logs();
  std::this_thread::sleep_for(500ms);
  chain_->signal(kIk, SIGKILL);  // LIN trajectories come from the ik
  std::string text;
  // The stage timeout is 1 s (no health from the ik that long).
  ASSERT_EQ(wait_status(id, armstack_GOAL_ABORTED, 3s, &text), armstack_GOAL_ABORTED) << logs();
  EXPECT_NE(text.find("the ik service stopped answering"), std::string::npos) << text;
}

TEST_F(ControlChain, DriverRefusesASecondCommandSourceAndKeepsServing) {
  start("arm3r.pbtxt");
  const auto joint0 = [&] {
    double q = NAN;
    const auto deadline = std::chrono::steady_clock::now() + 2s;
    while (std::isnan(q) && std::chrono::steady_clock::now() < deadline) {
      states_->take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
        if (s.joint == 0) q = s.position_rad;
      });
      std::this_thread::sleep_for(1ms);
    }
    return q;
  };
  const double before = joint0();
  // A second controller floods joint 0 with full torque, and with brakes,
  // at 10 kHz for half a second, while the real one holds the arm.
  dds::Writer<armstack_MotorCommand> rogue(
      *participant_, runtime::topics::name(robot_.name(), runtime::topics::kMotorCommand),
      dds::in_partitions(dds::with_user_data(dds::profile("control"), "controller"),
                         {runtime::topics::joint_partition(0)}));
  // And a controller of joint 1 (its partition) commanding joint 0: what
  // DDS-Security would let a per-joint controller do within its own grant.
  dds::Writer<armstack_MotorCommand> outsider(
      *participant_, runtime::topics::name(robot_.name(), runtime::topics::kMotorCommand),
      dds::in_partitions(dds::with_user_data(dds::profile("control"), "controller"),
                         {runtime::topics::joint_partition(1)}));
  ASSERT_TRUE(rogue.wait_for_readers(1, 5s));
  ASSERT_TRUE(outsider.wait_for_readers(1, 5s));
  const auto until = std::chrono::steady_clock::now() + 500ms;
  int sent = 0;
  while (std::chrono::steady_clock::now() < until) {
    armstack_MotorCommand c{};
    c.joint = 0;
    c.torque_nm = 50.0;
    c.brake = sent % 2 == 1;
    (sent % 4 == 3 ? outsider : rogue).write(c);
    if (++sent % 10 == 0) std::this_thread::sleep_for(1ms);
  }
  const double after = joint0();
  EXPECT_LT(std::abs(after - before), 1e-3) << "joint 0 moved under a second command source";
  for (bool b : braked_flags()) EXPECT_FALSE(b) << "a rogue brake was obeyed";
  // Still serving: the next goal succeeds, and the driver said why it refused.
  const auto r =
      cli({"goal", "--xyz", "0.3", "0.2", "0.6", "--duration", "1.0", "--wait", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  EXPECT_EQ(chain_->stop_process(kDriver), 0);
  const std::string driver_log = chain_->output(kDriver);
  EXPECT_NE(driver_log.find("commands from a second writer refused"), std::string::npos)
      << driver_log;
  EXPECT_NE(driver_log.find("from a second controller"), std::string::npos) << driver_log;
  EXPECT_NE(driver_log.find("joint 0: commands from a writer outside partition joint0 refused"),
            std::string::npos)
      << driver_log;
  // At most about one line a second for the flood, not one per command.
  size_t lines = 0;
  for (size_t at = driver_log.find("second writer refused"); at != std::string::npos;
       at = driver_log.find("second writer refused", at + 1)) {
    ++lines;
  }
  EXPECT_LE(lines, 3u) << sent << " rogue commands\n" << driver_log;
}

}  // namespace
}  // namespace armstack
