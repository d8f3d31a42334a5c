#pragma once
// Internal helpers shared by the solver sources (not installed).

#include <Eigen/Core>
#include <cstdio>
#include <string>

#include "armstack/kinematics/expected.hpp"

namespace armstack::kinematics::detail {

// Relative reach tolerance: targets this close (relative to the reach) outside a
// workspace boundary are accepted and the cosines clamped (EQUATIONS.md sec 1).
inline constexpr double kReachRelTol = 1e-12;

// "%.6g" formatting for messages.
inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline Error make_error(ErrorCode code, std::string message) {
  return Error{code, std::move(message)};
}

inline double clamp_unit(double c) {
  return c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
}

template <int N>
std::string describe_vector(const Eigen::Matrix<double, N, 1>& v) {
  std::string s = "(";
  for (int i = 0; i < N; ++i) {
    if (i) s += ", ";
    s += num(v[i]);
  }
  return s + ")";
}

}  // namespace armstack::kinematics::detail
