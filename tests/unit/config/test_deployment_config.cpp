// Deployment planning: a process's own arguments follow the planned ones,
// and the ones the plan sets cannot be given twice.
#include <gtest/gtest.h>

#include <string>

#include "armstack/config/deployment.hpp"

namespace armstack::config {
namespace {

std::string deployment(const std::string& controller_arguments) {
  return "name: \"t\"\nrobots: \"" + std::string(ARMSTACK_SOURCE_DIR) +
         "/deploy/robots/arm3r.pbtxt\"\n"
         "processes { name: \"driver\" services: \"motor_driver\" arguments: \"--realtime\" "
         "arguments: \"auto\" }\n"
         "processes { name: \"control\" services: \"controller\" " +
         controller_arguments +
         " }\n"
         "processes { name: \"rest\" services: \"ik\" services: \"planner\" }\n";
}

TEST(DeploymentConfig, AProcessesArgumentsFollowThePlannedOnes) {
  const auto d = parse_deployment(deployment("arguments: \"--control-log\" arguments: \"c.csv\""),
                                  "test.pbtxt");
  ASSERT_EQ(d.processes.size(), 3u);
  const auto& driver = d.processes[0].arguments;
  ASSERT_GE(driver.size(), 2u);
  EXPECT_EQ(driver[driver.size() - 2], "--realtime");
  EXPECT_EQ(driver.back(), "auto");
  EXPECT_EQ(driver.front(), "--robot");
  const auto& controller = d.processes[1].arguments;
  EXPECT_EQ(controller.back(), "c.csv");
}

TEST(DeploymentConfig, ArgumentsThePlanSetsAreRefusedWithWhereAndWhy) {
  for (const std::string flag : {"--domain", "--robot=x.pbtxt", "--joints", "--dds-config"}) {
    try {
      (void)parse_deployment(deployment("arguments: \"" + flag + "\""), "test.pbtxt");
      ADD_FAILURE() << flag << " was accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("process 'control'"), std::string::npos) << what;
      EXPECT_NE(what.find("is set from the deployment"), std::string::npos) << what;
      EXPECT_NE(what.find("test.pbtxt"), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace armstack::config
