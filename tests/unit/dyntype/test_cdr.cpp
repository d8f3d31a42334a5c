// Decoding the bytes Cyclone writes for the project's topic types (and the
// test types) with the model alone, encoding them back, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "armstack.h"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/typeobject.hpp"
#include "dyntest.h"
#include "test_util.hpp"

namespace armstack::dyntype {
namespace {

using ojson = nlohmann::ordered_json;

template <class T>
void borrow(T& seq, auto* data, size_t n) {
  seq._buffer = data;
  seq._length = seq._maximum = static_cast<uint32_t>(n);
  seq._release = false;
}

// The decode error `fn` throws (or an empty one when it does not).
template <class Fn>
DecodeError decode_error(Fn&& fn) {
  try {
    fn();
  } catch (const DecodeError& e) {
    return e;
  }
  ADD_FAILURE() << "no DecodeError";
  return DecodeError(0, "", "none");
}

class DyntypeCdr : public testing::DdsTest {
 protected:
  // The codec for a topic type, from its own type information.
  Codec codec(const dds_topic_descriptor_t* desc) {
    return Codec(library_from_entity(topic(desc, "dyntype/c" + std::to_string(++topics_))));
  }

  std::vector<uint8_t> goal_status_bytes() {
    armstack_GoalStatus s{};
    s.stamp.source_time_ns = 1700000000123456789;
    s.stamp.seq = 7;
    s.goal_id = 42;
    s.state = armstack_GOAL_EXECUTING;
    s.reason = armstack_REASON_TIMEOUT;
    std::strcpy(s.text, "tracking \"P2\" \xc3\xa9");  // é
    std::strcpy(s.stage, "controller");
    s.progress = 0.25;
    s.trajectory_start_ns = -5;
    s.joint_mask = 5;
    return serialized(&armstack_GoalStatus_desc, "dyntype/gs" + std::to_string(++topics_), &s);
  }

  std::vector<double> times_{0.0, 0.5, 1.0};
  std::vector<double> positions_{0.1, -0.2, 0.3, 0.4, 0.5, 0.6};
  std::vector<double> accelerations_{NAN, INFINITY, -INFINITY, -0.0, 1e-310, 1.5};

  std::vector<uint8_t> joint_trajectory_bytes() {
    armstack_JointTrajectory t{};
    t.stamp = {11, 12};
    t.goal_id = 3;
    t.goal_stamp = {9, 1};
    t.start_time_ns = 0;
    t.plan_seq = 2;
    t.joint_count = 2;
    borrow(t.time_from_start_s, times_.data(), times_.size());
    borrow(t.positions, positions_.data(), positions_.size());
    borrow(t.accelerations, accelerations_.data(), accelerations_.size());
    return serialized(&armstack_JointTrajectory_desc, "dyntype/jt" + std::to_string(++topics_), &t);
  }

  int topics_ = 0;
};

TEST_F(DyntypeCdr, GoalStatusToJsonAndRow) {
  const std::vector<uint8_t> bytes = goal_status_bytes();
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01) << "Cyclone writes XCDR1 little-endian for @final types";
  const Codec c = codec(&armstack_GoalStatus_desc);

  const ojson j = c.to_json(bytes);
  EXPECT_EQ(j.dump(), R"({"stamp":{"source_time_ns":1700000000123456789,"seq":7},"goal_id":42,)"
                      R"("state":"GOAL_EXECUTING","reason":"REASON_TIMEOUT",)"
                      R"("text":"tracking \"P2\" é","stage":"controller","progress":0.25,)"
                      R"("trajectory_start_ns":-5,"joint_mask":5})");

  const FlatRow row = c.to_row(bytes);
  EXPECT_EQ(row.columns, (std::vector<std::string>{"stamp.source_time_ns", "stamp.seq", "goal_id",
                                                   "state", "reason", "text", "stage", "progress",
                                                   "trajectory_start_ns", "joint_mask"}));
  EXPECT_EQ(row.values, (std::vector<std::string>{
                            "1700000000123456789", "7", "42", "GOAL_EXECUTING", "REASON_TIMEOUT",
                            "tracking \"P2\" \xc3\xa9", "controller", "0.25", "-5", "5"}));

  // The encoder writes exactly what Cyclone wrote.
  EXPECT_EQ(c.encode(j), bytes);
  EXPECT_EQ(c.encode(nlohmann::json::parse(j.dump())), bytes);
}

