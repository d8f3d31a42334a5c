#pragma once
// Per-axis quintic polynomials between arbitrary boundary states (position,
// velocity, acceleration at both ends): how a move starts from a moving
// reference (preemption, controlled stop) without a jump in velocity or
// acceleration.
#include <Eigen/Core>

namespace armstack::planning {

struct AxisState {
  Eigen::VectorXd position, velocity, acceleration;
};

class BoundaryQuintic {
 public:
  // Throws std::invalid_argument unless duration > 0 and sizes agree.
  BoundaryQuintic(const AxisState& from, const AxisState& to, double duration);
  // State at t in [0, duration] (clamped), with jerk.
  void evaluate(double t, Eigen::VectorXd& p, Eigen::VectorXd& v, Eigen::VectorXd& a) const;
  [[nodiscard]] double duration() const { return duration_; }

 private:
  Eigen::MatrixXd c_;  // axes x 6 coefficients, p(t) = sum c_k t^k
  double duration_;
};

}  // namespace armstack::planning
