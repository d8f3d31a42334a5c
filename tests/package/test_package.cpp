// A user's own service against the installed package, as a user builds it:
// `cmake --install` of this build into a temporary prefix, then
// tests/package/consumer (find_package(armstack), armstack::service_common
// and armstack::model) configured and built out of tree, and run against
// the per-service deployment: it reads joint states and sends a goal that
// succeeds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "armstack/testing/process.hpp"
#include "armstack/testing/service_chain.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A directory of its own, removed with everything in it at the end.
struct TemporaryDirectory {
  TemporaryDirectory() {
    char pattern[] = "/tmp/armstack-package-XXXXXX";
    path = ::mkdtemp(pattern);
  }
  ~TemporaryDirectory() { fs::remove_all(path); }
  fs::path path;
};

TEST(Package, AnOutOfTreeServiceBuildsOnTheInstallAndDrivesTheArm) {
  const TemporaryDirectory scratch;
  const fs::path prefix = scratch.path / "prefix";
  const fs::path build = scratch.path / "build";
  auto r = testing::run_command(
      {ARMSTACK_CMAKE, "--install", ARMSTACK_BUILD_DIR, "--prefix", prefix.string()}, {}, 120s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* installed :
       {"lib/cmake/armstack/armstackConfig.cmake", "include/armstack.h", "include/ros2.h",
        "include/armstack/dds/topic.hpp", "include/armstack/config/robot.pb.h",
        "share/armstack/idl/armstack.idl", "share/armstack/deploy/robots/arm3r.pbtxt",
        "bin/armstack", "bin/armstack_planner", "bin/armstack_ros2_bridge"}) {
    EXPECT_TRUE(fs::exists(prefix / installed)) << installed;
  }
  r = testing::run_command({ARMSTACK_CMAKE, "-S", testing::source_path("tests/package/consumer"),
                            "-B", build.string(), "-DCMAKE_PREFIX_PATH=" + prefix.string()},
                           {}, 120s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = testing::run_command({ARMSTACK_CMAKE, "--build", build.string(), "-j2"}, {}, 240s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  testing::TestDomain domain;
  testing::ServiceChainOptions options;
  options.robot_path = testing::source_path("deploy/robots/arm3r.pbtxt");
  options.domain = domain.id();
  options.logs = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/Package";
  options.gripper = true;
  testing::ServiceChain chain(options);
  ASSERT_TRUE(chain.wait_ready(30s)) << chain.logs();
  // The installed robot config, as a user of the package would take it.
  r = testing::run_command({(build / "arm_watcher").string(),
                            (prefix / "share/armstack/deploy/robots/arm3r.pbtxt").string(),
                            std::to_string(domain.id()), "0.4", "0.1", "0.5"},
                           {}, 60s);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err << chain.logs();
  EXPECT_NE(r.out.find("\"joint_states\": 1"), std::string::npos) << r.out;  // 100 or more
  EXPECT_NE(r.out.find("\"x\": 0.570429"), std::string::npos) << r.out;      // FK of the start pose
  EXPECT_NE(r.out.find("\"state\": \"succeeded\""), std::string::npos) << r.out << chain.logs();
  EXPECT_EQ(chain.stop(), "");
}

}  // namespace
}  // namespace armstack
