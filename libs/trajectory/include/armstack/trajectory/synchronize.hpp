#pragma once
// Multi-axis synchronisation: every axis gets a law of the same family that
// starts and ends with the others. The common duration is the slowest axis's
// minimum time (or `min_duration` if longer); each axis's fastest law is then
// stretched to it (see time_law.hpp), so every axis stays within its limits.
#include <Eigen/Core>
#include <vector>

#include "armstack/trajectory/time_law.hpp"

namespace armstack::trajectory {

struct SyncResult {
  PlanStatus status = PlanStatus::invalid_input;
  std::string message;
  double duration = 0;        // common duration, s
  std::vector<TimeLaw> laws;  // one per axis, all of `duration`, when ok
  [[nodiscard]] bool ok() const { return status == PlanStatus::ok; }
};

// `distances` may be signed (only |distance| matters); one limit per axis.
[[nodiscard]] SyncResult synchronize(LawFamily family, const Eigen::VectorXd& distances,
                                     const std::vector<MotionLimits>& limits,
                                     double min_duration_s = 0.0);

}  // namespace armstack::trajectory
