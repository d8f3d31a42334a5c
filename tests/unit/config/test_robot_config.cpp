#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "armstack/config/robot.hpp"

namespace armstack::config {
namespace {

const std::string kRobots = std::string(ARMSTACK_SOURCE_DIR) + "/deploy/robots/";

std::string message_of(const std::string& text) {
  try {
    parse_robot(text, "test.pbtxt");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string shipped(const std::string& name) {
  std::ifstream in(kRobots + name);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RobotConfig, ShippedArm3RLoadsAndConverts) {
  const RobotConfig robot = load_robot(kRobots + "arm3r.pbtxt");
  EXPECT_EQ(robot.name(), "arm3r");
  EXPECT_EQ(robot.kind, RobotKind::arm3r);
  ASSERT_EQ(robot.joint_count(), 3u);
  const auto g = arm3r_geometry(robot);
  EXPECT_DOUBLE_EQ(g.d1, 0.40);
  EXPECT_DOUBLE_EQ(g.d2, 0.35);
  EXPECT_DOUBLE_EQ(g.d3, 0.30);
  const auto drive = drive_params(robot.proto.joints(1));
  EXPECT_DOUBLE_EQ(drive.j_eq, 0.925);
  EXPECT_DOUBLE_EQ(drive.gear_ratio, 0.25);
  EXPECT_DOUBLE_EQ(pid_gains(robot.proto.joints(2)).kp, 3330);
  EXPECT_DOUBLE_EQ(arm3r_limits(robot).upper[1], 2.6);
  EXPECT_DOUBLE_EQ(initial_positions(robot)[2], -1.0);
}

TEST(RobotConfig, SyntaxErrorNamesFileLineAndColumn) {
  const std::string msg = message_of("name: \"arm3r\"\narm3r { d1_m: 0.4 d2_m: }\n");
  EXPECT_EQ(msg.rfind("test.pbtxt:2:", 0), 0u) << msg;
}

// A device named as a config would be read without end: refused by name.
TEST(RobotConfig, ADeviceOrAFolderIsNoConfig) {
  for (const char* path : {"/dev/zero", "/tmp"}) {
    try {
      (void)load_robot(path);
      ADD_FAILURE() << path << " was read as a robot config";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(path) + ": not a regular file"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(RobotConfig, UnknownFieldNamesFileLineAndColumn) {
  const std::string msg = message_of("name: \"arm3r\"\n\n  elbow_size: 3\n");
  EXPECT_EQ(msg.rfind("test.pbtxt:3:", 0), 0u) << msg;  // protobuf: column after the name
  EXPECT_NE(msg.find("elbow_size"), std::string::npos) << msg;
}

TEST(RobotConfig, SemanticErrorsPointAtTheField) {
  std::string text = shipped("arm3r.pbtxt");
  const auto at = text.find("d2_m: 0.35");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "d2_m: -1.0");
  const std::string msg = message_of(text);
  // Line and column of d2_m in the file.
  const auto line = std::count(text.begin(), text.begin() + static_cast<long>(at), '\n') + 1;
  EXPECT_NE(msg.find("test.pbtxt:" + std::to_string(line) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("arm3r.d2_m must be a finite number > 0, got -1"), std::string::npos) << msg;
}

TEST(RobotConfig, AllProblemsReportedTogether) {
  const std::string msg =
      message_of("name: \"bad-name\"\narm3r { d1_m: 0.4 d2_m: 0.3 d3_m: 0.3 }\n");
  EXPECT_NE(msg.find("robot name 'bad-name'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("needs 3 joints"), std::string::npos) << msg;
}

TEST(RobotConfig, MissingGeometryAndMissingFile) {
  EXPECT_NE(message_of("name: \"x\"").find("no geometry"), std::string::npos);
  try {
    load_robot("/nonexistent/robot.pbtxt");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.pbtxt: cannot open"),
              std::string::npos);
  }
}

TEST(RobotConfig, InitialPositionOutsideLimitsIsRefused) {
  std::string text = shipped("arm3r.pbtxt");
  const auto at = text.find("initial_position_rad: 0.5");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 25, "initial_position_rad: 2.9");
  EXPECT_NE(message_of(text).find("outside its limits"), std::string::npos);
}

TEST(RobotConfig, FindRobotByNameOrPath) {
  EXPECT_TRUE(std::filesystem::exists(find_robot("arm3r")));
  EXPECT_EQ(find_robot("some/dir/x.pbtxt"), "some/dir/x.pbtxt");
  EXPECT_THROW(find_robot("no_such_robot"), ConfigError);
}

}  // namespace
}  // namespace armstack::config
