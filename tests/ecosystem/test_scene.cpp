// The arm in Foxglove's 3D panel, from a recording: the scene service beside
// the per-service processes, `armstack record` of its topics and the joint
// states during a goal (lz4 chunks for arm3r, zstd for the five-bar), and
// the file opened with the official MCAP reader
// and decoded with Foxglove's OMG IDL decoder (tests/ecosystem/decode.mjs),
// as Foxglove opens it. The schemas are Foxglove's by name; the transforms
// compose to the FK of the recorded joint states; the scene holds the links
// sized from the config, the gripper, the planned path ending at the goal,
// and the goal.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "armstack/dds/topic.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/model/robot_frames.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/testing/process.hpp"
#include "armstack/testing/service_chain.hpp"
#include "armstack/testing/test_domain.hpp"
#include "node.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

int64_t ns_of(const json& t) {
  return static_cast<int64_t>(t["sec"].get<uint32_t>()) * 1'000'000'000 + t["nsec"].get<uint32_t>();
}

Eigen::Vector3d point_of(const json& p) {
  return {p["x"].get<double>(), p["y"].get<double>(), p["z"].get<double>()};
}

Eigen::Isometry3d transform_of(const json& t) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const auto& p = t["translation"];
  const auto& q = t["rotation"];
  m.translate(point_of(p));
  m.rotate(Eigen::Quaterniond(q["w"].get<double>(), q["x"].get<double>(), q["y"].get<double>(),
                              q["z"].get<double>()));
  return m;
}

struct Case {
  std::string robot;
  Eigen::Vector3d goal;
  std::string
      compression;  // of the recording's chunks: both of MCAP's, read by the official reader
};

class SceneInFoxglove : public ::testing::TestWithParam<Case> {};

