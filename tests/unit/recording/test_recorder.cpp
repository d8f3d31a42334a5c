// The recorder in one process: local writers (announced without type
// information, so the type comes from the local topic), files read back.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "armstack/dds/qos.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/recording/recorder.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack::recording {
namespace {

using namespace std::chrono_literals;

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(ARMSTACK_TEST_OUTPUT_DIR) / "recording" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  RecorderOptions options(const std::string& file) {
    RecorderOptions o;
    o.output = (dir_ / file).string();
    o.include = "rec/.*";
    o.info = {{"robot", "test"}};
    return o;
  }
  template <class Pred>
  static bool eventually(Pred pred, std::chrono::milliseconds timeout = 10s) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!pred()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(2ms);
    }
    return true;
  }

  testing::TestDomain domain_;
  dds::Participant participant_{dds::DomainOptions{domain_.id(), {}}};
  std::filesystem::path dir_;
};

armstack_JointState joint_state(uint32_t joint, double position) {
  armstack_JointState s{};
  s.joint = joint;
  s.position_rad = position;
  return s;
}

TEST_F(RecorderTest, RecordsEverySampleWithSchemaChannelAndLosses) {
  dds::Writer<armstack_JointState> writer(participant_, "rec/joint_state", dds::profile("command"));
  Recorder recorder(participant_, options("a.mcap"));
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  constexpr int kSamples = 500;
  for (int i = 0; i < kSamples; ++i) {
    auto s = joint_state(static_cast<uint32_t>(i % 3), i * 0.01);
    writer.write(s);
  }
  ASSERT_TRUE(eventually([&] { return recorder.stats().written == kSamples; }));
  recorder.stop();
  EXPECT_EQ(recorder.stats().lost, 0u);
  EXPECT_EQ(recorder.topics(), std::vector<std::string>{"rec/joint_state"});

  log::McapReader reader(recorder.files().at(0));
  reader.verify();
  ASSERT_EQ(reader.channels().size(), 1u);
  const log::Channel& ch = reader.channels().begin()->second;
  EXPECT_EQ(ch.topic, "rec/joint_state");
  EXPECT_EQ(ch.message_encoding, "cdr");
  EXPECT_EQ(ch.metadata.at("dds.type_name"), "armstack::JointState");
  EXPECT_EQ(ch.metadata.at("dds.reliability"), "reliable");
  EXPECT_EQ(ch.metadata.at("dds.durability"), "volatile");
  EXPECT_EQ(ch.metadata.at("dds.history_depth"), "16");
  EXPECT_EQ(ch.metadata.at("dds.keyed"), "true");
  const log::Schema* schema = reader.schema(ch.schema_id);
  ASSERT_NE(schema, nullptr);
  EXPECT_EQ(schema->name, "armstack::JointState");
  EXPECT_EQ(schema->encoding, "omgidl");
  EXPECT_EQ(reader.statistics().message_count, static_cast<uint64_t>(kSamples));

  const dyntype::Codec codec(
      dyntype::parse_idl(schema->data_as_text(), {.top_level = schema->name}));
  uint32_t expected = 0;
  reader.for_each_message([&](const log::MessageView& m) {
    ++expected;
    EXPECT_EQ(m.sequence, expected);
    EXPECT_GT(m.publish_time, 0u);
    EXPECT_GE(m.log_time, m.publish_time);
    const auto json =
        codec.to_json({reinterpret_cast<const uint8_t*>(m.data.data()), m.data.size()});
    EXPECT_EQ(json["stamp"]["seq"], expected);
    EXPECT_EQ(json["joint"], (expected - 1) % 3);
  });
  EXPECT_EQ(expected, static_cast<uint32_t>(kSamples));

  bool info = false, losses = false;
  for (const auto& md : reader.metadata()) {
    if (md.name == "armstack") {
      info = true;
      EXPECT_EQ(md.metadata.at("robot"), "test");
      EXPECT_TRUE(md.metadata.contains("start_time"));
      EXPECT_TRUE(md.metadata.contains("version"));
    }
    if (md.name == "losses") {
      losses = true;
      EXPECT_EQ(md.metadata.at("total.lost"), "0");
      EXPECT_EQ(md.metadata.at("total.queue_dropped"), "0");
      EXPECT_EQ(md.metadata.at("topic.rec/joint_state.received"), "500");
    }
  }
  EXPECT_TRUE(info);
  EXPECT_TRUE(losses);
}

