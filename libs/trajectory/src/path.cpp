#include "armstack/trajectory/path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "plan_checks.hpp"

namespace armstack::trajectory {

namespace {

void check_points(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const char* what) {
  if (start.size() == 0 || start.size() != goal.size()) {
    throw std::invalid_argument(std::string(what) + ": start and goal must be non-empty and " +
                                "of equal size, got " + std::to_string(start.size()) + " and " +
                                std::to_string(goal.size()));
  }
  if (!start.allFinite() || !goal.allFinite()) {
    throw std::invalid_argument(std::string(what) + ": start and goal must be finite");
  }
}

// Message for PlanResult, nullopt when the points are usable.
std::optional<std::string> point_problem(const Eigen::VectorXd& start,
                                         const Eigen::VectorXd& goal) {
  if (start.size() == 0 || start.size() != goal.size()) {
    return "start and goal must be non-empty and of equal size, got " +
           std::to_string(start.size()) + " and " + std::to_string(goal.size());
  }
  if (!start.allFinite() || !goal.allFinite()) return "start and goal must be finite";
  return std::nullopt;
}

void fill(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const Eigen::VectorXd& delta,
          const PathParameter& p, PathState& out) {
  out.position = (p.s >= 1.0) ? goal : Eigen::VectorXd(start + delta * p.s);
  out.velocity = delta * p.sd;
  out.acceleration = delta * p.sdd;
  out.jerk = delta * p.sddd;
}

}  // namespace

LinPath::LinPath(Eigen::VectorXd start, Eigen::VectorXd goal, TimeLaw law)
    : start_(std::move(start)), goal_(std::move(goal)), law_(std::move(law)) {
  check_points(start_, goal_, "LinPath");
}

PlanResult<LinPath> LinPath::plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                  LawFamily family, const MotionLimits& limits,
                                  double min_duration_s) {
  if (auto why = point_problem(start, goal)) {
    return detail::fail<LinPath>(PlanStatus::invalid_input, "LIN: " + *why);
  }
  if (!std::isfinite(min_duration_s) || min_duration_s < 0.0) {
    return detail::fail<LinPath>(PlanStatus::invalid_input,
                                 "LIN: min_duration must be finite and >= 0");
  }
  const double distance = (goal - start).norm();
  auto law = plan_fastest(family, distance, limits);
  if (law.ok() && min_duration_s > trajectory::duration(*law.value)) {
    law = plan_with_duration(family, distance, limits, min_duration_s);
  }
  if (!law.ok()) return detail::fail<LinPath>(law.status, "LIN: " + law.message);
  return detail::success(LinPath(start, goal, std::move(*law.value)));
}

void LinPath::evaluate(double t, PathState& out) const {
  fill(start_, goal_, goal_ - start_, trajectory::evaluate(law_, t), out);
}

PtpPath::PtpPath(Eigen::VectorXd start, Eigen::VectorXd goal, std::vector<TimeLaw> laws)
    : start_(std::move(start)), goal_(std::move(goal)), laws_(std::move(laws)) {
  check_points(start_, goal_, "PtpPath");
  if (static_cast<Eigen::Index>(laws_.size()) != start_.size()) {
    throw std::invalid_argument("PtpPath: one time law per axis needed, got " +
                                std::to_string(laws_.size()) + " for " +
                                std::to_string(start_.size()) + " axes");
  }
  for (const auto& law : laws_) duration_ = std::max(duration_, trajectory::duration(law));
  for (size_t i = 0; i < laws_.size(); ++i) {
    if (std::abs(trajectory::duration(laws_[i]) - duration_) > 1e-9 * std::max(1.0, duration_)) {
      throw std::invalid_argument("PtpPath: axis " + std::to_string(i) +
                                  " law does not share the common duration");
    }
  }
}

PlanResult<PtpPath> PtpPath::plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                  LawFamily family, const std::vector<MotionLimits>& limits,
                                  double min_duration_s) {
  if (auto why = point_problem(start, goal)) {
    return detail::fail<PtpPath>(PlanStatus::invalid_input, "PTP: " + *why);
  }
  auto sync = synchronize(family, goal - start, limits, min_duration_s);
  if (!sync.ok()) return detail::fail<PtpPath>(sync.status, "PTP: " + sync.message);
  return detail::success(PtpPath(start, goal, std::move(sync.laws)));
}

void PtpPath::evaluate(double t, PathState& out) const {
  const Eigen::Index n = start_.size();
  out.position.resize(n);
  out.velocity.resize(n);
  out.acceleration.resize(n);
  out.jerk.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double delta = goal_[i] - start_[i];
    const PathParameter p = trajectory::evaluate(laws_[static_cast<size_t>(i)], t);
    out.position[i] = (p.s >= 1.0) ? goal_[i] : start_[i] + delta * p.s;
    out.velocity[i] = delta * p.sd;
    out.acceleration[i] = delta * p.sdd;
    out.jerk[i] = delta * p.sddd;
  }
}

SampledTrajectory to_sampled_trajectory(const Samples& samples) {
  return {samples.times, samples.positions, samples.velocities, samples.accelerations};
}

}  // namespace armstack::trajectory
