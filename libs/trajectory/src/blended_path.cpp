// Via-point path: constant-speed segments joined by minimum-jerk velocity
// blends. See path.hpp for the guarantees; the notation here:
//   segment i (0..n-1) from P_i to P_{i+1}, unit direction u_i, length L_i,
//   speed c_i; blend k (0..n) takes the velocity from V_{k-1} = c_{k-1} u_{k-1}
//   to V_k = c_k u_k (V_{-1} = V_n = 0) in tau_k. A blend covers tau/2 of
//   travel at each of its two speeds: c_{k-1} tau_k / 2 before P_k and
//   c_k tau_k / 2 after it.
#include <algorithm>
#include <cmath>
#include <string>

#include "armstack/trajectory/path.hpp"
#include "plan_checks.hpp"

namespace armstack::trajectory {

namespace {

// Quintic step sigma(u) = 10u^3 - 15u^4 + 6u^5: peak sigma' = 15/8, peak
// |sigma''| = 10 / sqrt(3).
constexpr double kPeakStepVelocity = 15.0 / 8.0;
const double kPeakStepAcceleration = 10.0 / std::sqrt(3.0);

// Shortest blend changing the velocity by `dv` (norm) within a and j.
double blend_time(double dv, const MotionLimits& l) {
  return std::max(kPeakStepVelocity * dv / l.acceleration,
                  std::sqrt(kPeakStepAcceleration * dv / l.jerk));
}

struct Geometry {
  std::vector<Eigen::VectorXd> directions;
  std::vector<double> lengths;
};

// Velocity before / after blend k.
Eigen::VectorXd velocity_in(const Geometry& g, const std::vector<double>& c, size_t k) {
  if (k == 0) return Eigen::VectorXd::Zero(g.directions.front().size());
  return c[k - 1] * g.directions[k - 1];
}
Eigen::VectorXd velocity_out(const Geometry& g, const std::vector<double>& c, size_t k) {
  if (k == c.size()) return Eigen::VectorXd::Zero(g.directions.front().size());
  return c[k] * g.directions[k];
}

// Largest factor <= 1 by which both speeds around blend k may be scaled so
// that the blend fits in its room on each side. Scaling both speeds by x
// scales the velocity change by x and tau by between sqrt(x) and x.
double fit_factor(const Geometry& g, const std::vector<double>& c, size_t k, double radius,
                  const MotionLimits& l) {
  const size_t n = c.size();
  const double dv = (velocity_out(g, c, k) - velocity_in(g, c, k)).norm();
  if (!(dv > 0.0)) return 1.0;
  const double ka = kPeakStepVelocity * dv / l.acceleration;         // tau = ka x
  const double kj = std::sqrt(kPeakStepAcceleration * dv / l.jerk);  // tau = kj sqrt(x)
  double factor = 1.0;
  auto side = [&](double speed, double room) {
    // speed x tau(x) / 2 <= room
    factor = std::min(factor, std::sqrt(2.0 * room / (speed * ka)));
    factor = std::min(factor, std::cbrt(std::pow(2.0 * room / (speed * kj), 2.0)));
  };
  if (k > 0)
    side(c[k - 1], k < n ? std::min(radius, 0.5 * g.lengths[k - 1]) : 0.5 * g.lengths[k - 1]);
  if (k < n) side(c[k], k > 0 ? std::min(radius, 0.5 * g.lengths[k]) : 0.5 * g.lengths[k]);
  return factor;
}

// Keeps rounding from putting a blend a hair beyond its room.
constexpr double kSafety = 1.0 - 1e-12;

}  // namespace

PlanResult<BlendedPath> BlendedPath::plan(const std::vector<Eigen::VectorXd>& points,
                                          double blend_radius, const MotionLimits& limits) {
  using R = PlanResult<BlendedPath>;
  if (points.size() < 2) {
    return detail::fail<BlendedPath>(PlanStatus::invalid_input,
                                     "blended path needs at least 2 points");
  }
  const Eigen::Index dim = points.front().size();
  if (dim == 0) return detail::fail<BlendedPath>(PlanStatus::invalid_input, "empty points");
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].size() != dim || !points[i].allFinite()) {
      return detail::fail<BlendedPath>(
          PlanStatus::invalid_input,
          "point " + std::to_string(i) + " is not finite or has a different size");
    }
  }
  if (!(blend_radius > 0.0) || !std::isfinite(blend_radius)) {
    return detail::fail<BlendedPath>(
        PlanStatus::invalid_input,
        "blend radius must be finite and > 0 (use separate LIN moves to stop at a point)");
  }
  if (!std::isfinite(limits.velocity) || !std::isfinite(limits.acceleration) ||
      !std::isfinite(limits.jerk) || !(limits.velocity > 0.0) || !(limits.acceleration > 0.0) ||
      !(limits.jerk > 0.0)) {
    return detail::fail<BlendedPath>(
        PlanStatus::invalid_input,
        "blended path needs finite limits > 0, got " + detail::describe(limits));
  }
  const size_t n = points.size() - 1;  // segments
  Geometry g;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::VectorXd d = points[i + 1] - points[i];
    const double len = d.norm();
    if (!(len > 0.0)) {
      return detail::fail<BlendedPath>(
          PlanStatus::invalid_input,
          "points " + std::to_string(i) + " and " + std::to_string(i + 1) + " coincide");
    }
    g.directions.push_back(d / len);
    g.lengths.push_back(len);
  }

  // Speeds: start at the limit, lower the two around any blend that does not
  // fit; then one uniform scaling guarantees every blend fits.
  std::vector<double> c(n, limits.velocity);
  for (int pass = 0; pass < 100; ++pass) {
    bool changed = false;
    for (size_t k = 0; k <= n; ++k) {
      const double f = fit_factor(g, c, k, blend_radius, limits);
      if (f < 1.0) {
        if (k > 0) c[k - 1] *= f * kSafety;
        if (k < n) c[k] *= f * kSafety;
        changed = true;
      }
    }
    if (!changed) break;
  }
  double uniform = 1.0;
  for (size_t k = 0; k <= n; ++k) {
    uniform = std::min(uniform, fit_factor(g, c, k, blend_radius, limits));
  }
  if (uniform < 1.0) {
    for (double& ci : c) ci *= uniform * kSafety;
  }

  BlendedPath path;
  path.points_ = points;
  path.directions_ = g.directions;
  path.speeds_ = c;
  path.blend_tau_.resize(n + 1);
  for (size_t k = 0; k <= n; ++k) {
    path.blend_tau_[k] = blend_time((velocity_out(g, c, k) - velocity_in(g, c, k)).norm(), limits);
  }
  path.blend_start_.resize(n + 1);
  double t = 0.0;
  for (size_t k = 0; k <= n; ++k) {
    path.blend_start_[k] = t;
    t += path.blend_tau_[k];
    if (k < n) {
      const double cruise =
          (g.lengths[k] - 0.5 * c[k] * (path.blend_tau_[k] + path.blend_tau_[k + 1])) / c[k];
      t += std::max(cruise, 0.0);
    }
  }
  path.duration_ = t;
  R r = detail::success(std::move(path));
  return r;
}

