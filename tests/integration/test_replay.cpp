// armstack replay: a log made from real samples of several topics, replayed
// by the CLI into a fresh domain and received with the compiled types.
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/ddsi_typelib.h>
#include <dds/ddsrt/heap.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "armstack/dyntype/error.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/replay/raw_writer.hpp"
#include "armstack/replay/replayer.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/test_domain.hpp"
#include "armstack/testing/wake_probe.hpp"
#include "replay_fixture.hpp"
#include "replay_keys.h"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using testing::Receivers;
using testing::RecordedLog;

std::string output_dir() {
  const std::string dir = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/replay/" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::create_directories(dir);
  return dir;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * double(v.size())) - 1));
  return v[i];
}

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = output_dir();
    file_ = dir_ + "/log.mcap";
    log_ = testing::make_log(source_.id(), kTicks, file_);
  }

  testing::CommandResult replay(std::vector<std::string> extra, uint32_t domain) {
    std::vector<std::string> argv{testing::bin("armstack"), "replay", file_, "--domain",
                                  std::to_string(domain),   "--wait", "5"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::run_command(argv, {}, 60s);
  }

  static constexpr int kTicks = 300;  // 0.8 s of recorded time
  testing::TestDomain source_;
  std::string dir_, file_;
  RecordedLog log_;
};

// Per topic: the received raw bytes equal the recorded ones in the same
// order, with the recorded publish_time as source timestamp.
void expect_identical(const RecordedLog& log, const Receivers& rx, const std::string& topic,
                      const std::string& suffix) {
  const auto sent = log.of(topic);
  const auto got = rx.of(suffix);
  ASSERT_EQ(got.size(), sent.size()) << topic;
  for (size_t i = 0; i < sent.size(); ++i) {
    ASSERT_EQ(got[i].bytes, sent[i].bytes) << topic << " sample " << i;
    ASSERT_EQ(got[i].source_time, static_cast<int64_t>(sent[i].publish_time))
        << topic << " sample " << i;
  }
}

