#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/recording/endpoint.hpp"
#include "armstack/replay/raw_writer.hpp"

namespace armstack::recording {
namespace {

std::string armstack_idl() {
  std::ifstream in(std::string(ARMSTACK_SOURCE_DIR) + "/idl/armstack.idl");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(StampLayout, FoundForStackTypesAndNotForOthers) {
  const auto lib = dyntype::parse_idl(armstack_idl(), {"armstack::JointState"});
  EXPECT_TRUE(stamp_layout(lib).has_value());
  EXPECT_TRUE(is_keyed(lib));
  const auto other = dyntype::parse_idl("module m { @final struct S { int64 a; uint64 b; }; };");
  EXPECT_FALSE(stamp_layout(other).has_value());
  EXPECT_FALSE(is_keyed(other));
}

TEST(ReadSeq, ReadsStampSeqInEveryEncoding) {
  const auto lib = dyntype::parse_idl(armstack_idl(), {"armstack::JointState"});
  const dyntype::Codec codec(lib);
  nlohmann::ordered_json v = {{"stamp", {{"source_time_ns", 123}, {"seq", 0x0102030405060708ull}}},
                              {"joint", 2},
                              {"position_rad", 0.5},
                              {"velocity", 0.0},
                              {"motor_torque_nm", 0.0},
                              {"current_a", 0.0},
                              {"braked", false}};
  const auto layout = stamp_layout(lib);
  ASSERT_TRUE(layout);
  for (auto version : {dyntype::XcdrVersion::xcdr1, dyntype::XcdrVersion::xcdr2}) {
    for (bool be : {false, true}) {
      const auto bytes = codec.encode(v, {version, be});
      EXPECT_EQ(read_seq(bytes, *layout), 0x0102030405060708ull);
    }
  }
  const auto bytes = codec.encode(v);
  EXPECT_FALSE(read_seq(std::span(bytes).first(10), *layout));
  std::vector<uint8_t> bad = bytes;
  bad[1] = 0x02;  // parameter list: not handled
  EXPECT_FALSE(read_seq(bad, *layout));
}

TEST(ReadSeq, AppendableTypesHaveDheaders) {
  const auto lib = dyntype::parse_idl(
      "module armstack { @appendable struct Stamp { int64 source_time_ns; uint64 seq; };"
      " @appendable struct T { Stamp stamp; double x; }; };",
      {"armstack::T"});
  const auto layout = stamp_layout(lib);
  ASSERT_TRUE(layout);
  EXPECT_TRUE(layout->top_appendable);
  EXPECT_TRUE(layout->stamp_appendable);
  const dyntype::Codec codec(lib);
  const nlohmann::ordered_json v = {{"stamp", {{"source_time_ns", -5}, {"seq", 42}}}, {"x", 1.5}};
  EXPECT_EQ(read_seq(codec.encode(v, {dyntype::XcdrVersion::xcdr2, false}), *layout), 42u);
  EXPECT_EQ(read_seq(codec.encode(v, {dyntype::XcdrVersion::xcdr1, false}), *layout), 42u);
}

TEST(ChannelMetadata, TheReplayContract) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  dds_qset_deadline(q, DDS_MSECS(20));
  const WriterQos w = writer_qos_from(q);
  dds_delete_qos(q);
  const auto m = channel_metadata("armstack::GoalStatus", w, false);
  EXPECT_EQ(m, (log::StringMap{{"dds.type_name", "armstack::GoalStatus"},
                               {"dds.reliability", "reliable"},
                               {"dds.durability", "transient_local"},
                               {"dds.history_depth", "64"},
                               {"dds.keyed", "false"},
                               {"dds.deadline_ns", "20000000"}}));

  dds_qos_t* h = dds_create_qos();
  dds_qset_reliability(h, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_liveliness(h, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  const WriterQos hw = writer_qos_from(h);
  dds_delete_qos(h);
  const auto hm = channel_metadata("armstack::ServiceHealth", hw, true);
  EXPECT_EQ(hm.at("dds.reliability"), "best_effort");
  EXPECT_EQ(hm.at("dds.durability"), "volatile");
  EXPECT_EQ(hm.at("dds.liveliness_lease_ns"), "1000000000");
  EXPECT_EQ(hm.at("dds.keyed"), "true");
  EXPECT_FALSE(hm.contains("dds.deadline_ns"));

  // The reader: best effort keeps at least 1000 samples.
  dds_qos_t* r = reader_qos_for(hw);
  dds_history_kind_t kind{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(r, &kind, &depth));
  EXPECT_EQ(kind, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1000);
  dds_delete_qos(r);
  r = reader_qos_for(w);
  ASSERT_TRUE(dds_qget_history(r, &kind, &depth));
  EXPECT_EQ(kind, DDS_HISTORY_KEEP_ALL);
  dds_durability_kind_t dur{};
  ASSERT_TRUE(dds_qget_durability(r, &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_delete_qos(r);
}

// What the recorder writes, the replay reads back into the same writer QoS:
// a keep-all writer is recorded with depth 0 and must replay as keep-all.
TEST(ChannelMetadata, ReplayRecreatesKeepAllAndKeepLastWriters) {
  for (const bool keep_all : {true, false}) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, 64);
    const WriterQos w = writer_qos_from(q);
    dds_delete_qos(q);
    const dds::QosProfile p = replay::qos_from_metadata(channel_metadata("T", w, false));
    EXPECT_EQ(p.keep_all, keep_all);
    const dds::Qos replayed(p, dds::EndpointKind::writer);
    dds_history_kind_t kind{};
    int32_t depth = 0;
    ASSERT_TRUE(dds_qget_history(replayed.get(), &kind, &depth));
    EXPECT_EQ(kind, keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST);
    if (!keep_all) {
      EXPECT_EQ(depth, 64);
    }
    dds_durability_kind_t dur{};
    ASSERT_TRUE(dds_qget_durability(replayed.get(), &dur));
    EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  try {
    (void)replay::qos_from_metadata({{"dds.history_depth", "-1"}});
    FAIL() << "a negative depth was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dds.history_depth out of range: -1"), std::string::npos)
        << e.what();
  }
}

TEST(TopicFilter, IncludeAndExclude) {
  const TopicFilter all("", "");
  EXPECT_TRUE(all.matches("arm3r/goal"));
  const TopicFilter f("arm3r/.*", ".*health");
  EXPECT_TRUE(f.matches("arm3r/goal"));
  EXPECT_FALSE(f.matches("arm3r/health"));
  EXPECT_FALSE(f.matches("fivebar/goal"));
  EXPECT_THROW(TopicFilter("(", ""), std::invalid_argument);
}

TEST(SplitFileName, NumbersFiles) {
  EXPECT_EQ(split_file_name("/tmp/run.mcap", 1), "/tmp/run_0001.mcap");
  EXPECT_EQ(split_file_name("run", 12), "run_0012.mcap");
}

}  // namespace
}  // namespace armstack::recording
