#include "armstack/trajectory/limit_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armstack::trajectory {

const char* to_string(LimitKind kind) {
  switch (kind) {
    case LimitKind::position_min:
      return "position_min";
    case LimitKind::position_max:
      return "position_max";
    case LimitKind::velocity:
      return "velocity";
    case LimitKind::acceleration:
      return "acceleration";
  }
  return "unknown";
}

namespace {

void check_sizes(const Samples& s, const JointLimits& l) {
  const auto rows = static_cast<Eigen::Index>(s.times.size());
  const Eigen::Index joints = s.positions.cols();
  if (s.positions.rows() != rows || s.velocities.rows() != rows || s.accelerations.rows() != rows ||
      s.velocities.cols() != joints || s.accelerations.cols() != joints) {
    throw std::invalid_argument("limit check: sample arrays disagree in size");
  }
  if (l.position_min.size() != joints || l.position_max.size() != joints ||
      l.velocity.size() != joints || l.acceleration.size() != joints) {
    throw std::invalid_argument("limit check: limits for " + std::to_string(joints) +
                                " joints needed");
  }
}

}  // namespace

std::optional<LimitViolation> first_violation(const Samples& samples, const JointLimits& limits,
                                              double tolerance) {
  check_sizes(samples, limits);
  const Eigen::Index joints = samples.positions.cols();
  auto slack = [tolerance](double limit) { return tolerance * std::max(1.0, std::abs(limit)); };
  for (Eigen::Index r = 0; r < samples.positions.rows(); ++r) {
    const double t = samples.times[static_cast<size_t>(r)];
    auto make = [&](LimitKind kind, Eigen::Index j, double value, double allowed) {
      return LimitViolation{kind, j, r, t, value, allowed};
    };
    for (Eigen::Index j = 0; j < joints; ++j) {
      const double p = samples.positions(r, j);
      if (!(p >= limits.position_min[j] - slack(limits.position_min[j]))) {
        return make(LimitKind::position_min, j, p, limits.position_min[j]);
      }
    }
    for (Eigen::Index j = 0; j < joints; ++j) {
      const double p = samples.positions(r, j);
      if (!(p <= limits.position_max[j] + slack(limits.position_max[j]))) {
        return make(LimitKind::position_max, j, p, limits.position_max[j]);
      }
    }
    for (Eigen::Index j = 0; j < joints; ++j) {
      const double v = samples.velocities(r, j);
      if (!(std::abs(v) <= limits.velocity[j] + slack(limits.velocity[j]))) {
        return make(LimitKind::velocity, j, v, limits.velocity[j]);
      }
    }
    for (Eigen::Index j = 0; j < joints; ++j) {
      const double a = samples.accelerations(r, j);
      if (!(std::abs(a) <= limits.acceleration[j] + slack(limits.acceleration[j]))) {
        return make(LimitKind::acceleration, j, a, limits.acceleration[j]);
      }
    }
  }
  return std::nullopt;
}

LimitRatios worst_ratios(const Samples& samples, const JointLimits& limits) {
  check_sizes(samples, limits);
  LimitRatios out;
  for (Eigen::Index j = 0; j < samples.positions.cols(); ++j) {
    if (samples.positions.rows() == 0) break;
    out.velocity = std::max(out.velocity,
                            samples.velocities.col(j).cwiseAbs().maxCoeff() / limits.velocity[j]);
    out.acceleration =
        std::max(out.acceleration,
                 samples.accelerations.col(j).cwiseAbs().maxCoeff() / limits.acceleration[j]);
  }
  return out;
}

double time_scaling_factor(double worst_velocity_ratio, double worst_acceleration_ratio) {
  if (!(worst_velocity_ratio >= 0.0) || !(worst_acceleration_ratio >= 0.0) ||
      !std::isfinite(worst_velocity_ratio) || !std::isfinite(worst_acceleration_ratio)) {
    throw std::invalid_argument("time scaling: ratios must be finite and >= 0");
  }
  return std::max({1.0, worst_velocity_ratio, std::sqrt(worst_acceleration_ratio)});
}

double time_scaling_factor(const LimitRatios& ratios) {
  return time_scaling_factor(ratios.velocity, ratios.acceleration);
}

Samples time_scaled(const Samples& samples, double k) {
  if (!(k > 0.0) || !std::isfinite(k)) {
    throw std::invalid_argument("time scaling factor must be finite and > 0");
  }
  Samples out;
  out.times.reserve(samples.times.size());
  for (double t : samples.times) out.times.push_back(k * t);
  out.positions = samples.positions;
  out.velocities = samples.velocities / k;
  out.accelerations = samples.accelerations / (k * k);
  return out;
}

}  // namespace armstack::trajectory