TEST_F(Replay, ByteIdenticalInOrderWithSourceTimestampsAndRecordedTiming) {
  testing::TestDomain target;
  Receivers rx(target.id());
  // Watches the replayer's writers: QoS from the channel metadata, and no
  // type information (the raw sertype has none; matching is by type name).
  dds::Entity pubs(
      dds::check(dds_create_reader(rx.participant().handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION,
                                   nullptr, nullptr),
                 "DCPSPublication reader"));
  // The peer: how late this host wakes a sleeping thread while it replays.
  std::optional<testing::WakeProbe> probe(std::in_place);
  const auto result = replay({}, target.id());
  const double host_late_ms = probe->lateness_ms(0.5);
  const size_t probe_wakeups = probe->wakeups();
  probe.reset();
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ASSERT_TRUE(rx.wait_for(log_.messages.size(), 10s))
      << rx.total() << " of " << log_.messages.size() << "\n"
      << result.err;
  expect_identical(log_, rx, testing::kJointState, "joint_state");
  expect_identical(log_, rx, testing::kGoalStatus, "goal_status");
  expect_identical(log_, rx, testing::kTrajectory, "joint_trajectory");

  // Timing: inter-arrival times per topic against the recorded ones.
  std::vector<double> errors_ms, long_gap_errors_ms;  // the latter: recorded gaps over 1 ms
  for (auto [topic, suffix] : {std::pair{testing::kJointState, "joint_state"},
                               {testing::kGoalStatus, "goal_status"},
                               {testing::kTrajectory, "joint_trajectory"}}) {
    const auto sent = log_.of(topic);
    const auto got = rx.of(suffix);
    for (size_t i = 1; i < got.size(); ++i) {
      const double recorded = double(sent[i].log_time - sent[i - 1].log_time);
      const double actual = double(got[i].arrival_ns - got[i - 1].arrival_ns);
      errors_ms.push_back(std::abs(actual - recorded) * 1e-6);
      if (recorded > 1e6) long_gap_errors_ms.push_back(errors_ms.back());
    }
  }
  const double p50 = percentile(errors_ms, 0.5), p99 = percentile(errors_ms, 0.99);
  const double max = percentile(errors_ms, 1.0);
  RecordProperty("timing_error_p50_ms", std::to_string(p50));
  RecordProperty("timing_error_p99_ms", std::to_string(p99));
  RecordProperty("timing_error_max_ms", std::to_string(max));
  std::printf(
      "replay timing error vs recorded inter-arrival (%zu intervals): p50 %.3f ms, "
      "p99 %.3f ms, max %.3f ms; the host woke a sleeping thread %.3f ms late (p50 of %zu)\n",
      errors_ms.size(), p50, p99, max, host_late_ms, probe_wakeups);
  // Ticks are 2.7 ms apart (a tick's three joint states 20 us): a replay
  // that ignored the recorded timing would be off by about 2.7 ms at every
  // tick, so the median over those gaps shows the timing is kept. Both ends
  // sleep (replayer and receiver), so each may be as late as the host wakes
  // threads in the same run (the peer: an idle VM whose vCPUs the host
  // parks wakes them up to ~2 ms late). The p99 (reported; bench_record
  // measures it against its goal) depends on how busy the two cores are: it
  // reached 2.2 ms under the sanitizer build with another test running.
  ASSERT_GT(long_gap_errors_ms.size(), 200u);
  EXPECT_LT(percentile(long_gap_errors_ms, 0.5), 0.5 + 2 * host_late_ms);
  EXPECT_LT(p99, 10.0);
  // The replayer's own account: every message but the first (which starts
  // the clock) is timed, and the median went out within 0.5 ms of its time.
  unsigned long long timed = 0;
  double late_p50 = -1, late_p99 = -1, late_max = -1;
  const auto at = result.err.find("sent after their recorded time by");
  ASSERT_NE(at, std::string::npos) << result.err;
  ASSERT_EQ(std::sscanf(result.err.c_str() + at,
                        "sent after their recorded time by p50 %lf us, p99 %lf us, max %lf us "
                        "(%llu messages)",
                        &late_p50, &late_p99, &late_max, &timed),
            4)
      << result.err;
  EXPECT_EQ(timed, log_.messages.size() - 1);
  EXPECT_LE(late_p50, late_p99);
  EXPECT_LE(late_p99, late_max);
  EXPECT_GT(late_max, 0.0) << "no wake-up is exact: an all-zero report measures nothing";
  EXPECT_LT(late_p50, 500.0 + 1e3 * host_late_ms);

  bool saw_state = false, saw_status = false;
  void* samples[64] = {};
  dds_sample_info_t infos[64];
  const dds_return_t n = dds_read(pubs.handle(), samples, infos, 64, 64);
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    const std::string topic = ep->topic_name;
    const dds_typeinfo_t* ti = nullptr;
    (void)dds_builtintopic_get_endpoint_type_info(const_cast<dds_builtintopic_endpoint_t*>(ep),
                                                  &ti);
    dds_durability_kind_t dur{};
    dds_history_kind_t hk{};
    int32_t depth = 0;
    dds_duration_t deadline = 0;
    ASSERT_TRUE(dds_qget_durability(ep->qos, &dur));
    ASSERT_TRUE(dds_qget_history(ep->qos, &hk, &depth));
    if (topic == testing::kJointState) {
      saw_state = true;
      EXPECT_EQ(std::string(ep->type_name), "armstack::JointState");
      EXPECT_EQ(ti, nullptr) << "the raw sertype sends no type information";
      EXPECT_EQ(dur, DDS_DURABILITY_VOLATILE);
      EXPECT_EQ(depth, dds::profile("state").history_depth);
      ASSERT_TRUE(dds_qget_deadline(ep->qos, &deadline));
      EXPECT_EQ(deadline, dds::profile("state").deadline->count());
    } else if (topic == testing::kGoalStatus) {
      saw_status = true;
      EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
      EXPECT_EQ(depth, dds::profile("status").history_depth);
    }
  }
  if (n > 0) (void)dds_return_loan(pubs.handle(), samples, n);
  EXPECT_TRUE(saw_state && saw_status) << "replay writers not seen in DCPSPublication";
}

