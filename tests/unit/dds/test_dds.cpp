#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "armstack/dds/listener.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack::dds {
namespace {

using namespace std::chrono_literals;

TEST(DdsError, TypedKindAndMessage) {
  try {
    check(DDS_RETCODE_BAD_PARAMETER, "create something");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_parameter);
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
    EXPECT_NE(std::string(e.what()).find("create something"), std::string::npos);
  }
  EXPECT_EQ(check(42, "positive handles pass"), 42);
  EXPECT_EQ(error_kind(DDS_RETCODE_TIMEOUT), ErrorKind::timeout);
  EXPECT_EQ(error_kind(-12345), ErrorKind::unknown);
}

TEST(DdsConfig, DefaultIsLoopbackOnlyWithoutMulticast) {
  const std::string xml = default_domain_config();
  EXPECT_NE(xml.find(R"(<NetworkInterface address="127.0.0.1"/>)"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos);
  EXPECT_NE(xml.find("<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>"), std::string::npos);
}

TEST(DdsQos, ProfilesByNameAndUnknownNames) {
  EXPECT_EQ(profile("status").durability, Durability::transient_local);
  EXPECT_EQ(profile("control").history_depth, 1);
  EXPECT_EQ(profile("health").reliability, Reliability::reliable);
  EXPECT_THROW(profile("no_such_profile"), std::invalid_argument);
}

TEST(DdsQos, OverridesParseApplyAndExplainMistakes) {
  const QosProfile p =
      parse_profile_override("state:depth=4,deadline_ms=50,reliability=best_effort");
  EXPECT_EQ(p.history_depth, 4);
  EXPECT_EQ(p.deadline, std::chrono::milliseconds(50));
  EXPECT_EQ(p.reliability, Reliability::best_effort);
  EXPECT_EQ(profile("state").history_depth, 1);  // parsing alone changes nothing
  override_profile("request:depth=32,lease_ms=0");
  EXPECT_EQ(profile("request").history_depth, 32);
  EXPECT_FALSE(profile("request").liveliness_lease.has_value());
  EXPECT_THROW(parse_profile_override("nosuch:depth=1"), std::invalid_argument);
  EXPECT_THROW(parse_profile_override("state:depth=0"), std::invalid_argument);
  EXPECT_THROW(parse_profile_override("state:color=blue"), std::invalid_argument);
  EXPECT_THROW(parse_profile_override("state"), std::invalid_argument);
  EXPECT_THROW(parse_profile_override("state:deadline_ms=fast"), std::invalid_argument);
}

TEST(DdsTopic, RejectsNamesCycloneCannotUse) {
  EXPECT_NO_THROW(validate_topic_name("arm3r/goal"));
  EXPECT_THROW(validate_topic_name("arm-3r/goal"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("3r/goal"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name(""), std::invalid_argument);
}

TEST(DdsPubSub, RoundTripWithSequencesBetweenTwoParticipants) {
  testing::TestDomain domain;
  Participant a(DomainOptions{domain.id(), {}});
  Participant b(DomainOptions{domain.id(), {}});
  Writer<armstack_JointTrajectory> writer(a, "test/joint_trajectory", profile("trajectory"));
  Reader<armstack_JointTrajectory> reader(b, "test/joint_trajectory", profile("trajectory"));
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  ASSERT_TRUE(reader.wait_for_writers(1, 10s));

  std::vector<double> times{0.0, 0.5, 1.0}, values{1, 2, 3, 4, 5, 6};
  auto borrow = [](dds_sequence_double& s, std::vector<double>& v) {
    s._buffer = v.data();
    s._length = s._maximum = static_cast<uint32_t>(v.size());
    s._release = false;
  };
  armstack_JointTrajectory sample{};
  sample.goal_id = 77;
  sample.joint_count = 2;
  borrow(sample.time_from_start_s, times);
  borrow(sample.positions, values);
  borrow(sample.velocities, values);
  borrow(sample.accelerations, values);
  writer.write(sample);
  writer.write(sample);
  EXPECT_EQ(sample.stamp.seq, 2u);  // the writer numbers its samples

  WaitSet waitset(b);
  waitset.attach(reader.condition(), 7);
  std::vector<uint64_t> seqs;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (seqs.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    const auto triggered = waitset.wait(1s);
    if (!triggered.empty()) {
      EXPECT_EQ(triggered.front(), 7);
    }
    reader.take_each([&](const armstack_JointTrajectory& t, const dds_sample_info_t& info) {
      EXPECT_EQ(t.goal_id, 77u);
      ASSERT_EQ(t.positions._length, 6u);
      EXPECT_EQ(t.positions._buffer[5], 6.0);
      EXPECT_EQ(t.time_from_start_s._buffer[1], 0.5);
      EXPECT_EQ(info.source_timestamp, t.stamp.source_time_ns);
      seqs.push_back(t.stamp.seq);
    });
  }
  EXPECT_EQ(seqs, (std::vector<uint64_t>{1, 2}));
}

// Motor commands travel in their joint's partition; a reader in "*" (the
// recorder, topic echo) takes every partition's, the default one included,
// and the writer's partitions can be read from its match.
TEST(DdsPubSub, PartitionsSeparateWritersAndAWildcardReaderTakesAll) {
  testing::TestDomain domain;
  Participant a(DomainOptions(domain.id()));
  Participant b(DomainOptions(domain.id()));
  const std::string topic = "test/motor_command";
  Writer<armstack_MotorCommand> joint0(a, topic, in_partitions(profile("command"), {"joint0"}));
  Writer<armstack_MotorCommand> joint1(a, topic, in_partitions(profile("command"), {"joint1"}));
  Writer<armstack_MotorCommand> plain(a, topic, profile("command"));
  Reader<armstack_MotorCommand> only0(b, topic, in_partitions(profile("command"), {"joint0"}));
  Reader<armstack_MotorCommand> every(b, topic, in_partitions(profile("command"), {"*"}));
  ASSERT_TRUE(only0.wait_for_writers(1, 10s));
  ASSERT_TRUE(every.wait_for_writers(3, 10s)) << "a \"*\" reader must match every partition";
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(subscription_matched(only0.handle()), 1u);
  for (auto* w : {&joint0, &joint1, &plain}) {
    armstack_MotorCommand c{};
    w->write(c);
  }
  MatchedWriters writers(only0.handle());
  size_t taken0 = 0;
  size_t taken_all = 0;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((taken0 < 1 || taken_all < 3) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
    taken0 += only0.take_each([&](const armstack_MotorCommand&, const dds_sample_info_t& info) {
      EXPECT_EQ(writers.of(info.publication_handle).partitions, std::vector<std::string>{"joint0"});
    });
    taken_all += every.take_each([](const armstack_MotorCommand&, const dds_sample_info_t&) {});
  }
  EXPECT_EQ(taken0, 1u);
  EXPECT_EQ(taken_all, 3u);
}

TEST(DdsPubSub, WaitForReadersTimesOutWhenNobodyListens) {
  testing::TestDomain domain;
  Participant p(DomainOptions{domain.id(), {}});
  Writer<armstack_GoalPose> writer(p, "test/lonely_goal", profile("command"));
  EXPECT_FALSE(writer.wait_for_readers(1, 50ms));
  EXPECT_EQ(writer.matched(), 0u);
}

TEST(DdsPubSub, GuardConditionWakesAWaitSet) {
  testing::TestDomain domain;
  Participant p(DomainOptions{domain.id(), {}});
  GuardCondition guard(p);
  WaitSet waitset(p);
  waitset.attach(guard.handle(), 3);
  std::thread t([&] { guard.trigger(); });
  const auto triggered = waitset.wait(10s);
  t.join();
  ASSERT_EQ(triggered.size(), 1u);
  EXPECT_EQ(triggered[0], 3);
}

TEST(DdsListener, TakesWhatArrivedBeforeAndAfterItAndReportsExceptions) {
  testing::TestDomain domain;
  Participant a(DomainOptions{domain.id(), {}});
  Participant b(DomainOptions{domain.id(), {}});
  Writer<armstack_CancelRequest> writer(a, "test/listened", profile("command"));
  Reader<armstack_CancelRequest> reader(b, "test/listened", profile("command"));
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  ASSERT_TRUE(reader.wait_for_writers(1, 10s));
  armstack_CancelRequest early{};
  early.goal_id = 1;
  writer.write(early);
  // Wait until the early sample is in the reader, before the listener exists.
  WaitSet waitset(b);
  waitset.attach(reader.condition(), 1);
  ASSERT_FALSE(waitset.wait(10s).empty());

  std::mutex mutex;
  std::condition_variable cv;
  std::vector<uint64_t> seen;
  std::atomic<int> errors{0};
  {
    const DataAvailableListener listener(
        reader.handle(),
        [&] {
          reader.take_each([&](const armstack_CancelRequest& c, const dds_sample_info_t&) {
            if (c.goal_id == 3) throw std::runtime_error("bad sample");
            const std::lock_guard lock(mutex);
            seen.push_back(c.goal_id);
            cv.notify_all();
          });
        },
        [&](const std::string& what) {
          EXPECT_EQ(what, "bad sample");
          const std::lock_guard lock(mutex);
          ++errors;
          cv.notify_all();
        });
    {
      const std::lock_guard lock(mutex);
      EXPECT_EQ(seen, std::vector<uint64_t>{1});  // drained on installation, synchronously
    }
    // One at a time: an exception ends the callback's batch.
    const auto send_and_wait = [&](uint64_t id, const std::function<bool()>& arrived) {
      armstack_CancelRequest c{};
      c.goal_id = id;
      writer.write(c);
      std::unique_lock lock(mutex);
      return cv.wait_for(lock, 10s, arrived);
    };
    ASSERT_TRUE(send_and_wait(2, [&] { return seen.size() == 2; }));
    ASSERT_TRUE(send_and_wait(3, [&] { return errors.load() == 1; }));
    ASSERT_TRUE(send_and_wait(4, [&] { return seen.size() == 3; }));
    const std::lock_guard lock(mutex);
    EXPECT_EQ(seen, (std::vector<uint64_t>{1, 2, 4}));
  }
  // Removed: later samples stay in the reader.
  armstack_CancelRequest late{};
  late.goal_id = 5;
  writer.write(late);
  ASSERT_FALSE(waitset.wait(10s).empty());
  std::vector<uint64_t> left;
  reader.take_each([&](const armstack_CancelRequest& c, const dds_sample_info_t&) {
    left.push_back(c.goal_id);
  });
  EXPECT_EQ(left, std::vector<uint64_t>{5});
  EXPECT_EQ(seen.size(), 3u);
}

// Liveliness changes come one writer at a time from the listener's
// installation on, even when writers matched (and asserted) before it: those
// earlier changes must not fold into the first report of a later loss.
TEST(DdsListener, ReportsEachWritersLivelinessChangeFromItsInstallation) {
  testing::TestDomain domain;
  Participant a(DomainOptions{domain.id(), {}});
  Participant b(DomainOptions{domain.id(), {}});
  Reader<armstack_CancelRequest> reader(b, "test/lively", profile("command"));
  const Entity topic(check(
      dds_create_topic(a.handle(), &armstack_CancelRequest_desc, "test/lively", nullptr, nullptr),
      "create topic"));
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_liveliness(qos, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(200));
  const Entity kept(check(dds_create_writer(a.handle(), topic.handle(), qos, nullptr), "writer"));
  const Entity lost(check(dds_create_writer(a.handle(), topic.handle(), qos, nullptr), "writer"));
  dds_delete_qos(qos);
  ASSERT_TRUE(reader.wait_for_writers(2, 10s));
  // Each writes once (asserting its liveliness); wait until both samples are in.
  std::map<uint64_t, dds_instance_handle_t> handle_of;  // goal id -> writer, as the reader knows it
  for (uint64_t id : {1, 2}) {
    armstack_CancelRequest c{};
    c.goal_id = id;
    ASSERT_EQ(dds_write(id == 1 ? kept.handle() : lost.handle(), &c), DDS_RETCODE_OK);
  }
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (handle_of.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    reader.take_each([&](const armstack_CancelRequest& c, const dds_sample_info_t& info) {
      handle_of[c.goal_id] = info.publication_handle;
    });
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(handle_of.size(), 2u);

  struct Change {
    dds_instance_handle_t writer;
    int32_t alive_change, not_alive_change;
  };
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<Change> changes;
  const DataAvailableListener listener(
      reader.handle(), [] {}, {},
      [&](const dds_liveliness_changed_status_t& s) {
        const std::lock_guard lock(mutex);
        changes.push_back(
            {s.last_publication_handle, s.alive_count_change, s.not_alive_count_change});
        cv.notify_all();
      });
  // `kept` keeps asserting; `lost` falls silent and loses its 200 ms lease.
  std::atomic<bool> stop{false};
  std::thread asserter([&] {
    while (!stop) {
      (void)dds_assert_liveliness(kept.handle());
      std::this_thread::sleep_for(20ms);
    }
  });
  {
    std::unique_lock lock(mutex);
    EXPECT_TRUE(cv.wait_for(lock, 10s, [&] { return !changes.empty(); }));
  }
  stop = true;
  asserter.join();
  const std::lock_guard lock(mutex);
  ASSERT_FALSE(changes.empty());
  EXPECT_EQ(changes.front().writer, handle_of[2]) << "the silent writer";
  EXPECT_EQ(changes.front().alive_change, -1);
  EXPECT_EQ(changes.front().not_alive_change, 1);
}

TEST(DdsParticipant, BadConfigIsATypedErrorNamingTheConfig) {
  testing::TestDomain domain;
  try {
    Participant p(DomainOptions{
        domain.id(),
        "<CycloneDDS><Domain><General><NoSuchThing/></General></Domain></CycloneDDS>"});
    FAIL() << "bad config accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("deployment config"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace armstack::dds
