#pragma once
// What the replay and ecosystem tests share: an MCAP log made from real DDS
// samples (compiled writers, raw bytes from dds_takecdr, schema from the
// writer's own type information), written with libs/log following the
// recording contract, and receivers of the compiled types that keep the raw
// bytes, source timestamps and arrival times.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/dyntype/typeobject.hpp"
#include "armstack/log/mcap_writer.hpp"

namespace armstack::testing {

struct RecordedMessage {
  std::string topic;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::vector<uint8_t> bytes;
};

struct RecordedLog {
  std::vector<RecordedMessage> messages;       // in log_time order
  std::map<std::string, std::string> type_of;  // topic -> DDS type name
  std::vector<RecordedMessage> of(const std::string& topic) const {
    std::vector<RecordedMessage> out;
    for (const auto& m : messages) {
      if (m.topic == topic) out.push_back(m);
    }
    return out;
  }
};

inline std::vector<uint8_t> serdata_bytes(ddsi_serdata* d) {
  std::vector<uint8_t> bytes(ddsi_serdata_size(d));
  ddsi_serdata_to_ser(d, 0, bytes.size(), bytes.data());
  return bytes;
}

// Takes every raw sample of `reader` (valid data only).
template <class Fn>
void take_cdr(dds_entity_t reader, Fn&& fn) {
  for (;;) {
    ddsi_serdata* data[32] = {};
    dds_sample_info_t infos[32];
    const dds_return_t n = dds_takecdr(reader, data, 32, infos, DDS_ANY_STATE);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) fn(serdata_bytes(data[i]), infos[i]);
      ddsi_serdata_unref(data[i]);
    }
    if (n < 32) return;
  }
}

inline const char* kJointState = "arm3r/joint_state";
inline const char* kGoalStatus = "arm3r/goal_status";
inline const char* kTrajectory = "arm3r/joint_trajectory";

// Writes `ticks` ticks of samples on `domain` through compiled writers and
// captures them raw on the same participant. The log_times follow a fixed
// schedule (ticks 1, 2 and 5 ms apart in turn; 3 joint states per tick 20 µs
// apart; a goal status every 50 ticks, a trajectory every 40 ticks with
// sequences of 1..7 points), so the replay timing has a known reference;
// publish_time is each sample's real source timestamp.
RecordedLog make_log(uint32_t domain, int ticks, const std::string& mcap_path);

// Receivers of the three topics (optionally under another prefix) with the
// compiled types; a thread takes raw samples as they arrive.
class Receivers {
 public:
  struct Sample {
    std::vector<uint8_t> bytes;
    int64_t source_time = 0;
    int64_t arrival_ns = 0;  // steady clock
  };
  Receivers(uint32_t domain, const std::string& prefix = "arm3r/");
  ~Receivers();
  std::vector<Sample> of(const std::string& topic_suffix) const;
  size_t total() const;
  // Waits until `count` samples arrived in total, then `quiet` with no new one.
  bool wait_for(size_t count, std::chrono::milliseconds timeout) const;
  const dds::Participant& participant() const { return *participant_; }

 private:
  std::string prefix_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<armstack_JointState>> joint_state_;
  std::unique_ptr<dds::Reader<armstack_GoalStatus>> goal_status_;
  std::unique_ptr<dds::Reader<armstack_JointTrajectory>> trajectory_;
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<Sample>> samples_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace armstack::testing
