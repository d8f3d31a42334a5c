// A participant that tries to move the arm: writes goals on <robot>/goal for
// a while whatever matches, plain or as a given DDS-Security identity (a
// process of its own: Cyclone takes one identity per process and domain).
// Prints one JSON line: {"written": N, "matched_readers": M} or {"error": …}.
// Usage: goal_intruder DOMAIN GOAL_ID SECONDS [KEYSTORE IDENTITY]
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "armstack/dds/topic.hpp"
#include "armstack/runtime/topics.hpp"

int main(int argc, char** argv) {
  using namespace armstack;
  if (argc != 4 && argc != 6) {
    std::fprintf(stderr, "usage: goal_intruder DOMAIN GOAL_ID SECONDS [KEYSTORE IDENTITY]\n");
    return 2;
  }
  try {
    dds::DomainOptions options(static_cast<uint32_t>(std::stoul(argv[1])));
    if (argc == 6) options.security = security::Keystore(argv[4]).files(argv[5]);
    const dds::Participant participant(options);
    dds::Writer<armstack_GoalPose> goals(participant,
                                         runtime::topics::name("arm3r", runtime::topics::kGoal),
                                         dds::profile("command"));
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(std::stod(argv[3]));
    uint64_t written = 0;
    uint32_t matched = 0;
    while (std::chrono::steady_clock::now() < until) {
      armstack_GoalPose goal{};
      goal.goal_id = std::stoull(argv[2]);
      goal.position = {0.3, 0.25, 0.55};
      goal.duration_s = 1.0;
      goals.write(goal);
      ++written;
      matched = std::max(matched, goals.matched());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::printf("%s\n",
                nlohmann::json{{"written", written}, {"matched_readers", matched}}.dump().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::printf("%s\n", nlohmann::json{{"error", e.what()}}.dump().c_str());
    return 3;
  }
}
