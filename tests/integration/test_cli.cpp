// The armstack ik/fk JSON contract (README "JSON output"), end to end
// through the executable.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "armstack/testing/process.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

testing::CommandResult cli(std::vector<std::string> args) {
  args.insert(args.begin(), testing::bin("armstack"));
  return testing::run_command(args, {}, 30s);
}

const std::string kArm = testing::source_path("deploy/robots/arm3r.pbtxt");

TEST(CliIk, Arm3RGivesFourLabelledSolutionsWithRates) {
  const auto r = cli({"ik", "--robot", kArm, "--xyz", "0.3", "0.2", "0.6", "--vel", "0.1", "0", "0",
                      "--acc", "0", "0", "0.2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["base_yaw_free"], false);
  ASSERT_EQ(j["solutions"].size(), 4u);
  int elbow_up = 0;
  for (const auto& s : j["solutions"]) {
    EXPECT_TRUE(s["base"] == "front" || s["base"] == "back");
    EXPECT_TRUE(s["sigma"] == 1 || s["sigma"] == -1);
    EXPECT_EQ(s["q"].size(), 3u);
    EXPECT_EQ(s["qd"].size(), 3u);
    EXPECT_EQ(s["qdd"].size(), 3u);
    EXPECT_TRUE(s.contains("within_limits"));
    elbow_up += s["elbow"] == "up";
  }
  EXPECT_EQ(elbow_up, 2);
}

TEST(CliIk, FkOfEverySolutionIsTheTarget) {
  const auto r = cli({"ik", "--d1", "0.4", "--d2", "0.35", "--d3", "0.3", "--xyz", "0.3", "-0.2",
                      "0.3", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json answer = json::parse(r.out);  // outlives the loop (a temporary would not)
  for (const auto& s : answer["solutions"]) {
    EXPECT_FALSE(s.contains("qd"));
    const auto q = s["q"].get<std::vector<double>>();
    const auto f =
        cli({"fk", "--d1", "0.4", "--d2", "0.35", "--d3", "0.3", "--q", std::to_string(q[0]),
             std::to_string(q[1]), std::to_string(q[2]), "--json"});
    ASSERT_EQ(f.exit_code, 0) << f.err;
    const auto xyz = json::parse(f.out)["xyz"].get<std::vector<double>>();
    // std::to_string keeps 6 decimals, so 1e-5 m is the round-trip resolution here.
    EXPECT_NEAR(xyz[0], 0.3, 1e-5);
    EXPECT_NEAR(xyz[1], -0.2, 1e-5);
    EXPECT_NEAR(xyz[2], 0.3, 1e-5);
  }
}

TEST(CliIk, UnreachableIsAJsonErrorWithNonZeroExit) {
  const auto r = cli({"ik", "--robot", kArm, "--xyz", "2", "0", "0.4", "--json"});
  EXPECT_NE(r.exit_code, 0);
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "error");
  EXPECT_EQ(j["error"]["code"], "unreachable");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("beyond the reach"), std::string::npos);
}

TEST(CliIk, BaseAxisSaysTheYawIsFree) {
  const auto r = cli({"ik", "--robot", kArm, "--xyz", "0", "0", "0.8", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["base_yaw_free"], true);
}

TEST(CliIk, FiveBarHasFourWorkingModes) {
  const auto r = cli({"ik", "--l0", "0.05", "--l1", "0.15", "--l2", "0.2", "--l3", "0.2", "--l4",
                      "0.15", "--xy", "0", "0.25", "--vel", "0.01", "0.01", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["solutions"].size(), 4u);
  EXPECT_FALSE(j.contains("base_yaw_free"));
  for (const auto& s : j["solutions"]) {
    EXPECT_TRUE(s.contains("s1") && s.contains("s4"));
    EXPECT_EQ(s["q"].size(), 2u);
    EXPECT_EQ(s["qd"].size(), 2u);
  }
}

TEST(CliFk, FiveBarGivesBothAssemblyModes) {
  const auto r = cli({"fk", "--robot", testing::source_path("deploy/robots/fivebar.pbtxt"), "--q",
                      "0.867457362", "2.274135291", "--qd", "0.1", "0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["solutions"].size(), 2u);
  const auto& up = j["solutions"][0];
  EXPECT_EQ(up["kappa"], 1);
  EXPECT_NEAR(up["xy"][1].get<double>(), 0.25, 1e-8);
  EXPECT_TRUE(up["singular"].is_null());
  EXPECT_EQ(up["vel"].size(), 2u);
}

TEST(CliUsage, BadInputIsExplained) {
  auto r = cli({"ik", "--robot", kArm, "--xy", "1", "2"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--xyz"), std::string::npos) << r.err;
  r = cli({"fk", "--q", "1", "2", "3"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("give --robot"), std::string::npos) << r.err;
  r = cli({"ik", "--robot", "/nonexistent.pbtxt", "--xyz", "1", "2", "3"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
  r = cli({"goal", "--robot", kArm, "--xyz", "0.3", "0.2", "0.6", "--domain", "231",
           "--ready-timeout", "0.3"});
  EXPECT_EQ(r.exit_code, 4);  // nothing running on that domain
  EXPECT_NE(r.err.find("no ready planner"), std::string::npos) << r.err;
  // A range in words, not the largest double's 309 digits.
  r = cli({"goal", "--robot", kArm, "--xyz", "0.3", "0.2", "0.6", "--duration", "-1"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--duration: '-1' is not a number of 0 or more"), std::string::npos)
      << r.err;
  EXPECT_LT(r.err.size(), 200u) << r.err;
  r = cli({"topic", "hz", "arm3r/joint_state", "--window", "nan"});
  EXPECT_NE(r.err.find("'nan' is not a number greater than 0"), std::string::npos) << r.err;
}

// program run takes the robot from the program file when --robot is not given.
TEST(CliUsage, ProgramRunTakesTheRobotFromTheFile) {
  auto r = cli(
      {"program", "run", testing::source_path("deploy/programs/pick_and_place.pbtxt"), "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("program 'pick_and_place' is valid"), std::string::npos) << r.out;
  const std::string file = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/no_robot_program.pbtxt";
  std::ofstream(file) << "name: \"no_robot\"\nsteps { wait { seconds: 1 } }\n";
  r = cli({"program", "run", file, "--check"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("names no robot: add robot:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace armstack