// The replayed time scale: for each message i of the first half and i + n/2,
// replayed time between them / recorded time between them. The median of
// those does not move when one stall of the host delays a few arrivals,
// which the duration from the first to the last arrival does.
double replayed_time_scale(const std::vector<testing::RecordedMessage>& sent,
                           const std::vector<Receivers::Sample>& got) {
  const size_t half = got.size() / 2;
  std::vector<double> scales;
  for (size_t i = 0; i < half; ++i) {
    const double recorded = double(sent[i + half].log_time - sent[i].log_time);
    scales.push_back(double(got[i + half].arrival_ns - got[i].arrival_ns) / recorded);
  }
  return percentile(scales, 0.5);
}

TEST_F(Replay, RateTwoHalvesTheTimeScale) {
  const auto sent = log_.of(testing::kJointState);
  const double recorded = double(sent.back().log_time - sent.front().log_time) * 1e-9;
  double scale[2] = {0, 0}, duration[2] = {0, 0};
  int i = 0;
  for (const char* rate : {"1", "2"}) {
    testing::TestDomain target;
    Receivers rx(target.id());
    const auto result = replay({"--rate", rate, "--topics", "joint_state"}, target.id());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    ASSERT_TRUE(rx.wait_for(sent.size(), 10s));
    const auto got = rx.of("joint_state");
    ASSERT_EQ(got.size(), sent.size());
    scale[i] = replayed_time_scale(sent, got);
    duration[i++] = double(got.back().arrival_ns - got.front().arrival_ns) * 1e-9;
  }
  std::printf("recorded %.3f s; rate 1: time scale %.4f, %.3f s; rate 2: time scale %.4f, %.3f s\n",
              recorded, scale[0], duration[0], scale[1], duration[1]);
  RecordProperty("duration_rate1_s", std::to_string(duration[0]));
  RecordProperty("duration_rate2_s", std::to_string(duration[1]));
  EXPECT_NEAR(scale[0], 1.0, 0.01);
  EXPECT_NEAR(scale[1], 0.5, 0.01);
  // Loose: a stall near the end can only add to the duration.
  EXPECT_NEAR(duration[1], recorded / 2, 0.1);
}

// A keyed sample whose key cannot be read (cut short in the file) is skipped
// and reported with its topic, time and byte offset; everything else still
// goes out, and the exit code says not all of it did.
TEST_F(Replay, UndecodableKeyedSampleIsSkippedAndReported) {
  const std::string bad = dir_ + "/one_bad.mcap";
  size_t states = 0;
  {
    const log::McapReader in(file_);
    log::McapWriter out;
    out.open(bad);
    std::map<uint16_t, uint16_t> channel;  // in -> out
    for (const auto& [id, c] : in.channels()) {
      const log::Schema* schema = in.schema(c.schema_id);
      const uint16_t sid = schema ? out.add_schema(schema->name, schema->encoding,
                                                   std::span<const std::byte>(schema->data))
                                  : 0;
      channel[id] = out.add_channel(sid, c.topic, c.message_encoding, c.metadata);
    }
    in.for_each_message([&](const log::MessageView& m) {
      std::span<const std::byte> data = m.data;
      if (in.channels().at(m.channel_id).topic == testing::kJointState && ++states == 10) {
        data = data.first(6);  // the header and two bytes of the key
      }
      out.write_message(channel.at(m.channel_id), m.sequence, m.log_time, m.publish_time, data);
    });
    out.close();
  }
  ASSERT_GT(states, 10u);

  testing::TestDomain target;
  Receivers rx(target.id());
  std::vector<std::string> argv{testing::bin("armstack"),    "replay", bad, "--domain",
                                std::to_string(target.id()), "--wait", "5"};
  const auto result = testing::run_command(argv, {}, 60s);
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("skipped 1 message(s) of arm3r/joint_state whose key could not be "
                            "read"),
            std::string::npos)
      << result.err;
  // Cut after two bytes of the data: the first int64 field cannot be read.
  EXPECT_NE(result.err.find("offset 4"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("1 message(s) were not replayed"), std::string::npos) << result.err;
  ASSERT_TRUE(rx.wait_for(log_.messages.size() - 1, 10s)) << rx.total() << "\n" << result.err;
  EXPECT_EQ(rx.of("joint_state").size(), log_.of(testing::kJointState).size() - 1);
  EXPECT_EQ(rx.of("goal_status").size(), log_.of(testing::kGoalStatus).size());
}

