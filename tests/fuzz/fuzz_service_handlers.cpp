// Every service's sample handlers, fed what a hostile or broken participant
// can put on the bus. The planner, ik, controller, motor driver and gripper
// run in this process on a private domain, as in the all_in_one deployment.
// The first input byte picks a topic they read; the rest is a serialized
// sample (encapsulation header first). It goes through Cyclone's own
// deserializer, exactly as a sample from another process does (malformed
// CDR stops there), and is then published on that topic, so the services'
// handlers see any well-formed sample with any values.
//
// Any crash or sanitizer report in a service is a bug. After a corpus run
// (tests/fuzz/replay_corpus.cpp) every service must still answer and the next
// valid goal must succeed.
#include <dds/ddsi/ddsi_serdata.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "armstack/config/robot.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/runtime/domain_claim.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/service_host.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/controller.hpp"
#include "armstack/services/gripper.hpp"
#include "armstack/services/ik_service.hpp"
#include "armstack/services/motor_driver.hpp"
#include "armstack/services/planner.hpp"
#include "fuzz_serdata.hpp"
#include "fuzz_support.hpp"
#include "service_topics.hpp"

namespace {

using namespace std::chrono_literals;
namespace runtime = armstack::runtime;
namespace dds = armstack::dds;
namespace topics = runtime::topics;

// A topic a service reads, written with serialized samples: a writer of the
// compiled type and that type's sertype (Cyclone 0.10 exports no getter for
// it; a sample taken as serdata carries it).
class RawTopic {
 public:
  virtual ~RawTopic() = default;
  // False when Cyclone's deserializer refuses the bytes.
  virtual bool write(const uint8_t* data, size_t size) = 0;
};

template <class T>
class TypedRawTopic final : public RawTopic {
 public:
  TypedRawTopic(const dds::Participant& participant, const std::string& topic,
                const dds::QosProfile& profile)
      : writer_(participant, topic, profile), reader_(participant, topic, profile) {
    T probe{};
    writer_.write(probe);
    ddsi_serdata* taken =
        armstack::fuzz::take_serdata(reader_.handle(), "fuzz_service_handlers", topic);
    sertype_ = taken->type;
    ddsi_serdata_unref(taken);
  }
  bool write(const uint8_t* data, size_t size) override {
    ddsrt_iovec_t iov{const_cast<uint8_t*>(data), static_cast<ddsrt_iov_len_t>(size)};
    ddsi_serdata* sample = ddsi_serdata_from_ser_iov(sertype_, SDK_DATA, 1, &iov, size);
    if (sample == nullptr) return false;
    sample->statusinfo = 0;
    sample->timestamp.v = dds_time();
    return dds_writecdr(writer_.handle(), sample) == DDS_RETCODE_OK;
  }

 private:
  dds::Writer<T> writer_;
  dds::Reader<T> reader_;
  const ddsi_sertype* sertype_ = nullptr;
};

class Stack {
 public:
  Stack()
      : claim_(runtime::DomainClaim::first_free(1, 230)),
        participant_(dds::DomainOptions{*claim_.id(), {}}),
        robot_(armstack::config::load_robot(armstack::fuzz::source_dir() /
                                            "deploy/robots/arm3r.pbtxt")),
        health_(participant_, robot_.name()) {
    std::vector<uint32_t> joints;
    for (uint32_t j = 0; j < robot_.joint_count(); ++j) joints.push_back(j);
    const runtime::ServiceContext context{participant_,
                                          robot_,
                                          runtime::make_logger("fuzz"),
                                          joints,
                                          runtime::RealtimeMode::best_effort,
                                          {}};
    context.log->set_level(spdlog::level::warn);
    services_.push_back(std::make_unique<armstack::services::MotorDriver>(context));
    services_.push_back(std::make_unique<armstack::services::Controller>(context));
    services_.push_back(std::make_unique<armstack::services::IkService>(context));
    services_.push_back(std::make_unique<armstack::services::Planner>(context));
    services_.push_back(std::make_unique<armstack::services::Gripper>(context));
    for (auto& s : services_) {
      threads_.emplace_back([this, s = s.get()] {
        try {
          s->run(stop_);
        } catch (const std::exception& e) {
          armstack::fuzz::bug("fuzz_service_handlers",
                              std::string(s->name()) + " failed: " + e.what());
        }
      });
    }
    threads_.emplace_back([this] {
      while (!stop_.wait_for(100ms)) {
        for (auto& s : services_) health_.publish(std::string(s->name()), s->health().snapshot());
      }
    });
    // Inputs are fed to a running stack, not to one still starting.
    const auto ready_deadline = std::chrono::steady_clock::now() + 20s;
    while (!all_ready()) {
      if (std::chrono::steady_clock::now() > ready_deadline) {
        std::string states;
        for (auto& s : services_) {
          const auto h = s->health().snapshot();
          states += std::string("\n  ") + std::string(s->name()) + ": " +
                    std::string(runtime::to_string(h.state)) + " " + h.detail;
        }
        armstack::fuzz::bug("fuzz_service_handlers",
                            "the services did not become ready in 20 s:" + states);
      }
      std::this_thread::sleep_for(10ms);
    }
#define ARMSTACK_ADD_TOPIC(Type, leaf, profile) \
  add<Type>(topics::name(robot_.name(), topics::leaf), profile);
    ARMSTACK_FUZZ_SERVICE_TOPICS(ARMSTACK_ADD_TOPIC)
#undef ARMSTACK_ADD_TOPIC
  }
  ~Stack() {
    stop_.request_stop();
    for (auto& t : threads_) t.join();
  }
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;

