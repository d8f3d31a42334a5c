#include "armstack/services/logger.hpp"

#include <ctime>
#include <filesystem>

#include "armstack/recording/recorder.hpp"

namespace armstack::services {

Logger::Logger(const runtime::ServiceContext& context, LoggerOptions options)
    : participant_(context.participant),
      robot_(context.robot.name()),
      log_(context.log),
      options_(std::move(options)) {}

void Logger::run(const runtime::StopSource& stop) {
  std::filesystem::create_directories(options_.record_dir);
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  recording::RecorderOptions ro;
  // A logger restarted within the same second must not replace its
  // predecessor's file: number on. (A split numbers on by itself.)
  const auto name = [&](int n) {
    const std::string suffix = n == 1 ? "" : "-" + std::to_string(n);
    return (std::filesystem::path(options_.record_dir) / (robot_ + "_" + stamp + suffix + ".mcap"))
        .string();
  };
  const bool split = options_.split_size_mb > 0 || options_.split_duration_s > 0;
  int n = 1;
  while (!split && std::filesystem::exists(name(n))) ++n;
  ro.output = name(n);
  ro.include = options_.topics.empty() ? robot_ + "/.*" : options_.topics;
  ro.writer.compression = options_.compression;
  ro.exclude = options_.exclude;
  ro.split_size_bytes = static_cast<uint64_t>(options_.split_size_mb * 1e6);
  ro.split_duration =
      std::chrono::nanoseconds(static_cast<int64_t>(options_.split_duration_s * 1e9));
  ro.info = {{"robot", robot_}, {"service", "logger"}};
  auto log = log_;
  ro.on_topic = [log](const std::string& topic, const std::string& type) {
    log->info("recording {} ({})", topic, type);
  };
  recording::Recorder recorder(participant_, ro);
  log_->info("writing {}", recorder.files().back());
  while (!stop.wait_for(std::chrono::milliseconds(100))) {
    const auto losses = recorder.losses();
    health_.set(
        losses.total() == 0 ? runtime::ServiceState::ready : runtime::ServiceState::degraded,
        recorder.stats().current_file + ": " + losses.one_line());
  }
  health_.set(runtime::ServiceState::stopping, "closing the recording");
  recorder.stop();
  const auto losses = recorder.losses();
  log_->info("recorded {} messages into {} file(s); {}", recorder.stats().written,
             recorder.files().size(), losses.one_line());
}

}  // namespace armstack::services
