// armstack record: every matching DDS topic of a domain into an MCAP file.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "armstack/log/error.hpp"
#include "armstack/recording/recorder.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/stop.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {
namespace {

std::string own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line;
  for (char c : all) line += c == '\0' ? ' ' : c;
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Run add_record_command(CLI::App& app) {
  struct Options {
    std::string output;
    std::string topics;
    std::string exclude;
    uint32_t domain = 0;
    std::string dds_config;
    std::string robot;
    std::string deployment;
    double duration = 0;
    double split_size_mb = 0;
    double split_duration = 0;
    std::string compression = "lz4";
    bool quiet = false;
    bool force = false;
    SecurityOptions security;
  };
  auto o = std::make_shared<Options>();
  if (const char* env = std::getenv("ARMSTACK_DOMAIN")) {
    o->domain = static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
  }
  app.add_option("-o,--output", o->output, "MCAP file to write")->required();
  app.add_option("--topics", o->topics, "record topics matching this regex (default: all)");
  app.add_option("--exclude", o->exclude, "skip topics matching this regex");
  app.add_option("--domain", o->domain, "DDS domain id (default: $ARMSTACK_DOMAIN or 0)")
      ->check(CLI::Range(0u, 232u));
  app.add_option("--dds-config", o->dds_config,
                 "Cyclone DDS XML config (default: built-in loopback config)")
      ->check(CLI::ExistingFile);
  app.add_option("--robot", o->robot,
                 "robot name or config: stored in the file, health published on <robot>/health");
  app.add_option("--deployment", o->deployment, "deployment file, stored in the file");
  app.add_option("--duration", o->duration, "stop after S seconds (default: until SIGINT/SIGTERM)")
      ->check(non_negative());
  app.add_option("--split-size", o->split_size_mb, "start a new file every MB megabytes")
      ->check(non_negative());
  app.add_option("--split-duration", o->split_duration, "start a new file every S seconds")
      ->check(non_negative());
  app.add_option("--compression", o->compression,
                 "chunk compression: lz4 (default: the least CPU), zstd (smaller files) or none")
      ->check(CLI::IsMember({"lz4", "zstd", "none"}));
  app.add_flag("-q,--quiet", o->quiet, "print only the summary at exit");
  app.add_flag("--force", o->force,
               "replace the output file if it exists (a split never replaces: it numbers on)");
  add_security_options(app, o->security);
  return [o]() -> int {
    runtime::StopSource stop;
    // Before the participant: Cyclone's threads inherit the blocked signals.
    runtime::SignalStopper signals(stop);
    recording::RecorderOptions ro;
    ro.output = o->output;
    ro.overwrite = o->force;
    const bool split = o->split_size_mb > 0 || o->split_duration > 0;
    if (!split && !o->force && std::filesystem::exists(o->output)) {
      std::cerr << "armstack record: " << o->output
                << " exists; give --force to replace it, or another -o\n";
      return kFailure;
    }
    ro.include = o->topics;
    ro.exclude = o->exclude;
    ro.writer.compression = *log::compression_named(o->compression);
    ro.split_size_bytes = static_cast<uint64_t>(o->split_size_mb * 1e6);
    ro.split_duration = std::chrono::nanoseconds(static_cast<int64_t>(o->split_duration * 1e9));
    ro.info["command_line"] = own_command_line();
    ro.info["domain"] = std::to_string(o->domain);
    std::optional<config::RobotConfig> robot;
    std::string robot_name;
    if (!o->robot.empty()) {
      robot = find_robot_config(o->robot);
      robot_name = robot ? robot->name() : o->robot;
      ro.info["robot"] = robot_name;
      if (robot) ro.info["robot_config"] = read_text(config::find_robot(o->robot));
    }
    if (!o->deployment.empty()) {
      ro.info["deployment"] = o->deployment;
      ro.info["deployment_config"] = read_text(o->deployment);
    }
    if (!o->quiet) {
      ro.on_topic = [](const std::string& topic, const std::string& type) {
        std::cerr << "record: " << topic << " (" << type << ")\n";
      };
    }
    const BusOptions bus{o->robot, o->domain, o->dds_config, o->security};
    auto participant = make_participant(bus, launch::kRecorder);
    std::unique_ptr<recording::Recorder> recorder;
    try {
      recorder = std::make_unique<recording::Recorder>(*participant, ro);
    } catch (const log::LogError& e) {
      std::cerr << "armstack record: " << e.what() << "\n";
      return kFailure;
    }
    std::unique_ptr<runtime::HealthPublisher> health;
    if (!robot_name.empty() && participant->identity() == launch::kRecorder) {
      // The recorder identity reads everything and writes nothing.
      if (!o->quiet)
        std::cerr << "record: no health published (identity recorder writes nothing)\n";
    } else if (!robot_name.empty()) {
      health = std::make_unique<runtime::HealthPublisher>(*participant, robot_name);
    }
    if (!o->quiet) std::cerr << "record: writing " << recorder->files().back() << "\n";
    const auto start = std::chrono::steady_clock::now();
    const auto limit = std::chrono::duration<double>(o->duration);
    while (!stop.wait_for(std::chrono::milliseconds(100))) {
      if (o->duration > 0 && std::chrono::steady_clock::now() - start >= limit) break;
      if (health) {
        runtime::HealthStatus::Snapshot snap;
        const auto losses = recorder->losses();
        snap.state =
            losses.total() == 0 ? runtime::ServiceState::ready : runtime::ServiceState::degraded;
        snap.detail = "recording " + recorder->stats().current_file + ": " + losses.one_line();
        health->publish("recorder", snap);
      }
    }
    recorder->stop();
    const auto stats = recorder->stats();
    const auto losses = recorder->losses();
    std::cerr << "record: " << stats.written << " messages on " << stats.topics << " topics, "
              << stats.bytes_written << " bytes in " << stats.files << " file(s)";
    for (const auto& f : recorder->files()) std::cerr << " " << f;
    std::cerr << "\nrecord: " << losses.describe();
    return stats.disk_errors > 0 ? kFailure : kOk;
  };
}

}  // namespace armstack::cli
