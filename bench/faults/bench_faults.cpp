// bench_faults: every scenario of the fault matrix (libs/fault_matrix) run
// once against its deployment on a private domain. Per scenario: detect_ms
// (fault to the first aborted status of the faulted goal), safe_ms (fault to
// every joint braked or commanded to a resting reference) beside its bound
// (twice the watchdog that detects the fault), final_status and status_ms
// (fault to the client's exit), restart_ms (fault to the process ready
// again) and next_goal_ok.
//
// Usage: bench_faults [--json] [--filter SUBSTRING] [--domain D]
#include <CLI/CLI.hpp>
#include <cstdio>

#include "armstack/bench/support.hpp"
#include "armstack/fault_matrix/fault_matrix.hpp"

namespace {

using armstack::bench::Json;
namespace fm = armstack::fault_matrix;

Json optional_number(const std::optional<double>& v) {
  return v ? armstack::bench::number(*v, 10.0) : Json();
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app("the fault matrix, measured");
  bool json = false;
  std::string filter;
  std::optional<uint32_t> domain;
  app.add_flag("--json", json, "print one JSON object");
  app.add_option("--filter", filter, "run the scenarios whose name contains this");
  app.add_option("--domain", domain, "DDS domain (default: a free one)")
      ->check(CLI::Range(0u, 230u));
  CLI11_PARSE(app, argc, argv);
  const auto paths = armstack::bench::find_paths();
  armstack::runtime::DomainClaim claim;
  if (!domain) claim = armstack::runtime::DomainClaim::first_free(150, 229);
  const uint32_t d = domain.value_or(claim.id().value_or(0));
  Json out;
  out["method"] =
      "each scenario: its deployment under the supervisor (libs/launch) on a private domain, "
      "a 3 s LIN goal (or pick_and_place) sent with `armstack goal --wait --json`, the fault "
      "1 s into the move (or at the gripper step), the bus watched from this process";
  out["scenarios"] = Json::array();
  bool all_safe_and_final = true;
  for (const auto& s : fm::standard_matrix()) {
    if (!filter.empty() && s.name().find(filter) == std::string::npos) continue;
    const auto r = fm::run(s, d, {paths.bin, paths.source, paths.logs / "faults" / s.name()});
    Json row;
    row["scenario"] = s.name();
    row["setup_error"] = r.setup_error;
    row["detect_ms"] = optional_number(r.detect_ms);
    row["safe_ms"] = optional_number(r.safe_ms);
    row["safe_bound_ms"] = fm::safe_bound_ms(s);
    row["final_status"] =
        r.final_state.empty() ? Json() : Json(r.final_state + "/" + r.final_reason);
    row["final_text"] = r.final_text;
    row["status_ms"] = optional_number(r.status_ms);
    row["status_bound_ms"] = fm::status_bound_ms(s);
    row["restart_ms"] = optional_number(r.restart_ms);
    row["gave_up"] = r.gave_up;
    row["stale_success"] = r.stale_success;
    row["moved_after_resume_rad"] = r.moved_after_resume_rad;
    row["next_goal_ok"] = r.next_goal_ok;
    row["recordings"] = r.recordings;
    row["recording_lost_ms"] = optional_number(r.recording_lost_ms);
    row["recording_error"] = r.recording_error;
    const bool has_client = s.moment != fm::Moment::idle;
    // The logger: nothing to make safe, the goal must succeed, the
    // recording lose no more than the open chunk.
    const bool safe = s.goal_continues || s.deployment == "all_in_one" ||
                      (r.safe_ms && *r.safe_ms < fm::safe_bound_ms(s));
    const bool final =
        s.goal_continues
            ? r.final_state == "succeeded" && r.recording_error.empty() &&
                  (s.fault != fm::Fault::kill ||
                   (r.recording_lost_ms && *r.recording_lost_ms < fm::recording_loss_bound_ms()))
            : !has_client || (r.final_state == "aborted" && r.final_reason == "stage_lost" &&
                              r.status_ms && *r.status_ms < fm::status_bound_ms(s));
    row["safe"] = safe;
    row["final"] = final;
    all_safe_and_final = all_safe_and_final && safe && final && r.setup_error.empty();
    if (!json) {
      std::printf("%-44s detect %7s safe %7s (< %4.0f) status %7s %-20s restart %7s next %s\n",
                  s.name().c_str(), row["detect_ms"].dump().c_str(), row["safe_ms"].dump().c_str(),
                  fm::safe_bound_ms(s), row["status_ms"].dump().c_str(),
                  r.final_state.empty() ? "-" : (r.final_state + "/" + r.final_reason).c_str(),
                  row["restart_ms"].dump().c_str(),
                  r.next_goal_ok                     ? "ok"
                  : s.fault == fm::Fault::crash_loop ? "refused (limit reached)"
                                                     : "FAILED");
      std::fflush(stdout);
    }
    out["scenarios"].push_back(row);
  }
  out["all_safe_and_final"] = all_safe_and_final;
  if (json) std::cout << out.dump(2) << "\n";
  return all_safe_and_final ? 0 : 1;
}

int main(int argc, char** argv) {
  armstack::bench::program_name() = "bench_faults";
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_faults: " << e.what() << "\n";
    return 1;
  }
}
