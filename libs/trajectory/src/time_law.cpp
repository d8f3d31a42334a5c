#include "armstack/trajectory/time_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armstack::trajectory {

QuinticTimeLaw::QuinticTimeLaw(double duration_s) : duration_(duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("quintic time law needs a finite duration > 0, got " +
                                std::to_string(duration_s));
  }
}

PathParameter QuinticTimeLaw::at(double t) const {
  const double T = duration_;
  if (t <= 0.0) return {0.0, 0.0, 0.0, 60.0 / (T * T * T)};
  if (t >= T) return {1.0, 0.0, 0.0, 60.0 / (T * T * T)};
  const double u = t / T;
  const double u2 = u * u;
  const double u3 = u2 * u;
  return {
      u3 * (10.0 - 15.0 * u + 6.0 * u2),
      30.0 * u2 * (1.0 - 2.0 * u + u2) / T,
      60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (T * T),
      60.0 * (1.0 - 6.0 * u + 6.0 * u2) / (T * T * T),
  };
}

double QuinticTimeLaw::peak_velocity() const { return 15.0 / (8.0 * duration_); }

double QuinticTimeLaw::peak_acceleration() const {
  return 10.0 / (std::sqrt(3.0) * duration_ * duration_);
}

}  // namespace armstack::trajectory
