#pragma once
// Trajectories sent as samples (time, position, velocity, acceleration) and
// evaluated between them by quintic Hermite interpolation, which matches
// position, velocity and acceleration at both ends of every interval (and so
// reproduces any quintic polynomial exactly).
#include <Eigen/Core>
#include <vector>

namespace armstack::trajectory {

struct JointSample {
  Eigen::VectorXd position, velocity, acceleration;
};

class SampledTrajectory {
 public:
  SampledTrajectory() = default;
  // `times` strictly increasing, starting at 0; each matrix is (points x joints).
  // Throws std::invalid_argument when sizes disagree or times do not increase.
  SampledTrajectory(std::vector<double> times, Eigen::MatrixXd positions,
                    Eigen::MatrixXd velocities, Eigen::MatrixXd accelerations);

  // State at time t: before 0 the first sample; from the end on the last
  // position at rest (zero velocity and acceleration), so a controller
  // holding there feeds nothing forward.
  void evaluate(double t, JointSample& out) const;
  [[nodiscard]] double duration() const { return times_.empty() ? 0.0 : times_.back(); }
  [[nodiscard]] bool empty() const { return times_.empty(); }
  [[nodiscard]] Eigen::Index joint_count() const { return positions_.cols(); }
  // A view (no copy): the controller reads it every tick while settling.
  [[nodiscard]] auto final_position() const {
    return positions_.row(positions_.rows() - 1).transpose();
  }

 private:
  std::vector<double> times_;
  Eigen::MatrixXd positions_, velocities_, accelerations_;
  mutable size_t hint_ = 0;  // last interval, evaluations mostly move forward
};

}  // namespace armstack::trajectory
