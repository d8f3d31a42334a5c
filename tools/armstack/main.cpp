// armstack: the command line of the stack.
#include <CLI/CLI.hpp>
#include <iostream>
#include <map>

#include "armstack/config/error.hpp"
#include "armstack/dds/error.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app("armstack: drive robot arms over DDS");
  app.require_subcommand(1);
  std::map<CLI::App*, armstack::cli::Run> runs;
  auto add = [&](const char* name, const char* description, auto factory) {
    CLI::App* sub = app.add_subcommand(name, description);
    runs[sub] = factory(*sub);
  };
  add("goal", "send a goal pose and optionally follow it to the end",
      armstack::cli::add_goal_command);
  add("cancel", "stop the active goal or program with a controlled stop",
      armstack::cli::add_cancel_command);
  add("program", "robot programs (teach-style point lists)", armstack::cli::add_program_command);
  add("launch", "start a deployment's processes, watch and restart them",
      armstack::cli::add_launch_command);
  add("status", "the live services of a robot, from their health topic",
      armstack::cli::add_status_command);
  add("deploy", "deployment tools (emit a host's DDS config and systemd units)",
      armstack::cli::add_deploy_command);
  add("ik", "inverse kinematics: every solution of a target", armstack::cli::add_ik_command);
  add("fk", "forward kinematics of a joint configuration", armstack::cli::add_fk_command);
  add("urdf", "the robot as URDF, from its config (for rviz2 and other ROS 2 tools)",
      armstack::cli::add_urdf_command);
  add("plot", "SVG figures and index.html of a control log", armstack::cli::add_plot_command);
  add("record", "record DDS topics to an MCAP file", armstack::cli::add_record_command);
  add("log", "MCAP recordings: info, echo, export, recover", armstack::cli::add_log_command);
  add("replay", "republish a recorded MCAP log on DDS with its timing",
      armstack::cli::add_replay_command);
  add("topic", "live topics: list, echo, hz", armstack::cli::add_topic_command);
  add("foxglove", "every topic live in Foxglove (a Foxglove WebSocket server)",
      armstack::cli::add_foxglove_command);
  add("accuracy", "ISO 9283 positioning test (AP, RP)", armstack::cli::add_accuracy_command);
  add("security", "DDS-Security keystores: init, check, config",
      armstack::cli::add_security_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runs) {
      if (*sub) return run();
    }
  } catch (const CLI::ValidationError& e) {
    std::cerr << "armstack: " << e.what() << "\n";
  } catch (const armstack::config::ConfigError& e) {
    std::cerr << "armstack: bad configuration:\n" << e.what() << "\n";
  } catch (const armstack::dds::Error& e) {
    std::cerr << "armstack: DDS error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "armstack: " << e.what() << "\n";
  }
  return armstack::cli::kFailure;
}
