#include "armstack/planning/boundary_quintic.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace armstack::planning {

BoundaryQuintic::BoundaryQuintic(const AxisState& from, const AxisState& to, double duration)
    : duration_(duration) {
  const Eigen::Index n = from.position.size();
  if (!(duration > 0) || !std::isfinite(duration)) {
    throw std::invalid_argument("boundary quintic needs a duration > 0");
  }
  for (const auto* v :
       {&from.velocity, &from.acceleration, &to.position, &to.velocity, &to.acceleration}) {
    if (v->size() != n) throw std::invalid_argument("boundary quintic: state sizes disagree");
  }
  const double T = duration, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  c_.resize(n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double p0 = from.position[i], v0 = from.velocity[i], a0 = from.acceleration[i];
    const double p1 = to.position[i], v1 = to.velocity[i], a1 = to.acceleration[i];
    c_(i, 0) = p0;
    c_(i, 1) = v0;
    c_(i, 2) = 0.5 * a0;
    c_(i, 3) = (20 * (p1 - p0) - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / (2 * T3);
    c_(i, 4) = (30 * (p0 - p1) + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / (2 * T4);
    c_(i, 5) = (12 * (p1 - p0) - 6 * (v1 + v0) * T - (a0 - a1) * T2) / (2 * T5);
  }
}

void BoundaryQuintic::evaluate(double t, Eigen::VectorXd& p, Eigen::VectorXd& v,
                               Eigen::VectorXd& a) const {
  const double s = std::clamp(t, 0.0, duration_);
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  p = c_.col(0) + c_.col(1) * s + c_.col(2) * s2 + c_.col(3) * s3 + c_.col(4) * s4 + c_.col(5) * s5;
  v = c_.col(1) + 2 * c_.col(2) * s + 3 * c_.col(3) * s2 + 4 * c_.col(4) * s3 + 5 * c_.col(5) * s4;
  a = 2 * c_.col(2) + 6 * c_.col(3) * s + 12 * c_.col(4) * s2 + 20 * c_.col(5) * s3;
}

}  // namespace armstack::planning
