#pragma once
// Point-to-point time laws: s(t) from 0 to 1 over [0, duration].

namespace armstack::trajectory {

struct PathParameter {
  double s = 0;    // 0..1
  double sd = 0;   // ds/dt, 1/s
  double sdd = 0;  // d2s/dt2, 1/s^2
  double sddd = 0; // jerk, 1/s^3
};

// Quintic (minimum-jerk) law: s = 10 u^3 - 15 u^4 + 6 u^5, u = t / T.
// Zero velocity and acceleration at both ends; clamps t to [0, T].
class QuinticTimeLaw {
 public:
  explicit QuinticTimeLaw(double duration_s);  // throws std::invalid_argument unless > 0
  [[nodiscard]] PathParameter at(double t) const;
  [[nodiscard]] double duration() const { return duration_; }
  // Peak |sd| and |sdd| over the move: 15/(8T) and 10/(sqrt(3) T^2).
  [[nodiscard]] double peak_velocity() const;
  [[nodiscard]] double peak_acceleration() const;

 private:
  double duration_;
};

}  // namespace armstack::trajectory
