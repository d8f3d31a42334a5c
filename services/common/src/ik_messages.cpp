#include "armstack/services/ik_messages.hpp"

#include <cstring>

#include "armstack/services/goal_status.hpp"

namespace armstack::services {

namespace {
Eigen::Vector3d vec(const armstack_Vec3& v) {
  return {v.x, v.y, v.z};
}
armstack_Vec3 vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

Eigen::VectorXd from_seq(const dds_sequence_double& s) {
  return Eigen::Map<const Eigen::VectorXd>(s._buffer, static_cast<Eigen::Index>(s._length));
}

kinematics::ErrorCode error_code_of(armstack_ReasonCode reason) {
  switch (reason) {
    case armstack_REASON_UNREACHABLE:
      return kinematics::ErrorCode::unreachable;
    case armstack_REASON_SINGULAR:
      return kinematics::ErrorCode::singular;
    case armstack_REASON_OUT_OF_LIMITS:
      return kinematics::ErrorCode::out_of_limits;
    default:
      return kinematics::ErrorCode::invalid_input;
  }
}
}  // namespace

model::IkQuery to_query(const armstack_IkRequest& r) {
  model::IkQuery q;
  q.position = vec(r.position);
  if (r.has_velocity) q.velocity = vec(r.velocity);
  if (r.has_acceleration) q.acceleration = vec(r.acceleration);
  q.seed_yaw = r.seed_yaw;
  return q;
}

armstack_IkRequest to_request(uint64_t request_id, const model::IkQuery& q) {
  armstack_IkRequest r{};
  r.request_id = request_id;
  r.position = vec(q.position);
  r.has_velocity = q.velocity.has_value();
  if (q.velocity) r.velocity = vec(*q.velocity);
  r.has_acceleration = q.acceleration.has_value();
  if (q.acceleration) r.acceleration = vec(*q.acceleration);
  r.seed_yaw = q.seed_yaw;
  return r;
}

kinematics::Expected<model::IkAnswer> from_reply(const armstack_IkReply& reply, bool five_bar) {
  if (!reply.ok) return kinematics::Error{error_code_of(reply.error_code), reply.error_message};
  model::IkAnswer answer;
  answer.five_bar = five_bar;
  answer.base_yaw_free = reply.base_yaw_free;
  for (uint32_t i = 0; i < reply.solutions._length; ++i) {
    const armstack_IkSolution& s = reply.solutions._buffer[i];
    model::LabelledSolution l;
    l.branch_a = s.branch_a;
    l.branch_b = s.branch_b;
    l.elbow_up = s.elbow_up;
    l.within_limits = s.within_limits;
    l.q = from_seq(s.q);
    l.qd = from_seq(s.qd);
    l.qdd = from_seq(s.qdd);
    answer.solutions.push_back(std::move(l));
  }
  return answer;
}

const armstack_IkReply& IkReplyBuilder::build(uint64_t request_id,
                                              const kinematics::Expected<model::IkAnswer>& answer) {
  reply_ = armstack_IkReply{};
  solutions_.clear();
  storage_.clear();
  reply_.request_id = request_id;
  reply_.ok = answer.has_value();
  if (!answer) {
    reply_.error_code = reason_for(answer.error().code);
    std::strncpy(reply_.error_message, answer.error().message.c_str(),
                 sizeof reply_.error_message - 1);
    return reply_;
  }
  reply_.base_yaw_free = answer->base_yaw_free;
  storage_.reserve(answer->solutions.size() * 3);
  const auto borrow = [&](dds_sequence_double& seq, const Eigen::VectorXd& v) {
    storage_.emplace_back(v.data(), v.data() + v.size());
    seq._buffer = storage_.back().data();
    seq._length = seq._maximum = static_cast<uint32_t>(v.size());
    seq._release = false;
  };
  for (const auto& l : answer->solutions) {
    armstack_IkSolution s{};
    s.branch_a = l.branch_a;
    s.branch_b = l.branch_b;
    s.elbow_up = l.elbow_up;
    s.within_limits = l.within_limits;
    borrow(s.q, l.q);
    borrow(s.qd, l.qd);
    borrow(s.qdd, l.qdd);
    solutions_.push_back(s);
  }
  reply_.solutions._buffer = solutions_.data();
  reply_.solutions._length = reply_.solutions._maximum = static_cast<uint32_t>(solutions_.size());
  reply_.solutions._release = false;
  return reply_;
}

}  // namespace armstack::services