TEST_F(DyntypeCdr, JointTrajectorySequencesAndSpecialFloats) {
  const std::vector<uint8_t> bytes = joint_trajectory_bytes();
  const Codec c = codec(&armstack_JointTrajectory_desc);
  const ojson j = c.to_json(bytes);
  EXPECT_EQ(j["stamp"]["seq"], 12);
  EXPECT_EQ(j["goal_stamp"]["source_time_ns"], 9);
  EXPECT_EQ(j["joint_count"], 2);
  EXPECT_EQ(j["time_from_start_s"], ojson::parse("[0.0, 0.5, 1.0]"));
  EXPECT_EQ(j["positions"], ojson::parse("[0.1, -0.2, 0.3, 0.4, 0.5, 0.6]"));
  EXPECT_EQ(j["velocities"], ojson::array());
  ASSERT_EQ(j["accelerations"].size(), 6u);
  EXPECT_TRUE(std::isnan(j["accelerations"][0].get<double>()));
  EXPECT_EQ(j["accelerations"][1].get<double>(), INFINITY);
  EXPECT_TRUE(std::signbit(j["accelerations"][3].get<double>()));
  EXPECT_EQ(j["accelerations"][4].get<double>(), 1e-310);

  const FlatRow row = c.to_row(bytes);
  std::vector<std::string> expected_columns{
      "stamp.source_time_ns", "stamp.seq",     "goal_id",  "goal_stamp.source_time_ns",
      "goal_stamp.seq",       "start_time_ns", "plan_seq", "joint_count"};
  std::vector<std::string> expected_values{"11", "12", "3", "9", "1", "0", "2", "2"};
  for (size_t i = 0; i < times_.size(); ++i) {
    expected_columns.push_back("time_from_start_s[" + std::to_string(i) + "]");
  }
  expected_values.insert(expected_values.end(), {"0", "0.5", "1"});
  for (size_t i = 0; i < positions_.size(); ++i) {
    expected_columns.push_back("positions[" + std::to_string(i) + "]");
  }
  expected_values.insert(expected_values.end(), {"0.1", "-0.2", "0.3", "0.4", "0.5", "0.6"});
  // No velocities: an empty sequence has no columns.
  for (size_t i = 0; i < accelerations_.size(); ++i) {
    expected_columns.push_back("accelerations[" + std::to_string(i) + "]");
  }
  expected_values.insert(expected_values.end(), {"nan", "inf", "-inf", "-0", "1e-310", "1.5"});
  EXPECT_EQ(row.columns, expected_columns);
  EXPECT_EQ(row.values, expected_values);

  EXPECT_EQ(c.encode(j), bytes);
}

