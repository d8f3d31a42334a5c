#pragma once
// Paths: position, velocity, acceleration and jerk at any time t (clamped to
// [0, duration]: at rest at the start before 0 and at the goal after the end).
// Vectors of any dimension (joint space or Cartesian points).
//
//   LinPath      straight line p = p0 + (p1 - p0) s(t) with one time law.
//   PtpPath      joint-space move, one synchronised law per axis: all axes
//                start and stop together (the path is not a straight line in
//                joint space unless the axes share the same law shape).
//   BlendedPath  a polyline through via points, see below.
#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "armstack/trajectory/sampled.hpp"
#include "armstack/trajectory/synchronize.hpp"
#include "armstack/trajectory/time_law.hpp"

namespace armstack::trajectory {

struct PathState {
  Eigen::VectorXd position, velocity, acceleration, jerk;
};

class LinPath {
 public:
  // Throws std::invalid_argument when the points are empty or differ in size.
  LinPath(Eigen::VectorXd start, Eigen::VectorXd goal, TimeLaw law);
  // Limits bound the norms |p'|, |p''|, |p'''| along the line.
  [[nodiscard]] static PlanResult<LinPath> plan(const Eigen::VectorXd& start,
                                                const Eigen::VectorXd& goal, LawFamily family,
                                                const MotionLimits& limits,
                                                double min_duration_s = 0.0);
  void evaluate(double t, PathState& out) const;
  [[nodiscard]] double duration() const { return trajectory::duration(law_); }
  [[nodiscard]] Eigen::Index dimension() const { return start_.size(); }
  [[nodiscard]] const Eigen::VectorXd& start() const { return start_; }
  [[nodiscard]] const Eigen::VectorXd& goal() const { return goal_; }
  [[nodiscard]] const TimeLaw& law() const { return law_; }

 private:
  Eigen::VectorXd start_, goal_;
  TimeLaw law_;
};

class PtpPath {
 public:
  // One law per axis, all of the same duration (within 1e-9 relative);
  // throws std::invalid_argument otherwise.
  PtpPath(Eigen::VectorXd start, Eigen::VectorXd goal, std::vector<TimeLaw> laws);
  // Per-joint limits; see synchronize().
  [[nodiscard]] static PlanResult<PtpPath> plan(const Eigen::VectorXd& start,
                                                const Eigen::VectorXd& goal, LawFamily family,
                                                const std::vector<MotionLimits>& limits,
                                                double min_duration_s = 0.0);
  void evaluate(double t, PathState& out) const;
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] Eigen::Index dimension() const { return start_.size(); }
  [[nodiscard]] const std::vector<TimeLaw>& laws() const { return laws_; }

 private:
  Eigen::VectorXd start_, goal_;
  std::vector<TimeLaw> laws_;
  double duration_ = 0;
};

// Linear segments between consecutive points, traversed at constant speed,
// joined at every via point by a blend in which the velocity moves from the
// incoming to the outgoing velocity along a quintic (minimum-jerk) step
//   v(t) = v_in + (v_out - v_in) (10 u^3 - 15 u^4 + 6 u^5),  u = (t - t0) / tau.
// The start and the end are the same blend from / to rest.
// Guarantees (exact, not sampled):
//   - position, velocity, acceleration and jerk continuous (C3; the step has
//     zero first and second derivative at both ends);
//   - |v| <= limits.velocity (v is a convex combination of two segment
//     velocities), |a| <= limits.acceleration, |jerk| <= limits.jerk (norms);
//   - a blend starts at most `blend_radius` before its via point along the
//     incoming segment and ends at most `blend_radius` after it along the
//     outgoing one (and at most half of either segment), so the path never
//     leaves the corridor of radius `blend_radius` around the polyline and
//     passes within `blend_radius` of every via point;
//   - the blend takes exactly the time the corner would take at the segment
//     speeds, so the total time is sum(L_i / v_i) + (tau_start + tau_end) / 2.
// Segment speeds start at limits.velocity and are lowered only where a blend
// would not fit in its radius (a heuristic, not a time-optimal solution).
class BlendedPath {
 public:
  // >= 2 points of equal size, no two consecutive equal; blend_radius > 0;
  // finite limits > 0. Otherwise status invalid_input.
  [[nodiscard]] static PlanResult<BlendedPath> plan(const std::vector<Eigen::VectorXd>& points,
                                                    double blend_radius,
                                                    const MotionLimits& limits);
  void evaluate(double t, PathState& out) const;
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] Eigen::Index dimension() const { return points_.front().size(); }
  [[nodiscard]] const std::vector<Eigen::VectorXd>& points() const { return points_; }
  [[nodiscard]] const std::vector<double>& segment_speeds() const { return speeds_; }
  // blend k joins segment k-1 to segment k (k = 0: from rest, k = n: to rest).
  [[nodiscard]] const std::vector<double>& blend_durations() const { return blend_tau_; }
  [[nodiscard]] const std::vector<double>& blend_start_times() const { return blend_start_; }

 private:
  BlendedPath() = default;
  std::vector<Eigen::VectorXd> points_, directions_;  // directions: unit, per segment
  std::vector<double> speeds_, blend_tau_, blend_start_;
  double duration_ = 0;
};

// Samples of a path for SampledTrajectory: rows are points, columns axes.
struct Samples {
  std::vector<double> times;
  Eigen::MatrixXd positions, velocities, accelerations;
};

// Samples at t = 0, dt, 2 dt, ... and always exactly at the end (the last
// interval may be shorter than dt, never shorter than 1e-9 dt). Throws
// std::invalid_argument unless dt > 0 and finite.
template <class Path>
[[nodiscard]] Samples sample(const Path& path, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("sample: dt must be > 0");
  const double total = path.duration();
  const auto intervals = static_cast<Eigen::Index>(std::ceil(total / dt - 1e-9));
  const Eigen::Index n = std::max<Eigen::Index>(intervals, 0) + 1;
  Samples out;
  out.times.resize(static_cast<size_t>(n));
  out.positions.resize(n, path.dimension());
  out.velocities.resize(n, path.dimension());
  out.accelerations.resize(n, path.dimension());
  PathState state;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = (i == n - 1) ? total : static_cast<double>(i) * dt;
    path.evaluate(t, state);
    out.times[static_cast<size_t>(i)] = t;
    out.positions.row(i) = state.position.transpose();
    out.velocities.row(i) = state.velocity.transpose();
    out.accelerations.row(i) = state.acceleration.transpose();
  }
  return out;
}

[[nodiscard]] SampledTrajectory to_sampled_trajectory(const Samples& samples);

}  // namespace armstack::trajectory