TEST_F(RecorderTest, SequenceGapsAreLossesPerWriter) {
  dds::Topic<armstack_JointState> topic(participant_, "rec/gaps");
  const dds::Qos qos(dds::profile("command"), dds::EndpointKind::writer);
  dds::Entity w(dds_create_writer(participant_.handle(), topic.handle(), qos.get(), nullptr));
  Recorder recorder(participant_, options("gaps.mcap"));
  ASSERT_TRUE(eventually([&] { return dds::publication_matched(w.handle()) == 1; }));
  for (uint64_t seq : {1, 2, 3, 7, 8, 10}) {
    auto s = joint_state(0, 0.0);
    s.stamp.seq = seq;
    ASSERT_EQ(dds_write(w.handle(), &s), DDS_RETCODE_OK);
  }
  ASSERT_TRUE(eventually([&] { return recorder.stats().written == 6; }));
  recorder.stop();
  const LossReport r = recorder.losses();
  ASSERT_EQ(r.topics.size(), 1u);
  EXPECT_EQ(r.lost(), 4u);
  ASSERT_EQ(r.topics[0].writers.size(), 1u);
  EXPECT_EQ(r.topics[0].writers[0].gaps.size(), 2u);
  EXPECT_EQ(r.topics[0].writers[0].writer.size(), 32u);  // the GUID from discovery
}

TEST_F(RecorderTest, TransientLocalHistoryWrittenBeforeStartIsRecorded) {
  // Cyclone keeps durability_service.history (default keep-last 1) of a
  // transient-local writer for late joiners, not its history QoS: ask for 64.
  dds::Topic<armstack_GoalStatus> topic(participant_, "rec/goal_status");
  const dds::Qos base(dds::profile("status"), dds::EndpointKind::writer);
  dds_qos_t* q = dds_create_qos();
  ASSERT_EQ(dds_copy_qos(q, base.get()), DDS_RETCODE_OK);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 64, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  dds::Entity writer(dds_create_writer(participant_.handle(), topic.handle(), q, nullptr));
  dds_delete_qos(q);
  for (uint64_t i = 0; i < 3; ++i) {
    armstack_GoalStatus s{};
    s.goal_id = 100 + i;
    s.stamp.seq = i + 1;
    ASSERT_EQ(dds_write(writer.handle(), &s), DDS_RETCODE_OK);
  }
  Recorder recorder(participant_, options("tl.mcap"));
  ASSERT_TRUE(eventually([&] { return recorder.stats().written == 3; }))
      << recorder.stats().written << " topics " << recorder.topics().size();
  recorder.stop();
  log::McapReader reader(recorder.files().at(0));
  EXPECT_EQ(reader.statistics().message_count, 3u);
  EXPECT_EQ(reader.channels().begin()->second.metadata.at("dds.durability"), "transient_local");
}

TEST_F(RecorderTest, FullQueueDropsAreCounted) {
  dds::Writer<armstack_JointState> writer(participant_, "rec/drops", dds::profile("command"));
  auto o = options("drops.mcap");
  o.queue_max_bytes = 1;  // nothing fits
  Recorder recorder(participant_, o);
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  for (int i = 0; i < 50; ++i) {
    auto s = joint_state(0, 0.0);
    writer.write(s);
  }
  ASSERT_TRUE(eventually([&] { return recorder.stats().queue_dropped == 50; }));
  recorder.stop();
  EXPECT_EQ(recorder.stats().written, 0u);
  EXPECT_EQ(recorder.losses().lost(), 0u);  // the recorder's drops are not sequence gaps
  log::McapReader reader(recorder.files().at(0));
  for (const auto& md : reader.metadata()) {
    if (md.name == "losses") {
      EXPECT_EQ(md.metadata.at("total.queue_dropped"), "50");
    }
  }
}

TEST_F(RecorderTest, SplitsBySize) {
  dds::Writer<armstack_JointState> writer(participant_, "rec/split", dds::profile("command"));
  auto o = options("split.mcap");
  o.split_size_bytes = 4000;
  o.writer.chunk_size = 1000;
  Recorder recorder(participant_, o);
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  constexpr int kSamples = 2000;
  for (int i = 0; i < kSamples; ++i) {
    auto s = joint_state(0, i);
    writer.write(s);
    if (i % 100 == 0) std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(eventually([&] { return recorder.stats().written == kSamples; }));
  recorder.stop();
  const auto files = recorder.files();
  ASSERT_GE(files.size(), 2u);
  EXPECT_EQ(std::filesystem::path(files[0]).filename(), "split_0001.mcap");
  uint64_t total = 0;
  for (const auto& f : files) {
    log::McapReader reader(f);
    reader.verify();
    total += reader.statistics().message_count;
  }
  EXPECT_EQ(total, static_cast<uint64_t>(kSamples));
}

}  // namespace
}  // namespace armstack::recording