TEST_F(DyntypeCdr, JointStateServiceHealthAndIkReply) {
  armstack_JointState js{};
  js.stamp = {5, 6};
  js.joint = 2;
  js.position_rad = -1.25;
  js.velocity = 0.5;
  js.motor_torque_nm = 3.0;
  js.current_a = 0;
  js.braked = true;
  const auto js_bytes = serialized(&armstack_JointState_desc, "dyntype/js", &js);
  const Codec jsc = codec(&armstack_JointState_desc);
  EXPECT_EQ(jsc.to_json(js_bytes).dump(),
            R"({"stamp":{"source_time_ns":5,"seq":6},"joint":2,"position_rad":-1.25,)"
            R"("velocity":0.5,"motor_torque_nm":3.0,"current_a":0.0,"braked":true})");
  EXPECT_EQ(jsc.to_row(js_bytes).values,
            (std::vector<std::string>{"5", "6", "2", "-1.25", "0.5", "3", "0", "true"}));
  EXPECT_EQ(jsc.encode(jsc.to_json(js_bytes)), js_bytes);

  armstack_ServiceHealth sh{};
  sh.stamp = {1, 2};
  std::strcpy(sh.service, "planner");
  sh.instance = 4242;
  sh.state = armstack_SERVICE_DEGRADED;
  sh.joint_mask = 0;
  sh.restarts = 3;
  std::strcpy(sh.detail, "");
  sh.loop = {10.5, 20.25, 99.0, 4.5, 8.25, 1, 1000};
  std::strcpy(sh.identity, "planner");
  const auto sh_bytes = serialized(&armstack_ServiceHealth_desc, "dyntype/sh", &sh);
  const Codec shc = codec(&armstack_ServiceHealth_desc);
  EXPECT_EQ(shc.to_json(sh_bytes).dump(),
            R"({"stamp":{"source_time_ns":1,"seq":2},"service":"planner","instance":4242,)"
            R"("state":"SERVICE_DEGRADED","joint_mask":0,"restarts":3,"detail":"",)"
            R"("loop":{"period_p50_us":10.5,"period_p99_us":20.25,"period_max_us":99.0,)"
            R"("jitter_p99_us":4.5,"jitter_max_us":8.25,)"
            R"("overruns":1,"iterations":1000},"identity":"planner"})");
  const FlatRow sh_row = shc.to_row(sh_bytes);
  EXPECT_EQ(sh_row.columns.back(), "identity");
  EXPECT_EQ(sh_row.values.back(), "planner");
  EXPECT_EQ(sh_row.columns[7], "detail");
  EXPECT_EQ(sh_row.values[7], "");
  EXPECT_EQ(shc.encode(shc.to_json(sh_bytes)), sh_bytes);

  std::vector<double> q1{0.1, 0.2, 0.3}, qd1{1.0}, q2{-0.1, -0.2, -0.3};
  armstack_IkSolution solutions[2]{};
  solutions[0].branch_a = 1;
  solutions[0].branch_b = -1;
  solutions[0].elbow_up = true;
  solutions[0].within_limits = true;
  borrow(solutions[0].q, q1.data(), q1.size());
  borrow(solutions[0].qd, qd1.data(), qd1.size());
  solutions[1].branch_a = -1;
  borrow(solutions[1].q, q2.data(), q2.size());
  armstack_IkReply reply{};
  reply.stamp = {3, 4};
  reply.request_id = 77;
  reply.ok = true;
  reply.error_code = armstack_REASON_NONE;
  std::strcpy(reply.error_message, "ok");
  borrow(reply.solutions, solutions, 2);
  const auto reply_bytes = serialized(&armstack_IkReply_desc, "dyntype/ik", &reply);
  const Codec ikc = codec(&armstack_IkReply_desc);
  const ojson rj = ikc.to_json(reply_bytes);
  EXPECT_EQ(rj["solutions"].dump(),
            R"([{"branch_a":1,"branch_b":-1,"elbow_up":true,"within_limits":true,)"
            R"("q":[0.1,0.2,0.3],"qd":[1.0],"qdd":[]},)"
            R"({"branch_a":-1,"branch_b":0,"elbow_up":false,"within_limits":false,)"
            R"("q":[-0.1,-0.2,-0.3],"qd":[],"qdd":[]}])");
  const FlatRow rr = ikc.to_row(reply_bytes);
  const auto it = std::find(rr.columns.begin(), rr.columns.end(), "solutions[1].q[2]");
  ASSERT_NE(it, rr.columns.end());
  EXPECT_EQ(rr.values[static_cast<size_t>(it - rr.columns.begin())], "-0.3");
  EXPECT_EQ(ikc.encode(rj), reply_bytes);
}

