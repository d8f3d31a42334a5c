// A writer in another process, so the dyntype tests see a remote endpoint
// (whose DCPSPublication sample carries type information) the way a recorder
// does. Usage: dyntype_publisher DOMAIN_ID TOPIC SECONDS
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "armstack/dds/topic.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DOMAIN_ID TOPIC SECONDS\n", argv[0]);
    return 2;
  }
  using namespace armstack::dds;
  const Participant participant(DomainOptions{static_cast<uint32_t>(std::stoul(argv[1])), {}});
  Writer<armstack_JointTrajectory> writer(participant, argv[2], profile("trajectory"));
  std::vector<double> times{0.0, 1.0}, positions{0.5, -0.5, 1.5, -1.5};
  armstack_JointTrajectory sample{};
  sample.goal_id = 99;
  sample.joint_count = 2;
  sample.plan_seq = 5;
  sample.time_from_start_s = {2, 2, times.data(), false};
  sample.positions = {4, 4, positions.data(), false};
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(std::stod(argv[3]));
  while (std::chrono::steady_clock::now() < end) {
    writer.write(sample);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}