// The controls a key handler uses, on the Replayer itself: nothing goes out
// while paused, step() sends exactly one message, resume() continues, --loop
// starts the log again, and stop() ends run() at once.
TEST_F(Replay, PausedStepResumeLoopAndStop) {
  testing::TestDomain target;
  Receivers rx(target.id());
  replay::ReplayOptions o;
  o.file = file_;
  o.domain = target.id();
  o.include = "joint_state";
  o.loop = true;
  o.start_paused = true;
  o.wait_for_readers = 5s;
  replay::Replayer replayer(o);
  const size_t per_pass = log_.of(testing::kJointState).size();
  uint64_t published = 0;
  std::thread runner([&] { published = replayer.run(); });
  const auto wait_until = [](auto&& done, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  };

  std::this_thread::sleep_for(400ms);  // discovery, and time to send if it would
  EXPECT_EQ(rx.total(), 0u) << "sent while paused";
  EXPECT_TRUE(replayer.progress().paused);
  for (size_t i = 1; i <= 3; ++i) {
    replayer.step();
    EXPECT_TRUE(wait_until([&] { return rx.total() >= i; }, 5s)) << "step " << i;
    std::this_thread::sleep_for(50ms);
    EXPECT_EQ(rx.total(), i) << "one message per step";
  }
  replayer.resume();
  EXPECT_TRUE(
      wait_until([&] { return replayer.progress().pass >= 2 && rx.total() > per_pass; }, 10s))
      << rx.total() << " of " << per_pass << " per pass";
  const auto asked = std::chrono::steady_clock::now();
  replayer.stop();
  runner.join();
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  EXPECT_LT(stop_s, 2.5) << "stop() waits only for the acknowledgements (drain, 2 s at most)";
  EXPECT_GT(published, per_pass);
  // The second pass sends the same samples again, from the start.
  std::this_thread::sleep_for(100ms);
  const auto got = rx.of("joint_state");
  ASSERT_GT(got.size(), per_pass);
  EXPECT_EQ(got[per_pass].bytes, got[0].bytes);
}

TEST_F(Replay, TopicFiltersTimeWindowAndRemap) {
  {  // --topics and --exclude: only the joint states
    testing::TestDomain target;
    Receivers rx(target.id());
    const auto result =
        replay({"--topics", "^arm3r/joint_", "--exclude", "trajectory$"}, target.id());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    ASSERT_TRUE(rx.wait_for(log_.of(testing::kJointState).size(), 10s));
    expect_identical(log_, rx, testing::kJointState, "joint_state");
    EXPECT_TRUE(rx.of("goal_status").empty());
    EXPECT_TRUE(rx.of("joint_trajectory").empty());
  }
  {  // --start/--end: the messages of that window of the file, nothing else
    testing::TestDomain target;
    Receivers rx(target.id());
    // With the busy-wait before each message, so that path is covered too
    // (here, where only counts are checked: on two busy cores spinning
    // delays the receiver).
    const auto result = replay({"--start", "0.2", "--end", "0.5", "--spin-us", "50"}, target.id());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const uint64_t first = log_.messages.front().log_time;
    RecordedLog window;
    for (const auto& m : log_.messages) {
      if (m.log_time >= first + 200'000'000 && m.log_time <= first + 500'000'000) {
        window.messages.push_back(m);
      }
    }
    ASSERT_GT(window.messages.size(), 100u);
    ASSERT_TRUE(rx.wait_for(window.messages.size(), 10s));
    EXPECT_EQ(rx.total(), window.messages.size());
    expect_identical(window, rx, testing::kJointState, "joint_state");
    expect_identical(window, rx, testing::kGoalStatus, "goal_status");
    expect_identical(window, rx, testing::kTrajectory, "joint_trajectory");
  }
  {  // --remap: the same samples under another prefix, none under the old one
    testing::TestDomain target;
    Receivers rx(target.id(), "arm3r_replay/");
    Receivers old(target.id(), "arm3r/");
    const auto result = replay({"--remap", "arm3r/:arm3r_replay/"}, target.id());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    ASSERT_TRUE(rx.wait_for(log_.messages.size(), 10s)) << result.err;
    expect_identical(log_, rx, testing::kJointState, "joint_state");
    expect_identical(log_, rx, testing::kTrajectory, "joint_trajectory");
    EXPECT_EQ(old.total(), 0u);
  }
}