void BlendedPath::evaluate(double t, PathState& out) const {
  const size_t n = speeds_.size();
  const Eigen::Index dim = dimension();
  if (!(t > 0.0) || t >= duration_) {
    out.position = !(t > 0.0) ? points_.front() : points_.back();
    out.velocity = Eigen::VectorXd::Zero(dim);
    out.acceleration = Eigen::VectorXd::Zero(dim);
    out.jerk = Eigen::VectorXd::Zero(dim);
    return;
  }
  // Last blend starting at or before t.
  const auto it = std::upper_bound(blend_start_.begin(), blend_start_.end(), t);
  const auto k = static_cast<size_t>(std::distance(blend_start_.begin(), it)) - 1;
  const double t0 = blend_start_[k], tau = blend_tau_[k];
  if (t < t0 + tau) {
    const Eigen::VectorXd vin =
        k == 0 ? Eigen::VectorXd::Zero(dim) : Eigen::VectorXd(speeds_[k - 1] * directions_[k - 1]);
    const Eigen::VectorXd vout =
        k == n ? Eigen::VectorXd::Zero(dim) : Eigen::VectorXd(speeds_[k] * directions_[k]);
    const double u = (t - t0) / tau;
    const double u2 = u * u, u3 = u2 * u;
    const double sigma = u3 * (10.0 - 15.0 * u + 6.0 * u2);
    const double dsigma = 30.0 * u2 * (1.0 - 2.0 * u + u2);
    const double ddsigma = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2);
    const double i2 = u2 * u2 * (2.5 - 3.0 * u + u2);  // integral of sigma over [0, u]
    const double i1 = u - i2;                          // integral of 1 - sigma
    const Eigen::VectorXd dv = vout - vin;
    out.position = points_[k] - 0.5 * tau * vin + tau * (i1 * vin + i2 * vout);
    out.velocity = vin + sigma * dv;
    out.acceleration = (dsigma / tau) * dv;
    out.jerk = (ddsigma / (tau * tau)) * dv;
    return;
  }
  // Cruise on segment k, which starts at P_k + c_k u_k tau_k / 2.
  const Eigen::VectorXd v = speeds_[k] * directions_[k];
  out.position = points_[k] + (0.5 * tau + (t - t0 - tau)) * v;
  out.velocity = v;
  out.acceleration = Eigen::VectorXd::Zero(dim);
  out.jerk = Eigen::VectorXd::Zero(dim);
}

}  // namespace armstack::trajectory
