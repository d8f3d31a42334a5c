// Stability through host stalls: the LIN move, the pick-and-place program and
// the five-bar's paper move, with stalls injected (ARMSTACK_INJECT_STALLS)
// into the motor driver's loop, the controller's, or both. A stall freezes
// the loop's thread exactly as a host that deschedules it would, so this is
// what a busy or idle-parked VM does to the stack, made reproducible.
//
// The driver sim integrates the time that really passed and the controller
// compares each state with the reference at the instant it describes, so a
// stall of T costs the arm only what it does open-loop in T under the last
// command: measured on the 2-core development VM, the largest Cartesian
// tracking error stayed below 0.2 mm for 5-20 ms stalls three times a second
// (0.03 mm without injected stalls). The bounds below keep a 2-3x margin for
// what the host adds on top; an unstable loop (the arm swinging) is far
// beyond them.
//
// A loop frozen past its watchdog is another matter: the drivers brake, and
// the controller aborts the goal and holds where the arm is (tested last).
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "control_chain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

enum class Scenario { lin, pick_and_place, fivebar };
enum class Stalled { none, driver, controller, both };

struct StallCase {
  Scenario scenario;
  Stalled stalled;
  int min_ms = 5;  // stalls of min_ms..max_ms, three times a second
  int max_ms = 20;
};

// What ctest shows for each case, instead of the struct's bytes.
void PrintTo(const StallCase& c, std::ostream* out) {
  const char* stalled[] = {"none", "driver", "controller", "both"};
  *out << stalled[static_cast<int>(c.stalled)] << " stalled";
  if (c.stalled != Stalled::none) *out << ", " << c.min_ms << "-" << c.max_ms << " ms";
}

std::string case_name(const ::testing::TestParamInfo<StallCase>& info) {
  const char* scenario[] = {"Lin", "PickAndPlace", "FiveBar"};
  const char* stalled[] = {"None", "Driver", "Controller", "Both"};
  const StallCase& c = info.param;
  std::string name = std::string(scenario[static_cast<int>(c.scenario)]) + "_Stalled" +
                     stalled[static_cast<int>(c.stalled)];
  if (c.stalled != Stalled::none) {
    name += "_" + std::to_string(c.min_ms) + "to" + std::to_string(c.max_ms) + "ms";
  }
  return name;
}

// The bounds for stalls of up to `max_stall_ms` (see the top of this file):
// each scenario's own error without stalls (measured on the 2-core VM: LIN
// 0.03 mm largest, 0.02 mm RMS; pick-and-place, whose PTP moves run at the
// joints' limits, 0.28 / 0.10 mm; five-bar 0.01 / 0.0002 mm) with a 2-3x
// margin, plus 10 um (largest) and 5 um (RMS) per millisecond of the longest
// stall. Swinging, or a catch-up after lost time, is millimetres.
double largest_error_bound_m(Scenario s, int max_stall_ms) {
  return (s == Scenario::pick_and_place ? 0.8e-3 : 0.3e-3) + 0.01e-3 * max_stall_ms;
}
double rms_error_bound_m(Scenario s, int max_stall_ms) {
  return (s == Scenario::pick_and_place ? 0.25e-3 : 0.1e-3) + 0.005e-3 * max_stall_ms;
}

// "N injected stalls (X ms in all)" from a service's final loop statistics.
std::pair<int, double> injected_stalls(const std::string& log) {
  static const std::regex pattern(R"((\d+) injected stalls \(([0-9.]+) ms in all\))");
  std::smatch m;
  if (!std::regex_search(log, m, pattern)) return {0, 0.0};
  return {std::stoi(m[1].str()), std::stod(m[2].str())};
}

class Stalls : public testing::ControlChainTest, public ::testing::WithParamInterface<StallCase> {};

