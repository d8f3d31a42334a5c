#include "armstack/model/ik_answer.hpp"

namespace armstack::model {

kinematics::Expected<IkAnswer> solve_all(const kinematics::Arm3RGeometry& geometry,
                                         const kinematics::JointLimits3* limits,
                                         const IkQuery& query) {
  kinematics::Arm3RIkRequest request;
  request.position = query.position;
  request.velocity = query.velocity;
  request.acceleration = query.acceleration;
  request.seed_yaw = query.seed_yaw;
  auto result = kinematics::arm3r_solve_all(geometry, request, limits);
  if (!result) return result.error();
  IkAnswer answer;
  answer.base_yaw_free = result->base_yaw_free;
  for (const auto& s : result->solutions) {
    LabelledSolution l;
    l.branch_a = s.branch.base == kinematics::Base::front ? +1 : -1;
    l.branch_b = s.branch.sigma;
    l.elbow_up = s.branch.elbow_up();
    l.within_limits = s.within_limits;
    l.q = s.q;
    if (query.velocity) l.qd = s.qd;
    if (query.acceleration) l.qdd = s.qdd;
    answer.solutions.push_back(std::move(l));
  }
  return answer;
}

kinematics::Expected<IkAnswer> solve_all(const kinematics::FiveBarGeometry& geometry,
                                         const kinematics::JointLimits2* limits,
                                         const IkQuery& query) {
  kinematics::FiveBarIkRequest request;
  request.position = query.position.head<2>();
  if (query.velocity) request.velocity = Eigen::Vector2d(query.velocity->head<2>());
  if (query.acceleration) request.acceleration = Eigen::Vector2d(query.acceleration->head<2>());
  auto result = kinematics::fivebar_solve_all(geometry, request, limits);
  if (!result) return result.error();
  IkAnswer answer;
  answer.five_bar = true;
  for (const auto& s : *result) {
    LabelledSolution l;
    l.branch_a = s.mode.s1;
    l.branch_b = s.mode.s4;
    l.within_limits = s.within_limits;
    l.q = s.q;
    if (query.velocity) l.qd = s.qd;
    if (query.acceleration) l.qdd = s.qdd;
    answer.solutions.push_back(std::move(l));
  }
  return answer;
}

}  // namespace armstack::model
