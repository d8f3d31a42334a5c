#pragma once
// The logger service: records the domain's topics (by default the robot's,
// "<robot>/.*") to <record_dir>/<robot>_<UTC time>.mcap with a Recorder,
// and reports its losses in its health detail.
#include <string>

#include "armstack/log/mcap_writer.hpp"
#include "armstack/runtime/service.hpp"

namespace armstack::services {

struct LoggerOptions {
  std::string record_dir = ".";
  std::string topics;  // regex; empty: "<robot>/.*"
  std::string exclude;
  double split_size_mb = 0;
  double split_duration_s = 0;
  log::Compression compression = log::Compression::lz4;
};

class Logger : public runtime::Service {
 public:
  Logger(const runtime::ServiceContext& context, LoggerOptions options);
  [[nodiscard]] std::string_view name() const override { return "logger"; }
  void run(const runtime::StopSource& stop) override;

 private:
  const dds::Participant& participant_;
  std::string robot_;
  std::shared_ptr<spdlog::logger> log_;
  LoggerOptions options_;
};

}  // namespace armstack::services