TEST_F(DyntypeCdr, EveryPrimitiveTypedefArrayAndSmallEnum) {
  dyntest_AllKinds a{};
  a.b = true;
  a.o = 200;
  a.i8 = -5;
  a.u8 = 250;
  a.c = 'A';
  a.i16 = -1234;
  a.u16 = 65000;
  a.i32 = -123456;
  a.u32 = 4000000000u;
  a.i64 = -9000000000000000000;
  a.u64 = 18000000000000000000u;
  a.f = 0.1f;
  a.d = 2.5;
  char text[] = "free text";
  a.s = text;
  std::strcpy(a.label, "twelve chars");
  for (int i = 0; i < 9; ++i) a.m[i / 3][i % 3] = i + 1;
  int16_t shorts[] = {-1, 2};
  borrow(a.shorts, shorts, 2);
  a.pts[0] = {1.5f, -1.5f};
  a.pts[1] = {0.25f, 0.75f};
  dyntest_inner_Point path[] = {{3, 4}};
  borrow(a.path, path, 1);
  char tags[2][9] = {"a", "bb"};
  borrow(a.tags, tags, 2);
  a.small = dyntest_inner_FIVE;
  for (int i = 0; i < 6; ++i) a.grid[i / 3][i % 3] = i + 1;
  dyntest_Name names[1];
  std::strcpy(names[0], "n1");
  borrow(a.names, names, 1);
  a.color = dyntest_BLUE;
  const auto bytes = serialized(&dyntest_AllKinds_desc, "dyntype/all", &a);
  const Codec c = codec(&dyntest_AllKinds_desc);
  const ojson j = c.to_json(bytes);
  // int8 arrives as char (Cyclone 0.10.2's type information): a signed number.
  EXPECT_EQ(j.dump(), R"({"b":true,"o":200,"i8":-5,"u8":250,"c":65,"i16":-1234,"u16":65000,)"
                      R"("i32":-123456,"u32":4000000000,"i64":-9000000000000000000,)"
                      R"("u64":18000000000000000000,"f":0.1,"d":2.5,"s":"free text",)"
                      R"("label":"twelve chars","m":[[1.0,2.0,3.0],[4.0,5.0,6.0],[7.0,8.0,9.0]],)"
                      R"("shorts":[-1,2],"pts":[{"x":1.5,"y":-1.5},{"x":0.25,"y":0.75}],)"
                      R"("path":[{"x":3.0,"y":4.0}],"tags":["a","bb"],"small":"FIVE",)"
                      R"("grid":[[1,2,3],[4,5,6]],"names":["n1"],"color":"BLUE"})");
  const FlatRow row = c.to_row(bytes);
  auto value = [&](const std::string& column) {
    const auto it = std::find(row.columns.begin(), row.columns.end(), column);
    return it == row.columns.end() ? std::string("<none>")
                                   : row.values[static_cast<size_t>(it - row.columns.begin())];
  };
  EXPECT_EQ(value("f"), "0.1");
  EXPECT_EQ(value("m[2][1]"), "8");
  EXPECT_EQ(value("pts[1].y"), "0.75");
  EXPECT_EQ(value("grid[1][2]"), "6");
  EXPECT_EQ(value("tags[1]"), "bb");
  EXPECT_EQ(value("small"), "FIVE");
  EXPECT_EQ(value("u64"), "18000000000000000000");
  EXPECT_EQ(row.columns.size(), 13u + 2 + 9 + 2 + 4 + 2 + 2 + 1 + 6 + 1 + 1);
  // Byte-exact, so the one-byte enum (@bit_bound(8)) is laid out as Cyclone does.
  EXPECT_EQ(c.encode(j), bytes);
}

TEST_F(DyntypeCdr, AppendableTypesAreXcdr2) {
  dyntest_Appendable a{};
  a.a = 1;
  a.d = 2.5;
  char w1[] = "x", w2[] = "yz";
  char* words[] = {w1, w2};
  borrow(a.words, words, 2);
  dyntest_Color colors[] = {dyntest_GREEN, dyntest_RED};
  borrow(a.colors, colors, 2);
  dyntest_inner_Point points[] = {{1, 2}};
  borrow(a.points, points, 1);
  a.nested.a = 7;
  char n[] = "n";
  a.nested.s = n;
  a.corners[0] = {1, 1};
  a.corners[1] = {2, 2};
  double values[] = {0.5};
  borrow(a.values, values, 1);
  a.tail = -2;
  const auto bytes = serialized(&dyntest_Appendable_desc, "dyntype/app", &a);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[1], 0x09) << "D_CDR2 little-endian";
  const Codec c = codec(&dyntest_Appendable_desc);
  const ojson j = c.to_json(bytes);
  EXPECT_EQ(j.dump(),
            R"({"a":1,"d":2.5,"words":["x","yz"],"colors":["GREEN","RED"],)"
            R"("points":[{"x":1.0,"y":2.0}],"nested":{"a":7,"s":"n"},)"
            R"("corners":[{"x":1.0,"y":1.0},{"x":2.0,"y":2.0}],"values":[0.5],"tail":-2})");
  EXPECT_EQ(c.encode(j, {XcdrVersion::xcdr2, false}), bytes);
  // XCDR1 and big-endian variants of the same value decode to it too.
  EXPECT_EQ(c.to_json(c.encode(j)), j);
  EXPECT_EQ(c.to_json(c.encode(j, {XcdrVersion::xcdr2, true})), j);
}

