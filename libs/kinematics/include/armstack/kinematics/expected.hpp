#pragma once
// Typed errors and a small value-or-error type for the kinematics solvers.
//
// gcc 12 has no std::expected; Expected<T> below is the subset the solvers need.
// The solve functions never throw: every failure comes back as an Error with a
// code, a message that says what went wrong and by how much, and (where it
// applies) the distance out of reach, the offending joint and the singularity.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace armstack::kinematics {

enum class ErrorCode { unreachable, singular, out_of_limits, invalid_input };

enum class Singularity {
  none,
  base_axis,      // 3R: target on the base (z) axis, yaw undefined
  arm_stretched,  // 3R: sin(theta) = 0 with the arm fully stretched (d = d2 + d3)
  arm_folded,     // 3R: sin(theta) = 0 with the arm folded (d = |d2 - d3|)
  type1,          // five-bar: det B = 0, a leg stretched or folded
  type2,          // five-bar: det A = 0, the distal links collinear
};

struct Error {
  ErrorCode code;
  std::string message;
  double out_of_reach_m = 0.0;  // unreachable: how far the target lies outside the workspace
  int joint = -1;  // out_of_limits: joint index; five-bar: leg (0 = theta1, 1 = theta4)
  Singularity singularity = Singularity::none;
};

std::string_view to_string(ErrorCode code);
std::string_view to_string(Singularity singularity);

// Thrown only by Expected::value() / error() when misused (a programming error,
// never a solver outcome).
class BadExpectedAccess : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

template <class T>
class [[nodiscard]] Expected {
 public:
  using value_type = T;

  Expected(T value) : storage_(std::in_place_index<0>, std::move(value)) {}      // NOLINT
  Expected(Error error) : storage_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  [[nodiscard]] bool has_value() const noexcept { return storage_.index() == 0; }
  explicit operator bool() const noexcept { return has_value(); }

  [[nodiscard]] const T& value() const& {
    check_value();
    return *std::get_if<0>(&storage_);
  }
  [[nodiscard]] T& value() & {
    check_value();
    return *std::get_if<0>(&storage_);
  }
  [[nodiscard]] T&& value() && {
    check_value();
    return std::move(*std::get_if<0>(&storage_));
  }
  [[nodiscard]] const Error& error() const& {
    if (has_value()) throw BadExpectedAccess("Expected::error() called on a value");
    return *std::get_if<1>(&storage_);
  }
  [[nodiscard]] T value_or(T fallback) const& { return has_value() ? value() : fallback; }

  // Unchecked access (precondition: has_value()).
  const T& operator*() const& noexcept { return *std::get_if<0>(&storage_); }
  T& operator*() & noexcept { return *std::get_if<0>(&storage_); }
  const T* operator->() const noexcept { return std::get_if<0>(&storage_); }
  T* operator->() noexcept { return std::get_if<0>(&storage_); }

 private:
  void check_value() const {
    if (!has_value()) {
      throw BadExpectedAccess("Expected::value() called on an error: " +
                              std::get_if<1>(&storage_)->message);
    }
  }
  std::variant<T, Error> storage_;
};

}  // namespace armstack::kinematics
