#include "armstack/testing/joint_states.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace armstack::testing {

Eigen::VectorXd positions_after(services::JointStateCache& states, int samples) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (int taken = 0; taken < samples;) {
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "joint states stopped arriving";
      break;
    }
    const size_t n = states.update();
    taken += static_cast<int>(n);
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return states.positions();
}

}  // namespace armstack::testing
