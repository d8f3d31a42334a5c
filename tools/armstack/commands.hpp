#pragma once
// Subcommands of the armstack command line. Each registers its options on
// the app and returns the function that runs it (returning the exit code).
#include <CLI/CLI.hpp>
#include <functional>

namespace armstack::cli {

using Run = std::function<int()>;

// Exit codes shared by every subcommand (documented in the README).
enum ExitCode : int {
  kOk = 0,
  kFailure = 1,   // bad input, config or runtime error
  kRejected = 2,  // goal rejected
  kAborted = 3,   // goal aborted or preempted
  kTimeout = 4,   // nothing ready, or no answer in time
};

Run add_goal_command(CLI::App& app);
Run add_ik_command(CLI::App& app);
Run add_fk_command(CLI::App& app);
Run add_urdf_command(CLI::App& app);
Run add_cancel_command(CLI::App& app);
Run add_program_command(CLI::App& app);
Run add_launch_command(CLI::App& app);
Run add_status_command(CLI::App& app);
Run add_deploy_command(CLI::App& app);
Run add_plot_command(CLI::App& app);
Run add_record_command(CLI::App& app);
Run add_log_command(CLI::App& app);
Run add_replay_command(CLI::App& app);
Run add_topic_command(CLI::App& app);
Run add_accuracy_command(CLI::App& app);
Run add_security_command(CLI::App& app);
Run add_foxglove_command(CLI::App& app);

}  // namespace armstack::cli
