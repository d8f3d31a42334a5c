#pragma once
// What every service is: a class that runs until asked to stop, given a
// participant and a robot config. It never owns main, so the same class
// runs in its own executable or next to others in one process.
#include <spdlog/fmt/fmt.h>
#include <spdlog/logger.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "armstack/config/robot.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/realtime.hpp"
#include "armstack/runtime/stop.hpp"

namespace armstack::runtime {

enum class ServiceState { starting, ready, degraded, stopping };
std::string_view to_string(ServiceState state);

// Thread-safe health of one service, published by the host at 10 Hz.
class HealthStatus {
 public:
  struct Snapshot {
    ServiceState state = ServiceState::starting;
    std::string detail;
    LoopStatistics loop;
  };
  // Returns true when the state changed (for logging transitions once).
  bool set(ServiceState state, std::string detail = {});
  // Ready when `waiting_for` is empty, else starting with it as the detail;
  // logs each change once.
  void report_readiness(const std::string& waiting_for, spdlog::logger& log);
  void set_loop(const LoopStatistics& loop);
  [[nodiscard]] Snapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  Snapshot snapshot_;
};

struct ServiceContext {
  const dds::Participant& participant;
  const config::RobotConfig& robot;
  std::shared_ptr<spdlog::logger> log;
  std::vector<uint32_t> joints;  // joints this instance serves (controller, driver); all by default
  RealtimeMode realtime = RealtimeMode::best_effort;  // for fixed-rate loop threads
  std::string control_log;  // controller: CSV log of every tick to this file (empty: none)
};

class Service {
 public:
  virtual ~Service() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  // Runs until stop is requested; throws on a fatal error.
  virtual void run(const StopSource& stop) = 0;
  HealthStatus& health() { return health_; }

 protected:
  HealthStatus health_;
};

}  // namespace armstack::runtime
