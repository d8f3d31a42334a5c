#include "armstack/runtime/health.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "armstack/runtime/joint_mask.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::runtime {

std::string_view to_string(ServiceState state) {
  switch (state) {
    case ServiceState::starting:
      return "starting";
    case ServiceState::ready:
      return "ready";
    case ServiceState::degraded:
      return "degraded";
    case ServiceState::stopping:
      return "stopping";
  }
  return "unknown";
}

bool HealthStatus::set(ServiceState state, std::string detail) {
  std::lock_guard lock(mutex_);
  const bool changed = snapshot_.state != state;
  snapshot_.state = state;
  snapshot_.detail = std::move(detail);
  return changed;
}

void HealthStatus::report_readiness(const std::string& waiting_for, spdlog::logger& log) {
  const bool ready = waiting_for.empty();
  {
    std::lock_guard lock(mutex_);
    if (snapshot_.detail == waiting_for && (snapshot_.state == ServiceState::ready) == ready) {
      return;
    }
  }
  set(ready ? ServiceState::ready : ServiceState::starting, waiting_for);
  if (ready) {
    log.info("ready");
  } else {
    log.info("not ready: {}", waiting_for);
  }
}

void HealthStatus::set_loop(const LoopStatistics& loop) {
  std::lock_guard lock(mutex_);
  snapshot_.loop = loop;
}

HealthStatus::Snapshot HealthStatus::snapshot() const {
  std::lock_guard lock(mutex_);
  return snapshot_;
}

namespace {
template <size_t N>
void copy_bounded(char (&dst)[N], const std::string& src) {
  const size_t n = std::min(src.size(), N - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

armstack_ServiceState to_idl(ServiceState s) {
  switch (s) {
    case ServiceState::starting:
      return armstack_SERVICE_STARTING;
    case ServiceState::ready:
      return armstack_SERVICE_READY;
    case ServiceState::degraded:
      return armstack_SERVICE_DEGRADED;
    case ServiceState::stopping:
      return armstack_SERVICE_STOPPING;
  }
  return armstack_SERVICE_STARTING;
}

ServiceState from_idl(armstack_ServiceState s) {
  switch (s) {
    case armstack_SERVICE_READY:
      return ServiceState::ready;
    case armstack_SERVICE_DEGRADED:
      return ServiceState::degraded;
    case armstack_SERVICE_STOPPING:
      return ServiceState::stopping;
    default:
      return ServiceState::starting;
  }
}
}  // namespace

HealthPublisher::HealthPublisher(const dds::Participant& participant, const std::string& robot,
                                 uint32_t joint_mask)
    : writer_(participant, topics::name(robot, topics::kHealth), dds::profile("health")),
      instance_(static_cast<uint32_t>(getpid())),
      identity_(participant.identity()),
      joint_mask_(joint_mask),
      restarts_(0) {
  if (const char* env = std::getenv("ARMSTACK_RESTARTS")) {
    restarts_ = static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
  }
}

void HealthPublisher::publish(const std::string& service, const HealthStatus::Snapshot& s) {
  armstack_ServiceHealth sample{};
  copy_bounded(sample.service, service);
  sample.instance = instance_;
  sample.state = to_idl(s.state);
  sample.joint_mask = joint_mask_;
  sample.restarts = restarts_;
  copy_bounded(sample.detail, s.detail);
  copy_bounded(sample.identity, identity_);
  sample.loop.period_p50_us = s.loop.period_p50_us;
  sample.loop.period_p99_us = s.loop.period_p99_us;
  sample.loop.period_max_us = s.loop.period_max_us;
  sample.loop.jitter_p99_us = s.loop.jitter_p99_us;
  sample.loop.jitter_max_us = s.loop.jitter_max_us;
  sample.loop.overruns = s.loop.overruns;
  sample.loop.iterations = s.loop.iterations;
  writer_.write(sample);
}

HealthMonitor::HealthMonitor(const dds::Participant& participant, const std::string& robot)
    : reader_(participant, topics::name(robot, topics::kHealth), dds::profile("health")) {}

void HealthMonitor::update() {
  const auto now = std::chrono::steady_clock::now();
  reader_.take_each([&](const armstack_ServiceHealth& h, const dds_sample_info_t& info) {
    heard_.insert(info.publication_handle);
    Entry& e = entries_[{h.service, h.instance}];
    e.service = h.service;
    e.instance = h.instance;
    e.state = from_idl(h.state);
    e.detail = h.detail;
    e.identity = h.identity;
    e.loop = {h.loop.period_p50_us, h.loop.period_p99_us, h.loop.period_max_us,
              h.loop.jitter_p99_us, h.loop.jitter_max_us, h.loop.overruns,
              h.loop.iterations};
    e.joint_mask = h.joint_mask;
    e.restarts = h.restarts;
    e.received = now;
  });
}

size_t HealthMonitor::unheard_writers() const {
  std::vector<dds_instance_handle_t> handles(256);
  const dds_return_t n =
      dds_get_matched_publications(reader_.handle(), handles.data(), handles.size());
  if (n <= 0) return 0;
  size_t unheard = 0;
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 256); ++i) {
    if (!heard_.contains(handles[static_cast<size_t>(i)])) ++unheard;
  }
  return unheard;
}

