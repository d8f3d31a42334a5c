#include <gtest/gtest.h>

#include "armstack/recording/loss.hpp"

namespace armstack::recording {
namespace {

TEST(SeqTracker, ContiguousIsNoLoss) {
  SeqTracker t;
  for (uint64_t s = 5; s <= 100; ++s) t.observe(s, s);
  EXPECT_EQ(t.received(), 96u);
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_TRUE(t.gaps().empty());
}

TEST(SeqTracker, GapsAreCountedAndLateSamplesFillThem) {
  SeqTracker t;
  t.observe(1, 10);
  t.observe(2, 20);
  t.observe(6, 30);  // 3..5 missing
  EXPECT_EQ(t.lost(), 3u);
  ASSERT_EQ(t.gaps().size(), 1u);
  EXPECT_EQ(t.gaps()[0].first, 3u);
  EXPECT_EQ(t.gaps()[0].last, 5u);
  EXPECT_EQ(t.gaps()[0].log_time, 30u);
  t.observe(4, 40);  // late
  EXPECT_EQ(t.lost(), 2u);
  EXPECT_EQ(t.late(), 1u);
}

TEST(SeqTracker, StartingLateIsNoLoss) {
  SeqTracker t;
  t.observe(1000, 1);
  t.observe(1001, 2);
  EXPECT_EQ(t.lost(), 0u);
}

TEST(LossReport, MetadataAndTotals) {
  LossReport r;
  TopicLoss a;
  a.topic = "arm3r/joint_state";
  a.received = 10;
  a.written = 9;
  a.lost = 2;
  a.queue_dropped = 1;
  a.has_seq = true;
  a.writers.push_back({"0102", 10, 2, 1, 12, {{4, 5, 77}}});
  r.topics.push_back(a);
  TopicLoss b;
  b.topic = "arm3r/goal";
  b.disk_errors = 3;
  r.topics.push_back(b);
  EXPECT_EQ(r.lost(), 2u);
  EXPECT_EQ(r.queue_dropped(), 1u);
  EXPECT_EQ(r.disk_errors(), 3u);
  EXPECT_EQ(r.total(), 6u);
  const auto m = r.to_metadata();
  EXPECT_EQ(m.at("total.lost"), "2");
  EXPECT_EQ(m.at("total.disk_errors"), "3");
  EXPECT_EQ(m.at("topic.arm3r/joint_state.received"), "10");
  EXPECT_EQ(m.at("topic.arm3r/joint_state.seq_checked"), "true");
  EXPECT_EQ(m.at("writer.arm3r/joint_state.0102"), "received=10 lost=2 seq=1..12 gaps=4-5@77");
  EXPECT_NE(r.describe().find("arm3r/joint_state: received 10, lost 2"), std::string::npos)
      << r.describe();
}

}  // namespace
}  // namespace armstack::recording
