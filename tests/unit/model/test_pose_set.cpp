// Pose sets (deploy/poses/*.pbtxt): parsing, errors at file:line:col, and
// the shipped sets reachable.
#include <gtest/gtest.h>

#include "armstack/config/program.hpp"
#include "armstack/model/robot_kinematics.hpp"

namespace armstack::config {
namespace {

const std::string kDeploy = std::string(ARMSTACK_SOURCE_DIR) + "/deploy/";

std::string message_of(const std::string& text, const RobotConfig& robot) {
  try {
    parse_pose_set(text, "poses.pbtxt", robot);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PoseSet, ShippedSetsLoadAndAreReachable) {
  for (const std::string name : {"arm3r", "fivebar"}) {
    const RobotConfig robot = load_robot(kDeploy + "robots/" + name + ".pbtxt");
    const LoadedPoseSet set = load_pose_set(kDeploy + "poses/iso9283_" + name + ".pbtxt", robot);
    ASSERT_EQ(set.poses.size(), 5u) << name;
    EXPECT_EQ(set.poses[0].name, "P1");
    EXPECT_EQ(set.poses[4].name, "P5");
    const auto kinematics = model::make_kinematics(robot);
    for (const auto& p : set.poses) {
      model::CartesianState target;
      target.position = p.position;
      const auto q = kinematics->inverse(target, initial_positions(robot));
      ASSERT_TRUE(q) << name << " " << p.name << ": " << q.error().message;
      const auto x = kinematics->forward(q->position);
      ASSERT_TRUE(x);
      EXPECT_LT((*x - p.position).norm(), 1e-9) << name << " " << p.name;
    }
  }
}

TEST(PoseSet, DefaultsAndErrors) {
  const RobotConfig arm = load_robot(kDeploy + "robots/arm3r.pbtxt");
  const auto set = parse_pose_set(
      "poses { name: \"A\" x: 0.3 y: 0 z: 0.5 }\n"
      "poses { name: \"B\" x: 0.3 y: 0.1 z: 0.5 }\n",
      "poses.pbtxt", arm);
  EXPECT_DOUBLE_EQ(set.proto.move_duration_s(), 1.5);
  EXPECT_EQ(set.proto.motion(), PTP);
  EXPECT_EQ(set.where[1].rfind("poses.pbtxt:2:", 0), 0u) << set.where[1];

  std::string msg = message_of("poses { name: \"A\" x: 0.3 y: 0 z: 0.5 }\n  speed: 3\n", arm);
  EXPECT_EQ(msg.rfind("poses.pbtxt:2:", 0), 0u) << msg;
  EXPECT_NE(msg.find("speed"), std::string::npos) << msg;

  msg = message_of(
      "robot: \"fivebar\"\n"
      "poses { name: \"A\" x: 0.3 y: 0 z: 0.5 }\n"
      "poses { name: \"A\" x: 0.3 y: 0 z: 0.5 }\n"
      "poses { name: \"C\" x: 0.3 y: 0 }\n",
      arm);
  EXPECT_NE(msg.find("poses.pbtxt:1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not for 'arm3r'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("poses.pbtxt:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("defined twice"), std::string::npos) << msg;
  EXPECT_NE(msg.find("poses.pbtxt:4:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("needs x, y and z"), std::string::npos) << msg;

  msg = message_of("poses { name: \"A\" x: 0.3 y: 0 z: 0.5 }\n", arm);
  EXPECT_NE(msg.find("at least two poses"), std::string::npos) << msg;
}

}  // namespace
}  // namespace armstack::config