size_t HealthMonitor::ready_count(const std::string& service,
                                  std::chrono::milliseconds max_age) const {
  const auto now = std::chrono::steady_clock::now();
  size_t n = 0;
  for (const auto& [key, e] : entries_) {
    if (e.service == service && e.state == ServiceState::ready && now - e.received <= max_age) {
      ++n;
    }
  }
  return n;
}

std::vector<HealthMonitor::Instance> HealthMonitor::answering(
    const std::vector<std::string>& services, std::chrono::milliseconds max_age) const {
  // Per service and joints, the instance heard last: a process killed
  // moments ago may still be within `max_age` beside its restarted
  // successor, and it is the successor that serves.
  const auto now = std::chrono::steady_clock::now();
  std::map<std::pair<std::string, uint32_t>, const Entry*> newest;
  for (const auto& [key, e] : entries_) {
    if (std::find(services.begin(), services.end(), e.service) == services.end() ||
        e.state == ServiceState::stopping || now - e.received > max_age) {
      continue;
    }
    const Entry*& best = newest[{e.service, e.joint_mask}];
    if (best == nullptr || e.received > best->received) best = &e;
  }
  std::vector<Instance> out;
  out.reserve(newest.size());
  for (const auto& [group, e] : newest) out.emplace_back(e->service, e->instance);
  return out;
}

const HealthMonitor::Entry* HealthMonitor::first_silent(const std::vector<Instance>& instances,
                                                        std::chrono::milliseconds max_age) const {
  const auto now = std::chrono::steady_clock::now();
  for (const auto& key : instances) {
    const auto it = entries_.find(key);
    if (it == entries_.end()) continue;
    if (it->second.state == ServiceState::stopping || now - it->second.received > max_age) {
      return &it->second;
    }
  }
  return nullptr;
}

std::chrono::steady_clock::duration HealthMonitor::since_newest_other_than(
    const std::string& excluded) const {
  std::optional<std::chrono::steady_clock::time_point> newest;
  for (const auto& [key, e] : entries_) {
    if (e.service != excluded && (!newest || e.received > *newest)) newest = e.received;
  }
  if (!newest) return std::chrono::steady_clock::duration::max();
  return std::chrono::steady_clock::now() - *newest;
}

bool HealthMonitor::ready_for_all_joints(const std::string& service, size_t joint_count,
                                         std::chrono::milliseconds max_age) const {
  const auto now = std::chrono::steady_clock::now();
  uint32_t mask = 0;
  for (const auto& [key, e] : entries_) {
    if (e.service != service || e.state != ServiceState::ready || now - e.received > max_age)
      continue;
    if (e.joint_mask == 0) return true;
    mask |= e.joint_mask;
  }
  const uint32_t all = joint_count >= 32 ? ~0u : (1u << joint_count) - 1u;
  return (mask & all) == all;
}

std::string stage_name(const std::string& service) {
  if (service == "motor_driver") return "motor driver";
  if (service == "ik") return "ik service";
  return service;
}

const HealthMonitor::Entry* StageWatch::lost(const HealthMonitor& monitor,
                                             const std::vector<HealthMonitor::Instance>& watched,
                                             std::chrono::steady_clock::time_point now) {
  using std::chrono::milliseconds;
  if (last_call_ && now - *last_call_ > milliseconds(200)) judge_from_ = now + timeout_;
  last_call_ = now;
  if (watched.empty() || now < judge_from_) return nullptr;
  const auto others = monitor.since_newest_other_than(self_);
  if (others > milliseconds(200) && others < 4 * timeout_) return nullptr;
  return monitor.first_silent(watched, timeout_);
}

}  // namespace armstack::runtime