// topic list/echo/hz against a publisher in another process (50 Hz
// JointTrajectory with type information).
TEST(TopicCommands, ListEchoHzOfALivePublisher) {
  testing::TestDomain domain;
  const std::string dir = output_dir();
  const std::string topic = "arm3r/joint_trajectory";
  testing::Process publisher(
      {testing::bin("dyntype_publisher"), std::to_string(domain.id()), topic, "30"}, {},
      dir + "/publisher.log");
  const std::string d = std::to_string(domain.id());

  // echo first: it waits (up to 10 s) for the publisher, whose process
  // starts just now; list then only collects for its --wait.
  const auto echo = testing::run_command(
      {testing::bin("armstack"), "topic", "echo", topic, "--domain", d, "--json", "--count", "3"},
      {}, 30s);
  ASSERT_EQ(echo.exit_code, 0) << echo.err;
  std::istringstream lines(echo.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["goal_id"], 99);
    EXPECT_EQ(j["positions"].dump(), "[0.5,-0.5,1.5,-1.5]");
    ++n;
  }
  EXPECT_EQ(n, 3);

  const auto list = testing::run_command(
      {testing::bin("armstack"), "topic", "list", "--domain", d, "--json", "--wait", "1.5"}, {},
      30s);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const auto topics = nlohmann::json::parse(list.out);
  bool found = false;
  for (const auto& t : topics) {
    if (t["topic"] == topic) {
      found = true;
      EXPECT_EQ(t["type"], "armstack::JointTrajectory");
      EXPECT_EQ(t["writers"], 1);
    }
  }
  EXPECT_TRUE(found) << list.out;

  const auto hz = testing::run_command({testing::bin("armstack"), "topic", "hz", topic, "--domain",
                                        d, "--json", "--duration", "2", "--window", "2"},
                                       {}, 30s);
  ASSERT_EQ(hz.exit_code, 0) << hz.err;
  std::istringstream hz_lines(hz.out);
  std::string last;
  while (std::getline(hz_lines, line)) last = line;
  const auto stats = nlohmann::json::parse(last);
  std::printf("topic hz: %s\n", last.c_str());
  // The publisher sleeps 20 ms between writes: a little under 50 Hz.
  EXPECT_GT(stats["rate_hz"].get<double>(), 35.0);
  EXPECT_LT(stats["rate_hz"].get<double>(), 52.0);
  EXPECT_GT(stats["min_s"].get<double>(), 0.0);
  EXPECT_GE(stats["max_s"].get<double>(), stats["min_s"].get<double>());
  publisher.stop();
}

// Two channels giving one type name different type information (two
// versions of a type) must not share a sertype (Cyclone reuses an equal one
// for a new topic): each writer keeps and announces its own.
TEST(RawWriter, OneTypeNameWithTwoTypeInformationsKeepsEach) {
  testing::TestDomain domain;
  dds::Participant participant(dds::DomainOptions{domain.id(), {}});
  const auto blob = [](const dds_topic_descriptor_t& d, bool mapping) {
    const auto& b = mapping ? d.type_mapping : d.type_information;
    return std::vector<uint8_t>(b.data, b.data + b.sz);
  };
  const auto options = [&](const std::string& topic, const dds_topic_descriptor_t* d) {
    replay::RawWriterOptions o;
    o.topic = topic;
    o.type_name = "armstack::Versioned";
    if (d != nullptr) {
      o.type_information = blob(*d, false);
      o.type_mapping = blob(*d, true);
    }
    return o;
  };
  const replay::RawWriter a(participant.handle(), options("versions/a", &armstack_JointState_desc));
  const replay::RawWriter b(participant.handle(), options("versions/b", &armstack_GoalStatus_desc));
  const replay::RawWriter a2(participant.handle(),
                             options("versions/a2", &armstack_JointState_desc));
  const replay::RawWriter none(participant.handle(), options("versions/none", nullptr));
  EXPECT_NE(a.sertype(), b.sertype());
  EXPECT_NE(a.sertype(), none.sertype());
  EXPECT_EQ(a.sertype(), a2.sertype()) << "equal type information should share one sertype";

  const auto announces = [&](const replay::RawWriter& w, const dds_topic_descriptor_t& d) {
    ddsi_sertype_cdr_data_t ser{d.type_information.sz,
                                const_cast<unsigned char*>(d.type_information.data)};
    ddsi_typeinfo_t* want = ddsi_typeinfo_deser(&ser);
    ddsi_typeinfo_t* got = ddsi_sertype_typeinfo(w.sertype());
    const bool equal = got != nullptr && ddsi_typeinfo_equal(got, want, DDSI_TYPE_IGNORE_DEPS);
    for (ddsi_typeinfo_t* t : {want, got}) {
      if (t == nullptr) continue;
      ddsi_typeinfo_fini(t);
      ddsrt_free(t);
    }
    return equal;
  };
  EXPECT_TRUE(announces(a, armstack_JointState_desc));
  EXPECT_TRUE(announces(b, armstack_GoalStatus_desc));
  EXPECT_EQ(ddsi_sertype_typeinfo(none.sertype()), nullptr);
}

