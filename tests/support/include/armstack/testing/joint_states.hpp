#pragma once
// Waiting on joint states in multi-process tests: by samples, not by time.
#include <Eigen/Core>

#include "armstack/services/joint_state_cache.hpp"

namespace armstack::testing {

// Takes `samples` more joint-state samples (of any joints) and returns the
// latest positions; a test failure if they stop arriving for 30 s.
Eigen::VectorXd positions_after(services::JointStateCache& states, int samples);

}  // namespace armstack::testing
