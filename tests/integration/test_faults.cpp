// The fault matrix (libs/fault_matrix): one process of a supervised
// deployment killed, frozen for 2 s or crash-looping, idle, mid-LIN move or
// mid-program. Every scenario must leave
//  - a safe arm: every joint braked, or commanded to a resting reference
//    (a hold, or the end of a controlled stop), within twice the watchdog
//    that detects the fault;
//  - a final status: `goal --wait` / `program run --wait` exits 3 with
//    reason stage_lost naming the lost stage, within the status bound;
//  - no stale action after a resume: the faulted goal never succeeds later,
//    the arm does not move by itself;
//  - a recovery: a killed process is restarted and the next goal succeeds;
//    after a crash loop the next goal is refused at once, with the reason.
// A process off the control path (the logger) must not disturb the move at
// all; a killed logger loses at most its open chunk, its restart writes on.
#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>

#include "armstack/fault_matrix/fault_matrix.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace fault_matrix {
// gtest names a scenario by this, not by its bytes.
void PrintTo(const Scenario& s, std::ostream* os) {
  *os << s.name();
}
}  // namespace fault_matrix

namespace {

using fault_matrix::Fault;
using fault_matrix::Moment;
using fault_matrix::Scenario;

class Faults : public ::testing::TestWithParam<Scenario> {};

TEST_P(Faults, SafeArmFinalStatusNoStaleActionRecovery) {
  const Scenario& s = GetParam();
  testing::TestDomain domain;
  const auto r = fault_matrix::run(
      s, domain.id(),
      {ARMSTACK_BIN_DIR, ARMSTACK_SOURCE_DIR,
       std::filesystem::path(ARMSTACK_TEST_OUTPUT_DIR) / "logs" / "faults" / s.name()});
  ASSERT_TRUE(r.setup_error.empty()) << r.setup_error << "\n" << r.log;
  const auto print = [&](const char* what, const std::optional<double>& v, double bound) {
    if (v) std::printf("%s: %s %.0f ms (bound %.0f ms)\n", s.name().c_str(), what, *v, bound);
    if (v) RecordProperty(what, std::to_string(*v));
  };
  if (s.goal_continues) {
    // Off the control path: the move goes on and succeeds.
    ASSERT_TRUE(r.status_ms) << "the client never ended\n" << r.log;
    EXPECT_EQ(r.client_exit, 0) << r.final_text;
    EXPECT_EQ(r.final_state, "succeeded") << r.final_text;
    EXPECT_TRUE(r.recording_error.empty()) << r.recording_error << "\n" << r.log;
    if (s.fault == Fault::kill) {
      ASSERT_TRUE(r.recording_lost_ms) << r.log;
      print("recording_lost_ms", r.recording_lost_ms, fault_matrix::recording_loss_bound_ms());
      EXPECT_LT(*r.recording_lost_ms, fault_matrix::recording_loss_bound_ms());
      EXPECT_TRUE(r.restart_ms) << r.log;
    }
    EXPECT_TRUE(r.next_goal_ok) << r.next_goal_output << "\n" << r.log;
    return;
  }
  // The whole process holds the simulated arm too: nothing is left to watch.
  if (s.deployment != "all_in_one") {
    ASSERT_TRUE(r.safe_ms) << "not every joint braked or held\n" << r.log;
    print("safe_ms", r.safe_ms, fault_matrix::safe_bound_ms(s));
    EXPECT_LT(*r.safe_ms, fault_matrix::safe_bound_ms(s));
  }
  if (s.moment != Moment::idle) {
    ASSERT_TRUE(r.status_ms) << "the client never ended\n" << r.log;
    print("status_ms", r.status_ms, fault_matrix::status_bound_ms(s));
    EXPECT_EQ(r.client_exit, 3) << r.final_text;
    EXPECT_EQ(r.final_state, "aborted") << r.final_text;
    EXPECT_EQ(r.final_reason, "stage_lost") << r.final_text;
    EXPECT_NE(r.final_text.find(s.lost), std::string::npos) << r.final_text;
    EXPECT_LT(*r.status_ms, fault_matrix::status_bound_ms(s));
    EXPECT_FALSE(r.stale_success) << "the faulted goal succeeded after its fault";
  }
  if (s.fault == Fault::freeze) {
    EXPECT_LT(r.moved_after_resume_rad, 0.02) << "the arm moved after the resume";
  }
  if (s.fault == Fault::crash_loop) {
    EXPECT_TRUE(r.gave_up) << r.log;
    EXPECT_FALSE(r.next_goal_ok) << r.next_goal_output;
    EXPECT_NE(r.next_goal_output.find("no ready planner"), std::string::npos) << r.next_goal_output;
    // Why: what the planner waits for, or that there is no planner at all.
    EXPECT_NE(r.next_goal_output.find(s.target == "planner" ? "no planner seen" : "waiting for"),
              std::string::npos)
        << r.next_goal_output;
    return;
  }
  if (s.fault == Fault::kill) {
    EXPECT_TRUE(r.restart_ms) << r.log;
    print("restart_ms", r.restart_ms, 0);
  }
  EXPECT_TRUE(r.next_goal_ok) << r.next_goal_output << "\n" << r.log;
}

// Every scenario but the per-joint ones (see tests/integration/CMakeLists.txt).
std::vector<Scenario> scenarios() {
  std::vector<Scenario> out;
  for (const auto& s : fault_matrix::standard_matrix()) {
    if (s.deployment != "per_joint") out.push_back(s);
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Matrix, Faults, ::testing::ValuesIn(scenarios()),
                         [](const ::testing::TestParamInfo<Scenario>& param) {
                           return param.param.name();
                         });

}  // namespace
}  // namespace armstack