TEST_F(DyntypeCdr, OtherEncodingsOfTheSameSample) {
  const auto bytes = joint_trajectory_bytes();
  const Codec c = codec(&armstack_JointTrajectory_desc);
  const ojson j = c.to_json(bytes);
  for (const EncodeOptions& o :
       {EncodeOptions{XcdrVersion::xcdr1, true}, EncodeOptions{XcdrVersion::xcdr2, false},
        EncodeOptions{XcdrVersion::xcdr2, true}}) {
    const auto other = c.encode(j, o);
    EXPECT_EQ(other[1], (o.version == XcdrVersion::xcdr2 ? 0x06 : 0x00) | (o.big_endian ? 0 : 1));
    EXPECT_EQ(c.to_row(other).values, c.to_row(bytes).values);
  }
}

TEST_F(DyntypeCdr, TruncatedSamplesNameOffsetAndField) {
  const auto bytes = goal_status_bytes();
  const Codec c = codec(&armstack_GoalStatus_desc);
  const ojson full = c.to_json(bytes);
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::span<const uint8_t> prefix(bytes.data(), n);
    try {
      EXPECT_EQ(c.to_json(prefix), full) << n;  // only alignment padding was cut
      EXPECT_GT(n, bytes.size() - 4) << "decoded a prefix that cuts joint_mask";
    } catch (const DecodeError& e) {
      EXPECT_LE(e.offset(), n);
    }
  }
  EXPECT_STREQ(decode_error([&] { (void)c.to_json(std::span(bytes.data(), 3)); }).what(),
               "offset 0: a sample of 3 bytes has no 4-byte encapsulation header");
  const DecodeError mid = decode_error([&] { (void)c.to_json(std::span(bytes.data(), 30)); });
  EXPECT_EQ(mid.offset(), 28u);
  EXPECT_EQ(mid.path(), "state");
  EXPECT_STREQ(mid.what(), "offset 28 (state): need 4 bytes for enum, 2 left");

  const auto jt = joint_trajectory_bytes();
  const Codec jc = codec(&armstack_JointTrajectory_desc);
  // Sequence lengths are checked against the bytes left before decoding.
  const DecodeError seq = decode_error([&] { (void)jc.to_row(std::span(jt.data(), 120)); });
  EXPECT_EQ(seq.offset(), 92u);
  EXPECT_EQ(seq.path(), "positions");
  EXPECT_STREQ(seq.what(),
               "offset 92 (positions): a sequence of 6 elements needs at least 48 bytes, 24 left");
}

TEST_F(DyntypeCdr, TruncationInsideNestedSequencesNamesTheElement) {
  std::vector<double> q{0.1, 0.2, 0.3};
  armstack_IkSolution solutions[2]{};
  borrow(solutions[0].q, q.data(), q.size());
  borrow(solutions[1].qd, q.data(), q.size());
  armstack_IkReply reply{};
  std::strcpy(reply.error_message, "bad");
  borrow(reply.solutions, solutions, 2);
  const auto bytes = serialized(&armstack_IkReply_desc, "dyntype/trunc", &reply);
  const Codec c = codec(&armstack_IkReply_desc);
  std::set<std::string> paths;
  for (size_t n = 0; n + 4 <= bytes.size(); ++n) {
    try {
      (void)c.to_json(std::span(bytes.data(), n));
    } catch (const DecodeError& e) {
      paths.insert(e.path());
    }
  }
  // A cut in the first elements fails the up-front length check of
  // "solutions"; later cuts name the element and member.
  for (const char* p : {"", "stamp.source_time_ns", "error_message", "solutions",
                        "solutions[0].qdd", "solutions[1].branch_a", "solutions[1].within_limits",
                        "solutions[1].q", "solutions[1].qd", "solutions[1].qdd"}) {
    EXPECT_EQ(paths.count(p), 1u) << p;
  }
}

