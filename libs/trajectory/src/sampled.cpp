#include "armstack/trajectory/sampled.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace armstack::trajectory {

SampledTrajectory::SampledTrajectory(std::vector<double> times, Eigen::MatrixXd positions,
                                     Eigen::MatrixXd velocities, Eigen::MatrixXd accelerations)
    : times_(std::move(times)),
      positions_(std::move(positions)),
      velocities_(std::move(velocities)),
      accelerations_(std::move(accelerations)) {
  const auto n = static_cast<Eigen::Index>(times_.size());
  if (n == 0) throw std::invalid_argument("trajectory has no points");
  if (positions_.rows() != n || velocities_.rows() != n || accelerations_.rows() != n ||
      velocities_.cols() != positions_.cols() || accelerations_.cols() != positions_.cols()) {
    throw std::invalid_argument("trajectory arrays disagree: " + std::to_string(n) + " times, " +
                                std::to_string(positions_.rows()) + " position rows");
  }
  if (times_.front() != 0.0) throw std::invalid_argument("trajectory must start at time 0");
  for (size_t i = 1; i < times_.size(); ++i) {
    if (!(times_[i] > times_[i - 1])) {
      throw std::invalid_argument("trajectory times must increase (point " + std::to_string(i) +
                                  ")");
    }
  }
  if (!positions_.allFinite() || !velocities_.allFinite() || !accelerations_.allFinite()) {
    throw std::invalid_argument("trajectory has NaN or infinite values");
  }
}

void SampledTrajectory::evaluate(double t, JointSample& out) const {
  const Eigen::Index last = positions_.rows() - 1;
  if (t <= 0.0 || last == 0) {
    const Eigen::Index row = (t <= 0.0) ? 0 : last;
    out.position = positions_.row(row).transpose();
    out.velocity = velocities_.row(row).transpose();
    out.acceleration = accelerations_.row(row).transpose();
    return;
  }
  if (t >= times_.back()) {  // ended: hold the last position at rest
    out.position = positions_.row(last).transpose();
    out.velocity = Eigen::VectorXd::Zero(positions_.cols());
    out.acceleration = Eigen::VectorXd::Zero(positions_.cols());
    return;
  }
  // Find interval [i, i+1] containing t: from the last one used when t is
  // in it or the next, else by bisection (a controller evaluates at two
  // nearby times per tick, and a late tick may jump several intervals).
  size_t i = std::min(hint_, times_.size() - 2);
  if (t < times_[i] || t > times_[std::min(i + 2, times_.size() - 1)]) {
    const auto above = std::upper_bound(times_.begin(), times_.end(), t);
    i = std::clamp<size_t>(static_cast<size_t>(above - times_.begin()), 1, times_.size() - 1) - 1;
  }
  while (t > times_[i + 1]) ++i;
  hint_ = i;
  const auto r0 = static_cast<Eigen::Index>(i);
  const double h = times_[i + 1] - times_[i];
  const double u = (t - times_[i]) / h;
  // Quintic Hermite basis on u in [0, 1] (position, h*velocity, h^2*acceleration).
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double h00 = 1 - 10 * u3 + 15 * u4 - 6 * u5, h01 = 10 * u3 - 15 * u4 + 6 * u5;
  const double h10 = u - 6 * u3 + 8 * u4 - 3 * u5, h11 = -4 * u3 + 7 * u4 - 3 * u5;
  const double h20 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5), h21 = 0.5 * (u3 - 2 * u4 + u5);
  // First derivatives (d/du).
  const double d00 = -30 * u2 + 60 * u3 - 30 * u4, d01 = -d00;
  const double d10 = 1 - 18 * u2 + 32 * u3 - 15 * u4, d11 = -12 * u2 + 28 * u3 - 15 * u4;
  const double d20 = 0.5 * (2 * u - 9 * u2 + 12 * u3 - 5 * u4),
               d21 = 0.5 * (3 * u2 - 8 * u3 + 5 * u4);
  // Second derivatives (d2/du2).
  const double s00 = -60 * u + 180 * u2 - 120 * u3, s01 = -s00;
  const double s10 = -36 * u + 96 * u2 - 60 * u3, s11 = -24 * u + 84 * u2 - 60 * u3;
  const double s20 = 0.5 * (2 - 18 * u + 36 * u2 - 20 * u3),
               s21 = 0.5 * (6 * u - 24 * u2 + 20 * u3);
  const auto p0 = positions_.row(r0), p1 = positions_.row(r0 + 1);
  const auto v0 = velocities_.row(r0), v1 = velocities_.row(r0 + 1);
  const auto a0 = accelerations_.row(r0), a1 = accelerations_.row(r0 + 1);
  const double hh = h * h;
  out.position =
      (h00 * p0 + h01 * p1 + h * (h10 * v0 + h11 * v1) + hh * (h20 * a0 + h21 * a1)).transpose();
  out.velocity =
      ((d00 * p0 + d01 * p1) / h + (d10 * v0 + d11 * v1) + h * (d20 * a0 + d21 * a1)).transpose();
  out.acceleration =
      ((s00 * p0 + s01 * p1) / hh + (s10 * v0 + s11 * v1) / h + (s20 * a0 + s21 * a1)).transpose();
}

}  // namespace armstack::trajectory