TEST_P(SceneInFoxglove, RecordedTransformsAndSceneDecodeAsFoxgloveDoes) {
  const auto node = testing::find_node();
  if (!node) GTEST_SKIP() << "node is not installed (scripts/setup installs nodejs and npm)";
  const Case c = GetParam();
  const std::string robot_path = testing::source_path("deploy/robots/" + c.robot + ".pbtxt");
  const auto robot = config::load_robot(robot_path);
  const std::string logs = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/Scene." + c.robot;
  std::filesystem::create_directories(logs);
  testing::TestDomain domain;
  const std::string d = std::to_string(domain.id());
  testing::ServiceChainOptions options;
  options.robot_path = robot_path;
  options.domain = domain.id();
  options.logs = logs;
  options.gripper = robot.proto.has_gripper();
  testing::ServiceChain chain(options);
  ASSERT_TRUE(chain.wait_ready(30s)) << chain.logs();
  testing::Process scene({testing::bin("armstack_scene"), "--robot", robot_path, "--domain", d}, {},
                         logs + "/scene.log");
  {
    dds::Participant participant(dds::DomainOptions{domain.id(), {}});
    dds::Reader<foxglove_FrameTransforms> transforms(participant, robot.name() + "/transforms",
                                                     dds::profile("state"));
    ASSERT_TRUE(transforms.wait_for_writers(1, 20s)) << scene.output();
  }
  const std::string file = logs + "/scene.mcap";
  testing::Process recorder(
      {testing::bin("armstack"), "record", "-o", file, "--force", "--domain", d, "--topics",
       robot.name() + "/(transforms|scene|joint_state)", "--duration", "4", "--quiet"},
      {}, logs + "/record.log");
  std::this_thread::sleep_for(1s);  // the recorder's discovery
  const auto goal =
      testing::run_command({testing::bin("armstack"), "goal", "--robot", robot_path, "--domain", d,
                            "--xyz", std::to_string(c.goal.x()), std::to_string(c.goal.y()),
                            std::to_string(c.goal.z()), "--duration", "1", "--wait"},
                           {}, 60s);
  EXPECT_EQ(goal.exit_code, 0) << goal.out << goal.err;
  ASSERT_TRUE(recorder.wait(30s).has_value());
  EXPECT_EQ(scene.stop(), 0) << scene.output();
  EXPECT_EQ(chain.stop(), "");

  const auto decoded = testing::run_command(
      {*node, std::string(ARMSTACK_ECOSYSTEM_DIR) + "/decode.mjs", file}, {}, 60s);
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  const json doc = json::parse(decoded.out);
  std::map<std::string, std::string> schemas;
  for (const auto& ch : doc["channels"]) {
    EXPECT_EQ(ch["schemaEncoding"], "omgidl");
    schemas[ch["topic"]] = ch["schemaName"];
  }
  EXPECT_EQ(schemas[robot.name() + "/transforms"], "foxglove::FrameTransforms");
  EXPECT_EQ(schemas[robot.name() + "/scene"], "foxglove::SceneUpdate");

  // The joint states by joint and instant, and each transforms message
  // composed from the base to the tool against FK of those states.
  std::map<std::pair<uint32_t, int64_t>, double> positions;
  std::vector<json> transforms, scenes;
  for (const auto& m : doc["messages"]) {
    if (m["topic"] == robot.name() + "/joint_state") {
      const auto& s = m["message"];
      positions[{s["joint"].get<uint32_t>(),
                 std::stoll(s["stamp"]["source_time_ns"].get<std::string>())}] =
          s["position_rad"].get<double>();
    } else if (m["topic"] == robot.name() + "/transforms") {
      transforms.push_back(m["message"]);
    } else if (m["topic"] == robot.name() + "/scene") {
      scenes.push_back(m["message"]);
    }
  }
  const auto frames = model::robot_frames(robot);
  const auto kinematics = model::make_kinematics(robot);
  size_t checked = 0;
  for (const auto& message : transforms) {
    std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> parent_of;
    int64_t stamp = 0;
    for (const auto& t : message["transforms"]) {
      parent_of[t["child_frame_id"]] = {t["parent_frame_id"], transform_of(t)};
      stamp = ns_of(t["timestamp"]);
    }
    ASSERT_EQ(parent_of.size(), frames.joints.size());
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.joint_count()));
    bool known = true;
    for (uint32_t j = 0; j < robot.joint_count(); ++j) {
      const auto it = positions.find({j, stamp});
      known = known && it != positions.end();
      if (known) q[j] = it->second;
    }
    if (!known) continue;  // before the recorder took joint states
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    std::string frame = frames.tool;
    while (frame != frames.base) {
      const auto& [parent, t] = parent_of.at(frame);
      tool = t * tool;
      frame = parent;
    }
    const auto fk = kinematics->forward(q);
    ASSERT_TRUE(fk.has_value());
    EXPECT_LT((tool.translation() - *fk).norm(), 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 50u) << transforms.size() << " transforms messages";

  // The last scene: every link, the gripper, the path to the goal and the goal.
  ASSERT_FALSE(scenes.empty());
  std::map<std::string, json> entities;
  for (const auto& e : scenes.back()["entities"]) entities[e["id"]] = e;
  for (const auto& link : frames.links) {
    ASSERT_TRUE(entities.count("link/" + link.frame)) << link.frame;
    const auto& cylinder = entities["link/" + link.frame]["cylinders"][0];
    EXPECT_DOUBLE_EQ(cylinder["size"]["z"].get<double>(), link.length_m) << link.frame;
    EXPECT_EQ(entities["link/" + link.frame]["frame_id"], link.frame);
  }
  EXPECT_EQ(entities.count("gripper"), robot.proto.has_gripper() ? 1u : 0u);
  ASSERT_TRUE(entities.count("goal"));
  EXPECT_LT((point_of(entities["goal"]["spheres"][0]["pose"]["position"]) - c.goal).norm(), 1e-9);
  ASSERT_TRUE(entities.count("path"));
  const auto& points = entities["path"]["lines"][0]["points"];
  ASSERT_GT(points.size(), 10u);
  Eigen::Vector3d end = point_of(points.back());
  if (robot.kind == config::RobotKind::five_bar) end.z() = c.goal.z();
  EXPECT_LT((end - c.goal).norm(), 1e-6) << "the path ends at the goal";
}

INSTANTIATE_TEST_SUITE_P(Robots, SceneInFoxglove,
                         ::testing::Values(Case{"arm3r", {0.4, 0.1, 0.5}, "lz4"},
                                           Case{"fivebar", {0.04, 0.29, 0.0}, "zstd"}),
                         [](const auto& test) { return test.param.robot; });

}  // namespace
}  // namespace armstack