TEST_F(DyntypeCdr, CorruptedSamplesAreRejectedWithoutHugeAllocations) {
  const auto good = goal_status_bytes();
  const Codec c = codec(&armstack_GoalStatus_desc);
  auto patched = [&](size_t at, uint32_t v) {
    auto b = good;
    std::memcpy(b.data() + at, &v, 4);  // little-endian host and sample
    return b;
  };

  auto e = decode_error([&] { (void)c.to_json(patched(36, 0xFFFFFFF0u)); });
  EXPECT_EQ(e.offset(), 36u);
  EXPECT_EQ(e.path(), "text");
  EXPECT_NE(std::string(e.what()).find("string length 4294967280 exceeds the"), std::string::npos)
      << e.what();

  e = decode_error([&] { (void)c.to_json(patched(28, 99)); });
  EXPECT_STREQ(e.what(), "offset 28 (state): value 99 is not an enumerator of armstack::GoalState");

  uint32_t text_length = 0;
  std::memcpy(&text_length, good.data() + 36, 4);
  auto no_nul = good;
  no_nul[40 + text_length - 1] = 'x';
  e = decode_error([&] { (void)c.to_row(no_nul); });
  EXPECT_EQ(e.offset(), 40 + text_length - 1);
  EXPECT_NE(std::string(e.what()).find("not NUL-terminated"), std::string::npos);

  auto inner_nul = good;
  inner_nul[42] = 0;
  e = decode_error([&] { (void)c.to_json(inner_nul); });
  EXPECT_STREQ(e.what(), "offset 42 (text): string contains a NUL");

  e = decode_error([&] { (void)c.to_json(patched(36, 0)); });
  EXPECT_NE(std::string(e.what()).find("string length 0"), std::string::npos);

  auto header = good;
  header[1] = 0x03;
  EXPECT_STREQ(decode_error([&] { (void)c.to_json(header); }).what(),
               "offset 0: parameter-list encoding (@mutable types) is not supported");
  header[0] = 0x12;
  header[1] = 0x34;
  EXPECT_STREQ(decode_error([&] { (void)c.to_json(header); }).what(),
               "offset 0: unknown encapsulation 0x1234");

  // A bound the bytes break: the same sample read with a tighter type.
  TypeLibrary tight = c.library();
  auto status = std::get<StructType>(tight.at("armstack::GoalStatus"));
  status.members[4].type = TypeRef::string(10);
  TypeLibrary rebuilt;
  rebuilt.top_level = tight.top_level;
  for (const auto& [name, def] : tight.types()) {
    rebuilt.add(name == "armstack::GoalStatus" ? TypeDef(status) : def);
  }
  e = decode_error([&] { (void)Codec(rebuilt).to_json(good); });
  EXPECT_STREQ(e.what(), "offset 36 (text): string of 16 characters exceeds its bound 10");

  // A sequence count far beyond the bytes: rejected before any allocation.
  const auto jt = joint_trajectory_bytes();
  const Codec jc = codec(&armstack_JointTrajectory_desc);
  auto huge = jt;
  const uint32_t count = 0x7FFFFFFF;
  std::memcpy(huge.data() + 64, &count, 4);
  e = decode_error([&] { (void)jc.to_json(huge); });
  EXPECT_EQ(e.offset(), 64u);
  EXPECT_EQ(e.path(), "time_from_start_s");
  EXPECT_NE(std::string(e.what()).find("a sequence of 2147483647 elements needs at least "
                                       "17179869176 bytes"),
            std::string::npos)
      << e.what();

  armstack_JointState js{};
  js.braked = true;
  auto js_bytes = serialized(&armstack_JointState_desc, "dyntype/bool", &js);
  const Codec jsc = codec(&armstack_JointState_desc);
  ASSERT_EQ(js_bytes[60], 1);
  js_bytes[60] = 7;
  EXPECT_STREQ(decode_error([&] { (void)jsc.to_json(js_bytes); }).what(),
               "offset 60 (braked): boolean byte is 7, not 0 or 1");
}

TEST_F(DyntypeCdr, RandomCorruptionNeverCrashes) {
  const Codec gs = codec(&armstack_GoalStatus_desc);
  const Codec jt = codec(&armstack_JointTrajectory_desc);
  const std::vector<std::pair<const Codec*, std::vector<uint8_t>>> cases{
      {&gs, goal_status_bytes()}, {&jt, joint_trajectory_bytes()}};
  std::mt19937 rng(12345);
  int decoded = 0, rejected = 0;
  for (const auto& [codec_ptr, good] : cases) {
    for (int i = 0; i < 3000; ++i) {
      auto b = good;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) {
        b[rng() % b.size()] = static_cast<uint8_t>(rng());
      }
      if (rng() % 4 == 0) b.resize(rng() % b.size());
      try {
        (void)codec_ptr->to_json(b);
        (void)codec_ptr->to_row(b);
        ++decoded;
      } catch (const DecodeError&) {
        ++rejected;
      }
    }
  }
  EXPECT_GT(decoded, 0);
  EXPECT_GT(rejected, 0);
}