// The key hash of each sample, from Cyclone's own serdata of the compiled
// type and from the raw sertype fed the same bytes: equal, with and without
// forcing MD5; and the same key stream from the type's IDL text (what a
// replay has). Returns the key streams, to compare instances.
template <class T>
std::vector<std::vector<uint8_t>> expect_cyclone_key_hashes(const dds_topic_descriptor_t& desc,
                                                            const std::vector<T>& samples) {
  testing::TestDomain domain;
  dds::Participant participant(dds::DomainOptions{domain.id(), {}});
  std::string name = std::string("keys/") + desc.m_typename;
  std::replace(name.begin(), name.end(), ':', '_');  // not allowed in topic names
  const dds_entity_t topic = dds::check(
      dds_create_topic(participant.handle(), &desc, name.c_str(), nullptr, nullptr), "topic");
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds::Entity reader(
      dds::check(dds_create_reader(participant.handle(), topic, q, nullptr), "reader"));
  const dds::Entity writer(
      dds::check(dds_create_writer(participant.handle(), topic, q, nullptr), "writer"));
  dds_delete_qos(q);
  for (const T& sample : samples) dds::check(dds_write(writer.handle(), &sample), "write");

  replay::RawWriterOptions o;
  o.topic = name + "_raw";
  o.type_name = desc.m_typename;
  const dyntype::TypeLibrary library = dyntype::library_from_entity(topic);
  o.key.emplace(library);
  const replay::RawWriter raw(participant.handle(), o);
  // What a replay builds: the extractor from the IDL text the recorder wrote.
  dyntype::ParseOptions po;
  po.top_level = desc.m_typename;
  const replay::KeyExtractor from_idl(dyntype::parse_idl(dyntype::to_idl(library), po));

  std::vector<std::vector<uint8_t>> streams;
  ddsi_serdata* data[16] = {};
  dds_sample_info_t infos[16];
  const dds_return_t n = dds_takecdr(reader.handle(), data, 16, infos, DDS_ANY_STATE);
  EXPECT_EQ(n, static_cast<dds_return_t>(samples.size()));
  for (dds_return_t i = 0; i < n; ++i) {
    const std::vector<uint8_t> bytes = testing::serdata_bytes(data[i]);
    ddsrt_iovec_t iov{const_cast<uint8_t*>(bytes.data()),
                      static_cast<ddsrt_iov_len_t>(bytes.size())};
    ddsi_serdata* mine = ddsi_serdata_from_ser_iov(raw.sertype(), SDK_DATA, 1, &iov, bytes.size());
    EXPECT_NE(mine, nullptr) << desc.m_typename << " sample " << i;
    if (mine == nullptr) continue;
    for (bool force_md5 : {false, true}) {
      ddsi_keyhash want{}, got{};
      ddsi_serdata_get_keyhash(data[i], &want, force_md5);
      ddsi_serdata_get_keyhash(mine, &got, force_md5);
      EXPECT_EQ(std::vector<uint8_t>(got.value, got.value + 16),
                std::vector<uint8_t>(want.value, want.value + 16))
          << desc.m_typename << " sample " << i << (force_md5 ? " (MD5)" : "");
    }
    streams.push_back(o.key->key_stream(bytes));
    EXPECT_EQ(from_idl.key_stream(bytes), streams.back()) << desc.m_typename << " sample " << i;
    ddsi_serdata_unref(mine);
    ddsi_serdata_unref(data[i]);
  }
  return streams;
}