TEST_P(Stalls, TrackingStaysWithinItsBoundAndEveryGoalSucceeds) {
  const StallCase c = GetParam();
  const std::string length = std::to_string(c.min_ms) + "-" + std::to_string(c.max_ms) + "ms@3hz";
  std::string rule;
  if (c.stalled == Stalled::driver || c.stalled == Stalled::both) {
    rule = "motor_driver:" + length + "/seed=11";
  }
  if (c.stalled == Stalled::controller || c.stalled == Stalled::both) {
    rule += std::string(rule.empty() ? "" : ",") + "controller:" + length + "/seed=12";
  }
  const bool fivebar = c.scenario == Scenario::fivebar;
  // An empty rule also keeps a stall rule of the caller's environment out.
  start(fivebar ? "fivebar.pbtxt" : "arm3r.pbtxt", {{"ARMSTACK_INJECT_STALLS", rule}},
        c.scenario == Scenario::pick_and_place);

  std::vector<std::vector<std::string>> commands;
  switch (c.scenario) {
    case Scenario::lin:
      commands.push_back({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "2.0"});
      break;
    case Scenario::pick_and_place:
      commands.push_back(
          {"program", "run", testing::source_path("deploy/programs/pick_and_place.pbtxt")});
      break;
    case Scenario::fivebar:  // to A, then the paper's A -> B in 5 s
      commands.push_back({"goal", "--xyz", "0.0", "0.25", "0", "--duration", "1.0"});
      commands.push_back({"goal", "--xyz", "0.04", "0.29", "0", "--duration", "5.0"});
      break;
  }
  for (auto command : commands) {
    command.insert(command.end(), {"--wait", "--json"});
    const auto r = cli(command);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
    const json result = json::parse(r.out.substr(r.out.rfind('{')));
    EXPECT_EQ(result["state"], "succeeded") << r.out;
  }
  // Stopping flushes the control log and prints the loops' statistics.
  ASSERT_EQ(chain_->stop_process(kController), 0) << chain_->output(kController);
  ASSERT_EQ(chain_->stop_process(kDriver), 0) << chain_->output(kDriver);
  const auto [driver_stalls, driver_ms] = injected_stalls(chain_->output(kDriver));
  const auto [controller_stalls, controller_ms] = injected_stalls(chain_->output(kController));
  if (c.stalled == Stalled::driver || c.stalled == Stalled::both) {
    EXPECT_GT(driver_stalls, 2) << "driver: too few stalls";
  }
  if (c.stalled == Stalled::controller || c.stalled == Stalled::both) {
    EXPECT_GT(controller_stalls, 2) << "controller: too few stalls";
  }
  const testing::TrackingError e = tracking_error();
  std::printf(
      "%s: %d driver stalls (%.0f ms), %d controller stalls (%.0f ms); tracking RMS %.4f mm, "
      "largest %.4f mm over %d ticks\n",
      case_name({c, 0}).c_str(), driver_stalls, driver_ms, controller_stalls, controller_ms,
      e.rms_m * 1e3, e.max_m * 1e3, e.rows);
  RecordProperty("rms_tracking_error_mm", std::to_string(e.rms_m * 1e3));
  RecordProperty("max_tracking_error_mm", std::to_string(e.max_m * 1e3));
  const int longest = c.stalled == Stalled::none ? 0 : c.max_ms;
  EXPECT_LT(e.rms_m, rms_error_bound_m(c.scenario, longest)) << "stalls up to " << longest << " ms";
  EXPECT_LT(e.max_m, largest_error_bound_m(c.scenario, longest))
      << "stalls up to " << longest << " ms";
}

INSTANTIATE_TEST_SUITE_P(Injected, Stalls,
                         ::testing::Values(StallCase{Scenario::lin, Stalled::none},
                                           StallCase{Scenario::lin, Stalled::driver},
                                           StallCase{Scenario::lin, Stalled::controller},
                                           StallCase{Scenario::lin, Stalled::both},
                                           StallCase{Scenario::lin, Stalled::both, 30, 60},
                                           StallCase{Scenario::pick_and_place, Stalled::none},
                                           StallCase{Scenario::pick_and_place, Stalled::driver},
                                           StallCase{Scenario::pick_and_place, Stalled::controller},
                                           StallCase{Scenario::pick_and_place, Stalled::both},
                                           StallCase{Scenario::fivebar, Stalled::none},
                                           StallCase{Scenario::fivebar, Stalled::driver},
                                           StallCase{Scenario::fivebar, Stalled::controller},
                                           StallCase{Scenario::fivebar, Stalled::both}),
                         case_name);

class StallPastTheWatchdog : public testing::ControlChainTest {};

// Frozen longer than the drivers' command timeout (command_timeout_s 0.1 s),
// the controller has lost the arm: the drivers brake on their own, and once
// it runs again it aborts the goal, holds where the arm is, and the next goal
// succeeds.
TEST_F(StallPastTheWatchdog, ControllerAbortsHoldsAndRecovers) {
  start("arm3r.pbtxt");
  auto r = cli({"goal", "--xyz", "0.35", "0.25", "0.55", "--duration", "3.0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  const uint64_t id = json::parse(r.out)["goal_id"];
  ASSERT_EQ(wait_status(id, armstack_GOAL_EXECUTING, 5s), armstack_GOAL_EXECUTING) << logs();
  std::this_thread::sleep_for(800ms);  // mid-move
  chain_->signal(kController, SIGSTOP);
  EXPECT_TRUE(wait_braked(true, 5s)) << "the drivers did not brake";
  std::this_thread::sleep_for(200ms);  // well past the watchdogs
  chain_->signal(kController, SIGCONT);
  std::string text;
  EXPECT_EQ(wait_status(id, armstack_GOAL_ABORTED, 5s, &text), armstack_GOAL_ABORTED) << logs();
  EXPECT_NE(text.find("the controller was frozen for"), std::string::npos) << text;
  EXPECT_TRUE(wait_braked(false, 5s)) << "the arm is not held again";
  r = cli({"goal", "--xyz", "0.3", "0.2", "0.6", "--duration", "1.0", "--wait", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << logs();
  EXPECT_LT(json::parse(r.out)["error_mm"].get<double>(), 1.0) << r.out;
}

}  // namespace
}  // namespace armstack
