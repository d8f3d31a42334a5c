#pragma once
// Internal helpers shared by the solver sources (not installed).

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "armstack/kinematics/angles.hpp"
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

// The error code of a solver's failure kind (arm3r's BranchFailure::Kind,
// the five-bar's ModeFailure::Kind): unreachable, out of limits, else singular.
template <class Kind>
ErrorCode failure_code(Kind kind) {
  switch (kind) {
    case Kind::beyond_reach:
    case Kind::inside_reach:
      return ErrorCode::unreachable;
    case Kind::out_of_limits:
      return ErrorCode::out_of_limits;
    default:
      return ErrorCode::singular;
  }
}

// Which failure to report when no branch succeeded: the one closest to success.
inline int error_rank(ErrorCode code) {
  switch (code) {
    case ErrorCode::out_of_limits:
      return 0;
    case ErrorCode::singular:
      return 1;
    case ErrorCode::unreachable:
      return 2;
    case ErrorCode::invalid_input:
      return 3;
  }
  return 4;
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

// Setup checks shared by both robots' solvers: limits (lower <= upper, all
// finite; `names` labels the joints) and requests (finite values, an
// acceleration only with a velocity, a usable singularity tolerance).
template <class Limits, size_t N>
std::optional<Error> check_limits(const Limits* limits, const char* const (&names)[N]) {
  if (limits == nullptr) return std::nullopt;
  if (!limits->lower.allFinite() || !limits->upper.allFinite()) {
    return make_error(ErrorCode::invalid_input, "joint limits are not finite");
  }
  for (int i = 0; i < static_cast<int>(N); ++i) {
    if (limits->lower[i] > limits->upper[i]) {
      Error e = make_error(ErrorCode::invalid_input,
                           std::string("joint ") + std::to_string(i) + " (" + names[i] +
                               ") lower limit " + num(limits->lower[i]) +
                               " rad exceeds upper limit " + num(limits->upper[i]) + " rad");
      e.joint = i;
      return e;
    }
  }
  return std::nullopt;
}

// Moves each angle of `q` to its 2 pi representative inside the limits
// nearest `reference`; returns the first joint that has none (from there on
// `q` is unchanged). Builds no message: the nearest-branch search tries
// branches that are expected to fail, at every path point.
template <class Vector, class Limits>
std::optional<int> fit_into_limits(Vector& q, const Limits& limits, const Vector& reference) {
  for (int i = 0; i < static_cast<int>(q.size()); ++i) {
    double a = q[i];
    if (!fit_angle_into_limits(a, limits.lower[i], limits.upper[i], reference[i])) return i;
    q[i] = a;
  }
  return std::nullopt;
}

// The error for joint `i` at `angle` having no representative inside its
// limits: how far the nearest representative is outside, and which side.
template <class Limits, size_t N>
Error limit_violation(int i, double angle, const Limits& limits, const char* const (&names)[N]) {
  const double w = wrap_angle(angle);
  const double below = limits.lower[i] - w;
  const double above = w - limits.upper[i];
  std::string msg =
      std::string("joint ") + std::to_string(i) + " (" + names[i] + ") = " + num(w) + " rad is ";
  if (above > 0.0 && (below <= 0.0 || above <= below)) {
    msg += num(above) + " rad above the upper limit " + num(limits.upper[i]) + " rad";
  } else {
    msg += num(below) + " rad below the lower limit " + num(limits.lower[i]) + " rad";
  }
  Error e = make_error(ErrorCode::out_of_limits, std::move(msg));
  e.joint = i;
  return e;
}

// Both of the above: the error of the first joint outside its limits.
template <class Vector, class Limits, size_t N>
std::optional<Error> apply_limits(Vector& q, const Limits& limits, const Vector& reference,
                                  const char* const (&names)[N]) {
  if (const auto i = fit_into_limits(q, limits, reference)) {
    return limit_violation(*i, q[*i], limits, names);
  }
  return std::nullopt;
}

template <class Request>
std::optional<Error> check_request(const Request& r) {
  if (!r.position.allFinite()) {
    return make_error(ErrorCode::invalid_input,
                      "target position " + describe_vector(r.position) + " is not finite");
  }
  if (r.velocity && !r.velocity->allFinite()) {
    return make_error(ErrorCode::invalid_input,
                      "target velocity " + describe_vector(*r.velocity) + " is not finite");
  }
  if (r.acceleration && !r.acceleration->allFinite()) {
    return make_error(ErrorCode::invalid_input,
                      "target acceleration " + describe_vector(*r.acceleration) + " is not finite");
  }
  if (r.acceleration && !r.velocity) {
    return make_error(ErrorCode::invalid_input, "an acceleration was given without a velocity");
  }
  if (!std::isfinite(r.singular_tolerance) || r.singular_tolerance < 0.0) {
    return make_error(ErrorCode::invalid_input, "singular tolerance " + num(r.singular_tolerance) +
                                                    " must be finite and >= 0");
  }
  return std::nullopt;
}

}  // namespace armstack::kinematics::detail
