#include <cmath>

#include "armstack/kinematics/angles.hpp"
#include "armstack/kinematics/expected.hpp"

namespace armstack::kinematics {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::unreachable:
      return "unreachable";
    case ErrorCode::singular:
      return "singular";
    case ErrorCode::out_of_limits:
      return "out_of_limits";
    case ErrorCode::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

std::string_view to_string(Singularity singularity) {
  switch (singularity) {
    case Singularity::none:
      return "none";
    case Singularity::base_axis:
      return "base_axis";
    case Singularity::arm_stretched:
      return "arm_stretched";
    case Singularity::arm_folded:
      return "arm_folded";
    case Singularity::type1:
      return "type1";
    case Singularity::type2:
      return "type2";
  }
  return "unknown";
}

bool fit_angle_into_limits(double& angle, double lower, double upper, double reference) noexcept {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // Representative nearest the reference, then step by 2 pi towards the interval.
  const double nearest = reference + wrap_angle(angle - reference);
  if (nearest >= lower && nearest <= upper) {
    angle = nearest;
    return true;
  }
  // Candidates inside [lower, upper]: nearest + 2 pi k. Take the ones closest to the
  // reference on either side.
  const double k_lo = std::ceil((lower - nearest) / kTwoPi);
  const double k_hi = std::floor((upper - nearest) / kTwoPi);
  if (k_lo > k_hi) return false;
  const double a = nearest + k_lo * kTwoPi;  // smallest inside
  const double b = nearest + k_hi * kTwoPi;  // largest inside
  angle = std::abs(a - reference) <= std::abs(b - reference) ? a : b;
  return true;
}

}  // namespace armstack::kinematics
