// The link-frame tree behind TF and the URDF: composing the joints'
// transforms reaches the FK position for every configuration, and the
// five-bar's opened chain closes again at the tool.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "armstack/model/robot_frames.hpp"
#include "armstack/model/robot_kinematics.hpp"

namespace armstack::model {
namespace {

const std::string kDeploy = std::string(ARMSTACK_SOURCE_DIR) + "/deploy/";

// Every frame's pose in the base frame.
std::map<std::string, Eigen::Isometry3d> frames_in_base(const RobotFrames& frames,
                                                        const std::vector<Eigen::Isometry3d>& t) {
  std::map<std::string, Eigen::Isometry3d> in_base{{frames.base, Eigen::Isometry3d::Identity()}};
  for (size_t i = 0; i < frames.joints.size(); ++i) {
    const auto& j = frames.joints[i];
    EXPECT_TRUE(in_base.count(j.parent)) << j.name << ": parent listed after its child";
    in_base[j.child] = in_base[j.parent] * t[i];
  }
  return in_base;
}

TEST(RobotFrames, ToolFrameIsForwardKinematicsForEveryRobot) {
  for (const std::string name : {"arm3r", "fivebar"}) {
    const auto robot = config::load_robot(kDeploy + "robots/" + name + ".pbtxt");
    const RobotFrames frames = robot_frames(robot);
    const auto kinematics = make_kinematics(robot);
    EXPECT_EQ(frames.base, name + "_base_link");
    std::mt19937 rng(7);
    int checked = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      Eigen::VectorXd q(static_cast<Eigen::Index>(robot.joint_count()));
      for (Eigen::Index i = 0; i < q.size(); ++i) {
        const auto& limits = robot.proto.joints(static_cast<int>(i)).limits();
        q[i] = std::uniform_real_distribution<double>(limits.min_rad(), limits.max_rad())(rng);
      }
      const auto fk = kinematics->forward(q);
      const auto transforms = joint_transforms(frames, robot, q);
      ASSERT_EQ(fk.has_value(), transforms.has_value()) << name;
      if (!fk) continue;
      const auto in_base = frames_in_base(frames, *transforms);
      EXPECT_LT((in_base.at(frames.tool).translation() - *fk).norm(), 1e-12) << name;
      if (name == "fivebar") {
        // link3's far end is the same point: the chain closes.
        const auto& link3 = in_base.at("fivebar_link3");
        const double l3 = robot.proto.five_bar().l3_m();
        EXPECT_LT((link3 * Eigen::Vector3d(l3, 0, 0) - *fk).norm(), 1e-12);
      }
      ++checked;
    }
    EXPECT_GT(checked, 500) << name;
  }
}

TEST(RobotFrames, UrdfNamesEveryFrameAndTheConfiguredLimits) {
  const auto robot = config::load_robot(kDeploy + "robots/arm3r.pbtxt");
  const std::string text = urdf(robot);
  for (const std::string frame :
       {"arm3r_base_link", "arm3r_turret", "arm3r_upper_arm", "arm3r_forearm", "arm3r_tool"}) {
    EXPECT_NE(text.find("<link name=\"" + frame + "\""), std::string::npos) << frame;
  }
  EXPECT_NE(text.find("<joint name=\"shoulder\" type=\"revolute\">"), std::string::npos);
  // shoulder: -0.8..2.6 rad, 2 rad/s, 30 N m at the motor through n = 0.25.
  EXPECT_NE(text.find("<limit lower=\"-0.8\" upper=\"2.6\" velocity=\"2\" effort=\"120\"/>"),
            std::string::npos)
      << text;
  const auto fivebar = config::load_robot(kDeploy + "robots/fivebar.pbtxt");
  EXPECT_NE(urdf(fivebar).find("<joint name=\"fivebar_passive2\" type=\"continuous\">"),
            std::string::npos);
}

}  // namespace
}  // namespace armstack::model
