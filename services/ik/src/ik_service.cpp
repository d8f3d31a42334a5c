#include "armstack/services/ik_service.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>

#include "armstack/dds/listener.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/intake_limits.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
using namespace std::chrono_literals;

IkService::IkService(const runtime::ServiceContext& context)
    : robot_(context.robot),
      log_(context.log),
      kinematics_(model::make_kinematics(context.robot)),
      participant_(context.participant),
      cartesian_(context.participant, topics::name(robot_.name(), topics::kCartesianTrajectory),
                 dds::profile("trajectory")),
      // Named, so a controller that loses this writer can say which stage it was.
      joint_(context.participant, topics::name(robot_.name(), topics::kJointTrajectory),
             dds::with_user_data(dds::profile("trajectory"), "ik")),
      requests_(context.participant, topics::name(robot_.name(), topics::kIkRequest),
                dds::profile("request")),
      replies_(context.participant, topics::name(robot_.name(), topics::kIkReply),
               dds::profile("request")),
      status_(context.participant, robot_.name(), "ik"),
      joint_states_(context.participant, robot_.name(), robot_.joint_count()),
      downstream_(context.participant, robot_.name()) {
  joint_states_.log_refusals_to(log_);
  log_->info("ik for {} ({} joints): nearest-branch closed-form solutions with rates",
             robot_.name(), robot_.joint_count());
}

void IkService::update_health() {
  joint_states_.update();
  downstream_.update();
  std::string why;
  if (!joint_states_.fresh(500ms)) {
    why = "waiting for joint states of all joints";
  } else if (joint_.matched() == 0) {
    why = "waiting for a controller to subscribe to " + joint_.topic_name();
  } else if (!downstream_.ready_for_all_joints("controller", robot_.joint_count())) {
    why = "waiting for controllers of every joint to report ready";
  }
  health_.report_readiness(why, *log_);
}

void IkService::run(const runtime::StopSource& stop) {
  // Trajectories are converted on arrival (they are on the goal's critical
  // path); one-shot requests and health are served from this thread.
  const dds::DataAvailableListener intake(
      cartesian_.handle(),
      [this] {
        const std::lock_guard lock(mutex_);
        cartesian_.take_each(
            [&](const armstack_CartesianTrajectory& t, const dds_sample_info_t&) { convert(t); });
      },
      [this](const std::string& e) { log_->error("trajectory intake: {}", e); });
  dds::WaitSet waitset(participant_);
  waitset.attach(requests_.condition(), 2);
  while (!stop.stop_requested()) {
    waitset.wait(50ms);
    const std::lock_guard lock(mutex_);
    update_health();
    requests_.take_each([&](const armstack_IkRequest& r, const dds_sample_info_t&) { answer(r); });
  }
}

void IkService::answer(const armstack_IkRequest& request) {
  const auto result = kinematics_->solve_all(to_query(request));
  if (!result) {
    log_->warn("ik request {}: {}", request.request_id, result.error().message);
  }
  armstack_IkReply reply = reply_.build(request.request_id, result);
  replies_.write(reply);
}

void IkService::convert(const armstack_CartesianTrajectory& trajectory) {
  const uint32_t n = trajectory.points._length;
  const auto dof = static_cast<size_t>(kinematics_->dof());
  const auto refuse = [&](const std::string& text) {
    log_->warn("goal {} rejected: {}", trajectory.goal_id, text);
    status_.publish(trajectory.goal_id, armstack_GOAL_REJECTED, armstack_REASON_INVALID_GOAL, text);
  };
  if (n == 0) return refuse("empty Cartesian trajectory");
  // The planner samples every 10 ms; an hour of motion is far more than any
  // plan, and the bound keeps a hostile peer's sequence from costing memory.
  if (n > kMaxTrajectoryPoints) {
    return refuse(
        fmt::format("Cartesian trajectory of {} points; at most {}", n, kMaxTrajectoryPoints));
  }
  for (uint32_t i = 0; i < n; ++i) {
    const double t = trajectory.points._buffer[i].time_from_start_s;
    if (!std::isfinite(t) ||
        (i == 0 ? t != 0.0 : !(t > trajectory.points._buffer[i - 1].time_from_start_s))) {
      return refuse(fmt::format("point {}: time {:g} s; times must start at 0 and increase", i, t));
    }
  }
  // The planner's seed makes this the same branch it validated; without
  // one, start from where the arm is.
  Eigen::VectorXd seed;
  if (trajectory.start_joints._length == dof) {
    seed = Eigen::Map<const Eigen::VectorXd>(trajectory.start_joints._buffer,
                                             static_cast<Eigen::Index>(dof));
  } else {
    joint_states_.update();
    seed = joint_states_.positions();
  }
  std::vector<double> times(n);
  std::vector<model::CartesianState> path(n);
  for (uint32_t i = 0; i < n; ++i) {
    const armstack_CartesianPoint& p = trajectory.points._buffer[i];
    times[i] = p.time_from_start_s;
    path[i].position = {p.position.x, p.position.y, p.position.z};
    path[i].velocity = {p.velocity.x, p.velocity.y, p.velocity.z};
    path[i].acceleration = {p.acceleration.x, p.acceleration.y, p.acceleration.z};
  }
  model::JointPath joints;
  if (auto failure = model::solve_path(*kinematics_, path, seed, joints)) {
    const std::string text = fmt::format("point {} at t = {:.3f} s: {}", failure->point,
                                         times[failure->point], failure->error.message);
    log_->warn("goal {} rejected: {}", trajectory.goal_id, text);
    status_.publish(trajectory.goal_id, armstack_GOAL_REJECTED, reason_for(failure->error.code),
                    text);
    return;
  }
  const auto borrow = [](dds_sequence_double& seq, std::vector<double>& v) {
    seq._buffer = v.data();
    seq._length = seq._maximum = static_cast<uint32_t>(v.size());
    seq._release = false;
  };
  armstack_JointTrajectory out{};
  out.goal_id = trajectory.goal_id;
  out.goal_stamp = trajectory.goal_stamp;
  out.start_time_ns = trajectory.start_time_ns;
  out.plan_seq = trajectory.plan_seq;
  out.joint_count = static_cast<uint32_t>(dof);
  borrow(out.time_from_start_s, times);
  borrow(out.positions, joints.positions);
  borrow(out.velocities, joints.velocities);
  borrow(out.accelerations, joints.accelerations);
  joint_.write(out);
  log_->info("goal {}: {} joint points published", trajectory.goal_id, n);
}

}  // namespace armstack::services
