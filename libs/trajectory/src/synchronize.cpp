#include "armstack/trajectory/synchronize.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace armstack::trajectory {

SyncResult synchronize(LawFamily family, const Eigen::VectorXd& distances,
                       const std::vector<MotionLimits>& limits, double min_duration_s) {
  SyncResult out;
  const auto n = static_cast<size_t>(distances.size());
  if (limits.size() != n) {
    out.message = "synchronize: " + std::to_string(n) + " distances but " +
                  std::to_string(limits.size()) + " limits";
    return out;
  }
  if (!std::isfinite(min_duration_s) || min_duration_s < 0.0) {
    out.message = "synchronize: min_duration must be finite and >= 0";
    return out;
  }
  double common = min_duration_s;
  for (size_t i = 0; i < n; ++i) {
    const auto fast =
        plan_fastest(family, std::abs(distances[static_cast<Eigen::Index>(i)]), limits[i]);
    if (!fast.ok()) {
      out.status = fast.status;
      out.message = "axis " + std::to_string(i) + ": " + fast.message;
      return out;
    }
    common = std::max(common, duration(*fast.value));
  }
  out.laws.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    auto law = plan_with_duration(family, std::abs(distances[static_cast<Eigen::Index>(i)]),
                                  limits[i], common);
    if (!law.ok()) {  // cannot happen for a duration >= every minimum; kept as a guard
      out.status = law.status;
      out.message = "axis " + std::to_string(i) + ": " + law.message;
      out.laws.clear();
      return out;
    }
    out.laws.push_back(std::move(*law.value));
  }
  out.status = PlanStatus::ok;
  out.duration = common;
  return out;
}

}  // namespace armstack::trajectory
