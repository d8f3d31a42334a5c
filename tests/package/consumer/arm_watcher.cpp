// A user's service on armstack's installed libraries: it joins a running
// deployment, reads the joint states, sends one goal and follows it to its
// end, printing JSON lines.
//   arm_watcher ROBOT_CONFIG DOMAIN X Y Z
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "armstack/config/robot.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/joint_state_cache.hpp"

using namespace armstack;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: arm_watcher ROBOT_CONFIG DOMAIN X Y Z\n");
    return 2;
  }
  const auto robot = config::load_robot(argv[1]);
  dds::Participant participant(dds::DomainOptions{static_cast<uint32_t>(std::stoul(argv[2])), {}});
  services::JointStateCache states(participant, robot.name(), robot.joint_count());
  namespace topics = runtime::topics;
  dds::Writer<armstack_GoalPose> goals(participant, topics::name(robot.name(), topics::kGoal),
                                       dds::profile("command"));
  dds::Reader<armstack_GoalStatus> statuses(
      participant, topics::name(robot.name(), topics::kGoalStatus), dds::profile("status"));
  const auto kinematics = model::make_kinematics(robot);

  size_t taken = 0;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (taken < 100 && std::chrono::steady_clock::now() < deadline) {
    taken += states.update();
    std::this_thread::sleep_for(1ms);
  }
  const auto start = kinematics->forward(states.positions());
  std::printf("{\"joint_states\": %zu, \"x\": %.6f, \"y\": %.6f, \"z\": %.6f}\n", taken,
              start ? start->x() : 0.0, start ? start->y() : 0.0, start ? start->z() : 0.0);
  if (!goals.wait_for_readers(1, 10s)) {
    std::fprintf(stderr, "arm_watcher: no planner reads %s\n", goals.topic_name().c_str());
    return 1;
  }
  armstack_GoalPose goal{};
  goal.goal_id = services::new_goal_id();
  goal.position = {std::stod(argv[3]), std::stod(argv[4]), std::stod(argv[5])};
  goal.mode = armstack_TRAJ_STRETCH;
  goal.motion = armstack_MOTION_LIN;
  goal.time_law = armstack_LAW_QUINTIC;
  goals.write(goal);
  for (const auto end = std::chrono::steady_clock::now() + 30s;
       std::chrono::steady_clock::now() < end;) {
    bool done = false;
    statuses.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      if (s.goal_id != goal.goal_id || done) return;
      if (services::ends_goal(s, robot.joint_count())) {
        std::printf("{\"goal_id\": %llu, \"state\": \"%s\", \"stage\": \"%s\"}\n",
                    static_cast<unsigned long long>(s.goal_id),
                    std::string(services::to_string(s.state)).c_str(), s.stage);
        done = true;
      }
    });
    if (done) return 0;
    std::this_thread::sleep_for(5ms);
  }
  std::fprintf(stderr, "arm_watcher: goal %llu did not end in 30 s\n",
               static_cast<unsigned long long>(goal.goal_id));
  return 1;
}