// A key the codec could not read in any sample is refused up front, naming
// the member, so replay lists the channel as skipped instead of skipping
// every one of its messages.
TEST(RawWriter, KeysTheCodecCannotReadAreRefusedUpFront) {
  dyntype::ParseOptions po;
  po.top_level = "k::Outer";
  const auto extractor = [&](const char* idl) {
    return replay::KeyExtractor(dyntype::parse_idl(idl, po));
  };
  try {
    (void)extractor(
        "module k { @mutable struct Inner { long a; }; "
        "@final struct Outer { @key Inner inner; long v; }; };");
    FAIL() << "a @mutable key struct was accepted";
  } catch (const dyntype::Error& e) {
    // The codec refuses it for the whole type, naming the member.
    EXPECT_NE(std::string(e.what()).find("k::Outer.inner"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("@mutable"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)extractor("module k { @final struct Outer { @key double d; }; };"),
               dyntype::Error);
  EXPECT_THROW((void)extractor("module k { @final struct Outer { long v; }; };"), dyntype::Error);
  EXPECT_NO_THROW((void)extractor(
      "module k { @final struct Inner { long a; }; @final struct Outer { @key Inner i; }; };"));
}

TEST(RawWriter, KeyHashesEqualCyclonesForPrimitiveStructBooleanAndEnumKeys) {
  const auto cell = [](int16_t row, const char* tag) {
    replaykeys_Cell c{};
    c.row = row;
    std::snprintf(c.tag, sizeof c.tag, "%s", tag);
    return c;
  };
  const auto nested_keyed = [](double value, replaykeys_Cell c, uint64_t number, double weight,
                               bool flag, replaykeys_Side side) {
    replaykeys_NestedKeyed k{};
    k.value = value;
    k.cell = c;
    k.serial.number = number;
    k.serial.weight = weight;
    k.flag = flag;
    k.side = side;
    return k;
  };
  const std::vector<replaykeys_NestedKeyed> nested{
      nested_keyed(1.5, cell(3, "left"), 7, 0.5, true, replaykeys_LEFT),
      // The same key: value and weight are not in it.
      nested_keyed(2.5, cell(3, "left"), 7, 9.0, true, replaykeys_LEFT),
      nested_keyed(1.5, cell(-3, "right"), uint64_t{1} << 40, 0.5, false, replaykeys_RIGHT),
  };
  const auto ns = expect_cyclone_key_hashes(replaykeys_NestedKeyed_desc, nested);
  ASSERT_EQ(ns.size(), 3u);
  EXPECT_EQ(ns[0], ns[1]);
  EXPECT_NE(ns[0], ns[2]);

  std::vector<replaykeys_SmallKeyed> small(2);
  small[0] = {{-2, 0xab, true}, 1};
  small[1] = {{5, 0x01, false}, 2};
  const auto ss = expect_cyclone_key_hashes(replaykeys_SmallKeyed_desc, small);
  ASSERT_EQ(ss.size(), 2u);
  EXPECT_EQ(ss[0].size(), 4u);

  std::vector<replaykeys_AppendableNestedKeyed> appendable(2);
  appendable[0].cell = cell(1, "a");
  appendable[0].stamp = -5;
  appendable[1].cell = cell(1, "a");
  appendable[1].stamp = int64_t{1} << 50;
  (void)expect_cyclone_key_hashes(replaykeys_AppendableNestedKeyed_desc, appendable);

  std::vector<armstack_JointState> states(2);
  states[0].joint = 1;
  states[1].joint = 2;
  (void)expect_cyclone_key_hashes(armstack_JointState_desc, states);
}

}  // namespace
}  // namespace armstack
