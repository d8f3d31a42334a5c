#pragma once
// Every inverse-kinematics solution of a target, labelled, for one-shot
// queries (the CLI, the ik service's request/reply). Trajectories use
// RobotKinematics::inverse instead.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "armstack/kinematics/arm3r.hpp"
#include "armstack/kinematics/fivebar.hpp"

namespace armstack::model {

struct IkQuery {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // five-bar: z ignored
  std::optional<Eigen::Vector3d> velocity;
  std::optional<Eigen::Vector3d> acceleration;
  double seed_yaw = 0.0;
};

struct LabelledSolution {
  int branch_a = 0;       // 3R: base +1 front / -1 back; five-bar: s1
  int branch_b = 0;       // 3R: sigma; five-bar: s4
  bool elbow_up = false;  // 3R only
  bool within_limits = true;
  Eigen::VectorXd q, qd, qdd;  // qd/qdd zero-sized unless velocity/acceleration were asked
};

struct IkAnswer {
  bool five_bar = false;
  bool base_yaw_free = false;
  std::vector<LabelledSolution> solutions;
};

kinematics::Expected<IkAnswer> solve_all(const kinematics::Arm3RGeometry& geometry,
                                         const kinematics::JointLimits3* limits,
                                         const IkQuery& query);
kinematics::Expected<IkAnswer> solve_all(const kinematics::FiveBarGeometry& geometry,
                                         const kinematics::JointLimits2* limits,
                                         const IkQuery& query);

}  // namespace armstack::model
