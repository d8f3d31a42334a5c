#pragma once
// Publishing and following the <robot>/health topic.
#include <chrono>
#include <map>
#include <optional>
#include <string>

#include "armstack/dds/topic.hpp"
#include "armstack/runtime/service.hpp"

namespace armstack::runtime {

class HealthPublisher {
 public:
  HealthPublisher(const dds::Participant& participant, const std::string& robot);
  void publish(const std::string& service, const HealthStatus::Snapshot& snapshot);

 private:
  dds::Writer<armstack_ServiceHealth> writer_;
  uint32_t instance_;
};

// Latest health of every service seen on the topic.
class HealthMonitor {
 public:
  struct Entry {
    std::string service;
    uint32_t instance = 0;
    ServiceState state = ServiceState::starting;
    std::string detail;
    LoopStatistics loop;
    std::chrono::steady_clock::time_point received;
  };
  HealthMonitor(const dds::Participant& participant, const std::string& robot);
  // Takes new samples; call before the queries.
  void update();
  // True when some instance of `service` reported ready within `max_age`.
  [[nodiscard]] bool ready(const std::string& service,
                           std::chrono::milliseconds max_age = std::chrono::milliseconds(1000)) const;
  [[nodiscard]] const std::map<std::pair<std::string, uint32_t>, Entry>& entries() const {
    return entries_;
  }
  [[nodiscard]] dds::Reader<armstack_ServiceHealth>& reader() { return reader_; }

 private:
  dds::Reader<armstack_ServiceHealth> reader_;
  std::map<std::pair<std::string, uint32_t>, Entry> entries_;
};

}  // namespace armstack::runtime
