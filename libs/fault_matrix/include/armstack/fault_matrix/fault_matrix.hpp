#pragma once
// The fault matrix: one process of a supervised deployment killed (SIGKILL),
// frozen (SIGSTOP for 2 s, then SIGCONT) or crashing until the restart
// limit, while the arm is idle, mid-LIN move or mid-program; measured from
// the bus and from the client that waits for the goal. The integration tests
// assert on the results, bench_faults prints them.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace armstack::fault_matrix {

enum class Fault { kill, freeze, crash_loop };
enum class Moment { idle, lin_move, program };

struct Scenario {
  std::string deployment;  // deploy/<deployment>.pbtxt, robot arm3r
  std::string target;      // the supervisor's process name
  Fault fault = Fault::kill;
  Moment moment = Moment::lin_move;
  std::string lost;  // words the final status must contain (the lost stage)
  // The watchdog that makes the arm safe after this fault: the drivers'
  // command timeout, the controller's state timeout or the stage timeout.
  std::chrono::milliseconds detect{0};
  // A process off the control path (the logger): the goal goes on and
  // succeeds, the arm is never made safe because nothing failed for it.
  bool goal_continues = false;
  [[nodiscard]] std::string name() const;
};

struct Result {
  std::string setup_error;  // set when the scenario could not be run at all
  // Fault to every joint braked or commanded at a resting reference.
  std::optional<double> safe_ms;
  // Fault to the first terminal status of the faulted goal on the bus.
  std::optional<double> detect_ms;
  // Fault to the client's exit (`goal --wait` / `program run --wait`).
  std::optional<double> status_ms;
  int client_exit = -1;
  std::string final_state, final_reason, final_stage, final_text;
  // Fault to the process running and ready again (kill, crash loop).
  std::optional<double> restart_ms;
  bool gave_up = false;               // crash loop: the supervisor stopped restarting
  bool stale_success = false;         // the faulted goal succeeded after its fault
  double moved_after_resume_rad = 0;  // freeze: largest joint motion after SIGCONT
  bool next_goal_ok = false;
  // Logger scenarios: the recordings after the restart (files in order),
  // and the time between the fault and the newest message the killed
  // logger's file still holds once recovered (its open chunk is lost).
  std::vector<std::string> recordings;
  std::optional<double> recording_lost_ms;
  std::string recording_error;
  std::string next_goal_output;
  std::string log;  // the supervisor's and its children's output
};

struct Paths {
  std::filesystem::path bin_dir;     // armstack and the services
  std::filesystem::path source_dir;  // deploy/ is found here
  std::filesystem::path work_dir;    // logs of this scenario
};

// Runs one scenario on `domain` (a domain no one else uses).
Result run(const Scenario& scenario, uint32_t domain, const Paths& paths);

// The scenarios the tests and the benchmark run, and their expectations.
std::vector<Scenario> standard_matrix();

// The resting-reference / braked bound for `scenario`: twice its watchdog.
[[nodiscard]] double safe_bound_ms(const Scenario& scenario);
// The final-status bound: twice the stage timeout (four when the whole
// deployment dies) plus a busy host's margin.
[[nodiscard]] double status_bound_ms(const Scenario& scenario);
// What a killed logger may lose: its open chunk, finished at least every
// flush interval (500 ms), plus a busy host's margin.
[[nodiscard]] double recording_loss_bound_ms();

}  // namespace armstack::fault_matrix
