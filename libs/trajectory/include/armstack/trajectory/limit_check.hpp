#pragma once
// Checking sampled joint trajectories against joint limits, and the uniform
// time scaling that makes a too-fast trajectory feasible. Checks the samples
// only, not what an interpolator does between them.
#include <Eigen/Core>
#include <optional>

#include "armstack/trajectory/path.hpp"

namespace armstack::trajectory {

struct JointLimits {
  Eigen::VectorXd position_min, position_max;  // rad or m
  Eigen::VectorXd velocity;                    // |v| max, > 0
  Eigen::VectorXd acceleration;                // |a| max, > 0
};

enum class LimitKind { position_min, position_max, velocity, acceleration };
[[nodiscard]] const char* to_string(LimitKind kind);

struct LimitViolation {
  LimitKind kind = LimitKind::position_min;
  Eigen::Index joint = 0;
  Eigen::Index sample = 0;  // row in the samples
  double time = 0;          // s
  double value = 0;         // offending value (signed)
  double allowed = 0;       // the limit it crossed (max for |v|, |a|)
};

// The earliest sample that breaks a limit; within one sample the order is
// position_min, position_max, velocity, acceleration, then joint index.
// A value counts as a violation when it exceeds the limit by more than
// tolerance * max(1, |limit|). Throws std::invalid_argument when the sizes of
// samples and limits disagree.
[[nodiscard]] std::optional<LimitViolation> first_violation(const Samples& samples,
                                                            const JointLimits& limits,
                                                            double tolerance = 1e-9);

// Worst |v_i| / v_max_i and |a_i| / a_max_i over all samples and joints.
struct LimitRatios {
  double velocity = 0;
  double acceleration = 0;
};
[[nodiscard]] LimitRatios worst_ratios(const Samples& samples, const JointLimits& limits);

// Slowing a trajectory down by k (t -> k t) divides velocities by k and
// accelerations by k^2, so k = max(1, velocity_ratio, sqrt(acceleration_ratio))
// is the smallest factor that brings both ratios to <= 1. Position limits are
// not changed by time scaling. Throws std::invalid_argument for NaN / negative.
[[nodiscard]] double time_scaling_factor(double worst_velocity_ratio,
                                         double worst_acceleration_ratio);
[[nodiscard]] double time_scaling_factor(const LimitRatios& ratios);

// The same samples at times k t with velocities / k and accelerations / k^2.
// Throws std::invalid_argument unless k > 0 and finite.
[[nodiscard]] Samples time_scaled(const Samples& samples, double k);

}  // namespace armstack::trajectory
