#include "replay_fixture.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace armstack::testing {

namespace {

using namespace std::chrono_literals;

dds::QosProfile rx_profile(dds::Durability durability) {
  dds::QosProfile p;
  p.name = "test_rx";
  p.reliability = dds::Reliability::reliable;
  p.durability = durability;
  p.history_depth = 100000;  // keep everything: the test takes at its own pace
  return p;
}

log::StringMap channel_metadata(const std::string& type, const dds::QosProfile& p, bool keyed) {
  log::StringMap m{
      {"dds.type_name", type},
      {"dds.reliability", p.reliability == dds::Reliability::reliable ? "reliable" : "best_effort"},
      {"dds.durability",
       p.durability == dds::Durability::transient_local ? "transient_local" : "volatile"},
      {"dds.history_depth", std::to_string(p.history_depth)},
      {"dds.keyed", keyed ? "true" : "false"}};
  if (p.deadline) m["dds.deadline_ns"] = std::to_string(p.deadline->count());
  if (p.liveliness_lease)
    m["dds.liveliness_lease_ns"] = std::to_string(p.liveliness_lease->count());
  return m;
}

struct Capture {
  dds::Entity topic;
  dds::Entity reader;
  std::string idl;
  std::string type;
};

Capture capture(const dds::Participant& p, const dds_topic_descriptor_t* desc,
                const std::string& name, dds::Durability durability) {
  Capture c;
  c.topic = dds::Entity(dds::check(
      dds_create_topic(p.handle(), desc, name.c_str(), nullptr, nullptr), "create topic"));
  const dds::Qos qos(rx_profile(durability), dds::EndpointKind::reader);
  c.reader = dds::Entity(dds::check(
      dds_create_reader(p.handle(), c.topic.handle(), qos.get(), nullptr), "create reader"));
  const dyntype::TypeLibrary lib = dyntype::library_from_entity(c.reader.handle());
  c.idl = dyntype::to_idl(lib);
  c.type = lib.top_level;
  return c;
}

}  // namespace