TEST(DyntypeCodec, DeepNestingIsLimited) {
  TypeLibrary lib;
  lib.top_level = "Node";
  lib.add(StructType{
      "Node", Extensibility::final_, {{"kids", TypeRef::sequence(TypeRef::named("Node")), false}}});
  const Codec c(lib);
  std::vector<uint8_t> bytes{0, 1, 0, 0};
  for (int i = 0; i < 150; ++i) bytes.insert(bytes.end(), {1, 0, 0, 0});
  bytes.insert(bytes.end(), {0, 0, 0, 0});
  const DecodeError e = decode_error([&] { (void)c.to_json(bytes); });
  EXPECT_NE(std::string(e.what()).find("nested deeper than 100"), std::string::npos) << e.what();
  // Shallow trees decode.
  const std::vector<uint8_t> two{0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(c.to_json(two).dump(), R"({"kids":[{"kids":[]}]})");
}

TEST(DyntypeCodec, InvalidUtf8BecomesReplacementCharacters) {
  TypeLibrary lib;
  lib.top_level = "S";
  lib.add(StructType{"S", Extensibility::final_, {{"s", TypeRef::string(), false}}});
  const Codec c(lib);
  ojson j;
  j["s"] = std::string("ok \xff\xc3(\xe2\x82\xac");  // bad, truncated, then a valid euro sign
  const auto bytes = c.encode(j);
  EXPECT_EQ(c.to_json(bytes)["s"], "ok \xef\xbf\xbd\xef\xbf\xbd(\xe2\x82\xac");
  EXPECT_NO_THROW((void)c.to_json(bytes).dump());
  EXPECT_EQ(c.to_row(bytes).values[0], "ok \xef\xbf\xbd\xef\xbf\xbd(\xe2\x82\xac");
}

TEST(DyntypeCodec, EncoderErrorsNameTheField) {
  TypeLibrary lib;
  lib.top_level = "m::S";
  lib.add(EnumType{"m::E", 32, {{"A", 0}, {"B", 1}}});
  lib.add(StructType{
      "m::Inner", Extensibility::final_, {{"v", TypeRef::primitive(Primitive::uint8), false}}});
  lib.add(StructType{"m::S",
                     Extensibility::final_,
                     {{"e", TypeRef::named("m::E"), false},
                      {"inner", TypeRef::named("m::Inner"), false},
                      {"q", TypeRef::sequence(TypeRef::primitive(Primitive::float64), 2), false},
                      {"a", TypeRef::array(TypeRef::primitive(Primitive::int16), {2}), false}}});
  const Codec c(lib);
  auto error = [&](const char* text) -> std::string {
    try {
      (void)c.encode(ojson::parse(text));
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error(R"({"e":"A","inner":{"v":1},"q":[],"a":[1,2]})"), "no error");
  EXPECT_EQ(error(R"({"e":"A","inner":{"v":256},"q":[],"a":[1,2]})"),
            "inner.v: value 256 is out of range for uint8");
  EXPECT_EQ(error(R"({"e":"C","inner":{"v":1},"q":[],"a":[1,2]})"),
            "e: 'C' is not an enumerator of m::E");
  EXPECT_EQ(error(R"({"e":"A","inner":{},"q":[],"a":[1,2]})"), "inner.v: missing");
  EXPECT_EQ(error(R"({"e":"A","inner":{"v":1},"q":[1,2,3],"a":[1,2]})"),
            "q: 3 elements exceed the bound 2");
  EXPECT_EQ(error(R"({"e":"A","inner":{"v":1},"q":[],"a":[1]})"),
            "a: expected an array of 2, got array of 1");
  EXPECT_EQ(error(R"({"e":"A","inner":{"v":1},"q":["x"],"a":[1,2]})"),
            "q[0]: expected a number, got string");
  EXPECT_EQ(error(R"({"e":"A","inner":{"v":1},"q":[],"a":[1,2],"extra":0})"),
            "sample: unknown member 'extra' of m::S");
  const auto bytes = c.encode(ojson::parse(R"({"e":1,"inner":{"v":9},"q":[0.5],"a":[-1,2]})"));
  EXPECT_EQ(c.to_json(bytes).dump(), R"({"e":"B","inner":{"v":9},"q":[0.5],"a":[-1,2]})");

  TypeLibrary m2;
  m2.top_level = "M";
  m2.add(StructType{
      "M", Extensibility::mutable_, {{"x", TypeRef::primitive(Primitive::int32), false}}});
  EXPECT_THROW(Codec{m2}, Error);
}

}  // namespace
}  // namespace armstack::dyntype