  void feed(const uint8_t* data, size_t size) {
    if (size < 1) return;
    RawTopic& topic = *topics_[data[0] % topics_.size()];
    if (topic.write(data + 1, size - 1)) ++accepted_;
  }
  [[nodiscard]] uint64_t accepted() const {
    return accepted_;
  }
  [[nodiscard]] bool all_ready() {
    for (const auto& s : services_) {
      if (s->health().snapshot().state != runtime::ServiceState::ready) return false;
    }
    return true;
  }

  // Every service still answering, and a valid goal that succeeds.
  bool next_goal_succeeds(std::string& why) {
    runtime::HealthMonitor health(participant_, robot_.name());
    dds::Reader<armstack_GoalStatus> statuses(
        participant_, topics::name(robot_.name(), topics::kGoalStatus), dds::profile("status"));
    dds::Writer<armstack_GoalPose> goals(participant_, topics::name(robot_.name(), topics::kGoal),
                                         dds::profile("command"));
    // Hostile commands and states stop with the corpus; wait out the
    // watchdogs they may have tripped.
    std::this_thread::sleep_for(1500ms);
    for (auto& s : services_) {
      const auto h = s->health().snapshot();
      if (h.state != runtime::ServiceState::ready) {
        why = std::string(s->name()) + " is " + std::string(runtime::to_string(h.state)) + ": " +
              h.detail;
        return false;
      }
    }
    armstack_GoalPose goal{};
    goal.goal_id = 0x600d;
    goal.position = {0.35, 0.2, 0.5};
    goal.motion = armstack_MOTION_PTP;
    goal.time_law = armstack_LAW_QUINTIC;
    goal.duration_s = 1.0;
    goals.write(goal);
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < deadline) {
      std::optional<armstack_GoalState> final_state;
      statuses.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
        if (s.goal_id != goal.goal_id) return;
        why = std::string(s.text);
        if (s.state == armstack_GOAL_SUCCEEDED || s.state == armstack_GOAL_ABORTED ||
            s.state == armstack_GOAL_REJECTED) {
          final_state = s.state;
        }
      });
      if (final_state) return *final_state == armstack_GOAL_SUCCEEDED;
      std::this_thread::sleep_for(5ms);
    }
    why = "no final status within 20 s (last: " + why + ")";
    return false;
  }

 private:
  template <class T>
  void add(const std::string& topic, const char* profile) {
    topics_.push_back(
        std::make_unique<TypedRawTopic<T>>(participant_, topic, dds::profile(profile)));
  }

  runtime::DomainClaim claim_;
  dds::Participant participant_;
  armstack::config::RobotConfig robot_;
  runtime::HealthPublisher health_;
  runtime::StopSource stop_;
  std::vector<std::unique_ptr<runtime::Service>> services_;
  std::vector<std::thread> threads_;
  std::vector<std::unique_ptr<RawTopic>> topics_;
  uint64_t accepted_ = 0;
};

std::unique_ptr<Stack> g_stack;

Stack& stack() {
  if (!g_stack) g_stack = std::make_unique<Stack>();
  return *g_stack;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stack().feed(data, size);
  // Room for the services to take it before the next one replaces it.
  std::this_thread::sleep_for(200us);
  return 0;
}

// Called by the corpus replay once every input has been fed.
extern "C" int armstack_fuzz_after_corpus() {
  std::string why;
  const bool ok = stack().next_goal_succeeds(why);
  std::fprintf(stderr,
               "fuzz_service_handlers: %llu inputs passed Cyclone's deserializer; the next "
               "goal %s (%s)\n",
               static_cast<unsigned long long>(stack().accepted()), ok ? "succeeded" : "FAILED",
               why.c_str());
  g_stack.reset();  // stops the services while the process is whole
  return ok ? 0 : 1;
}