RecordedLog make_log(uint32_t domain, int ticks, const std::string& mcap_path) {
  const dds::Participant participant(dds::DomainOptions{domain, {}});
  const dds::QosProfile& state = dds::profile("state");
  const dds::QosProfile& status = dds::profile("status");
  const dds::QosProfile& trajectory = dds::profile("trajectory");
  Capture cs = capture(participant, &armstack_JointState_desc, kJointState, state.durability);
  Capture cg = capture(participant, &armstack_GoalStatus_desc, kGoalStatus, status.durability);
  Capture ct =
      capture(participant, &armstack_JointTrajectory_desc, kTrajectory, trajectory.durability);
  dds::Writer<armstack_JointState> ws(participant, kJointState, state);
  dds::Writer<armstack_GoalStatus> wg(participant, kGoalStatus, status);
  dds::Writer<armstack_JointTrajectory> wt(participant, kTrajectory, trajectory);
  if (!ws.wait_for_readers(1, 5s) || !wg.wait_for_readers(1, 5s) || !wt.wait_for_readers(1, 5s)) {
    throw std::runtime_error("capture readers did not match");
  }

  // The schedule (log_time offsets in ns), per topic in write order.
  std::map<std::string, std::vector<uint64_t>> schedule;
  const uint64_t periods[] = {1'000'000, 2'000'000, 5'000'000};
  uint64_t t = 0;
  std::vector<double> points(7 * 4);
  for (int k = 0; k < ticks; ++k) {
    for (uint32_t j = 0; j < 3; ++j) {
      armstack_JointState s{};
      s.joint = j;
      s.position_rad = 0.001 * k + j;
      s.velocity = -0.5 * j;
      s.motor_torque_nm = 0.25 * k;
      s.braked = (k + j) % 2 == 0;
      ws.write(s);
      schedule[kJointState].push_back(t + j * 20'000);
    }
    if (k % 50 == 0) {
      armstack_GoalStatus g{};
      g.goal_id = 1000 + static_cast<uint64_t>(k);
      g.state = armstack_GOAL_EXECUTING;
      g.reason = armstack_REASON_NONE;
      const std::string text = "tick " + std::to_string(k);
      std::snprintf(g.text, sizeof g.text, "%s", text.c_str());
      std::snprintf(g.stage, sizeof g.stage, "%s", "controller");
      g.progress = double(k) / ticks;
      g.joint_mask = 7;
      wg.write(g);
      schedule[kGoalStatus].push_back(t + 100'000);
    }
    if (k % 40 == 0) {
      const uint32_t n = static_cast<uint32_t>(k / 40 % 7 + 1);
      for (size_t i = 0; i < points.size(); ++i) points[i] = 0.01 * double(i) + k;
      armstack_JointTrajectory tr{};
      tr.goal_id = 7;
      tr.joint_count = 3;
      tr.plan_seq = static_cast<uint64_t>(k);
      tr.time_from_start_s = {n, n, points.data(), false};
      tr.positions = {3 * n, 3 * n, points.data(), false};
      tr.velocities = {3 * n, 3 * n, points.data() + 1, false};
      tr.accelerations = {0, 0, nullptr, false};
      wt.write(tr);
      schedule[kTrajectory].push_back(t + 200'000);
    }
    t += periods[k % 3];
  }

  RecordedLog out;
  const uint64_t base = static_cast<uint64_t>(dds_time());
  for (auto [c, name] : {std::pair{&cs, kJointState}, {&cg, kGoalStatus}, {&ct, kTrajectory}}) {
    out.type_of[name] = c->type;
    const auto& times = schedule[name];
    size_t i = 0;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (i < times.size() && std::chrono::steady_clock::now() < deadline) {
      take_cdr(c->reader.handle(), [&](std::vector<uint8_t> bytes, const dds_sample_info_t& info) {
        if (i >= times.size()) return;
        out.messages.push_back({name, base + times[i], static_cast<uint64_t>(info.source_timestamp),
                                std::move(bytes)});
        ++i;
      });
      if (i < times.size()) std::this_thread::sleep_for(1ms);
    }
    if (i != times.size()) throw std::runtime_error(std::string("lost samples of ") + name);
  }
  std::stable_sort(out.messages.begin(), out.messages.end(),
                   [](const auto& a, const auto& b) { return a.log_time < b.log_time; });

  log::McapWriter writer;
  writer.open(mcap_path);
  std::map<std::string, uint16_t> channel;
  for (auto [c, name, p, keyed] : {std::tuple{&cs, kJointState, &state, true},
                                   {&cg, kGoalStatus, &status, false},
                                   {&ct, kTrajectory, &trajectory, false}}) {
    const uint16_t schema = writer.add_schema(c->type, "omgidl", c->idl);
    channel[name] = writer.add_channel(schema, name, "cdr", channel_metadata(c->type, *p, keyed));
  }
  std::map<std::string, uint32_t> seq;
  for (const auto& m : out.messages) {
    writer.write_message(channel[m.topic], ++seq[m.topic], m.log_time, m.publish_time,
                         std::span<const uint8_t>(m.bytes));
  }
  writer.close();
  return out;
}

Receivers::Receivers(uint32_t domain, const std::string& prefix) : prefix_(prefix) {
  participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain, {}});
  joint_state_ = std::make_unique<dds::Reader<armstack_JointState>>(
      *participant_, prefix + "joint_state", rx_profile(dds::Durability::volatile_));
  goal_status_ = std::make_unique<dds::Reader<armstack_GoalStatus>>(
      *participant_, prefix + "goal_status", rx_profile(dds::Durability::transient_local));
  trajectory_ = std::make_unique<dds::Reader<armstack_JointTrajectory>>(
      *participant_, prefix + "joint_trajectory", rx_profile(dds::Durability::volatile_));
  thread_ = std::thread([this] {
    dds::WaitSet ws(*participant_);
    ws.attach(joint_state_->condition(), 1);
    ws.attach(goal_status_->condition(), 2);
    ws.attach(trajectory_->condition(), 3);
    while (!stop_.load()) {
      (void)ws.wait(std::chrono::milliseconds(50));
      for (auto [reader, name] : {std::pair{joint_state_->handle(), "joint_state"},
                                  {goal_status_->handle(), "goal_status"},
                                  {trajectory_->handle(), "joint_trajectory"}}) {
        take_cdr(reader, [&](std::vector<uint8_t> bytes, const dds_sample_info_t& info) {
          const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::steady_clock::now().time_since_epoch())
                                  .count();
          std::lock_guard lock(mutex_);
          samples_[name].push_back({std::move(bytes), info.source_timestamp, now});
        });
      }
    }
  });
}

Receivers::~Receivers() {
  stop_ = true;
  thread_.join();
}

std::vector<Receivers::Sample> Receivers::of(const std::string& topic_suffix) const {
  std::lock_guard lock(mutex_);
  const auto it = samples_.find(topic_suffix);
  return it == samples_.end() ? std::vector<Sample>{} : it->second;
}

size_t Receivers::total() const {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (const auto& [k, v] : samples_) n += v.size();
  return n;
}

bool Receivers::wait_for(size_t count, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (total() < count) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // and nothing more
  return true;
}

}  // namespace armstack::testing
