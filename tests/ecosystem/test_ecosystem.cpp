// Ecosystem check: an armstack MCAP log (real DDS samples, the recording
// contract) opened with the official MCAP reader (@mcap/core) and decoded
// with Foxglove's OMG IDL parser and CDR decoder, the way Foxglove opens it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/test_domain.hpp"
#include "node.hpp"
#include "replay_fixture.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;

TEST(Ecosystem, FoxgloveDecodersReadTheLog) {
  const auto node = testing::find_node();
  if (!node) GTEST_SKIP() << "node is not installed (scripts/setup installs nodejs and npm)";
  const std::string scripts = ARMSTACK_ECOSYSTEM_DIR;
  ASSERT_TRUE(std::filesystem::exists(scripts + "/node_modules/@mcap/core"))
      << "run scripts/setup (npm ci in tests/ecosystem) first";

  const std::string dir = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/ecosystem";
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/log.mcap";
  testing::TestDomain domain;
  const testing::RecordedLog log = testing::make_log(domain.id(), 120, file);

  const auto result = testing::run_command({*node, scripts + "/decode.mjs", file}, {}, 60s);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);

  ASSERT_EQ(doc["channels"].size(), 3u);
  for (const auto& c : doc["channels"]) {
    EXPECT_EQ(c["messageEncoding"], "cdr");
    EXPECT_EQ(c["schemaEncoding"], "omgidl");
    EXPECT_EQ(c["schemaName"], c["metadata"]["dds.type_name"]);
  }

  // The reference: the same bytes decoded with the schema through dyntype.
  log::McapReader reader(file);
  std::map<std::string, dyntype::Codec> codecs;
  for (const auto& [id, ch] : reader.channels()) {
    const log::Schema* s = reader.schema(ch.schema_id);
    codecs.emplace(ch.topic, dyntype::Codec(dyntype::parse_idl(s->data_as_text(), {s->name})));
  }

  const auto& messages = doc["messages"];
  ASSERT_EQ(messages.size(), log.messages.size());
  size_t checked = 0;
  for (size_t i = 0; i < messages.size(); ++i) {
    const auto& got = messages[i];
    const auto& sent = log.messages[i];
    ASSERT_EQ(got["topic"], sent.topic) << i;
    ASSERT_EQ(got["logTime"], std::to_string(sent.log_time)) << i;
    ASSERT_EQ(got["publishTime"], std::to_string(sent.publish_time)) << i;
    const auto& m = got["message"];
    const auto ref = codecs.at(sent.topic).to_json(sent.bytes);
    // 64-bit integers come out of the JS decoder as BigInt (strings here).
    EXPECT_EQ(m["stamp"]["source_time_ns"], std::to_string(sent.publish_time)) << i;
    EXPECT_EQ(m["stamp"]["seq"], ref["stamp"]["seq"].dump()) << i;
    if (sent.topic == testing::kJointState) {
      for (const char* f :
           {"joint", "position_rad", "velocity", "motor_torque_nm", "current_a", "braked"}) {
        EXPECT_EQ(m[f], ref[f]) << i << " " << f;
      }
      EXPECT_LE(m["joint"].get<int>(), 2);
    } else if (sent.topic == testing::kGoalStatus) {
      EXPECT_EQ(m["goal_id"], ref["goal_id"].dump()) << i;
      EXPECT_EQ(m["state"], 2) << "GOAL_EXECUTING (Foxglove gives enums as numbers)";
      EXPECT_EQ(m["text"], ref["text"]) << i;
      EXPECT_EQ(m["stage"], "controller");
      EXPECT_EQ(m["progress"], ref["progress"]) << i;
      EXPECT_EQ(m["joint_mask"], 7);
    } else {
      EXPECT_EQ(m["plan_seq"], ref["plan_seq"].dump()) << i;
      EXPECT_EQ(m["joint_count"], 3);
      for (const char* f : {"time_from_start_s", "positions", "velocities", "accelerations"}) {
        EXPECT_EQ(m[f], ref[f]) << i << " " << f;
      }
      EXPECT_GE(m["positions"].size(), 3u);
    }
    ++checked;
  }
  EXPECT_EQ(checked, log.messages.size());
  EXPECT_EQ(messages[0]["message"]["joint"], 0);
}

}  // namespace
}  // namespace armstack
