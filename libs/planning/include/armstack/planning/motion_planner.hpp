#pragma once
// Plans a move of a configured robot: LIN (straight Cartesian line) or PTP
// (joint space), with a time law, from rest or from a moving reference,
// sampled, converted to joint space and checked against every limit. When a
// requested duration breaks a velocity or acceleration limit the move is
// stretched to the fastest feasible one or rejected, as asked.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "armstack/config/robot.hpp"
#include "armstack/kinematics/expected.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/trajectory/time_law.hpp"

namespace armstack::planning {

enum class Motion { lin, ptp };
enum class Law { quintic, trapezoidal, scurve };
enum class OnLimit { stretch, reject };

std::string_view to_string(Motion motion);
std::string_view to_string(Law law);

struct StartState {
  Eigen::VectorXd q, qd, qdd;  // joint reference the move starts from
  [[nodiscard]] bool moving() const;
  static StartState at_rest(const Eigen::VectorXd& q);
};

struct MotionRequest {
  StartState start;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // m (five-bar: z ignored)
  Motion motion = Motion::lin;
  Law law = Law::quintic;
  double duration = 0;  // s; <= 0: the fastest within the limits
  OnLimit on_limit = OnLimit::stretch;
};

struct PlannedMotion {
  std::vector<double> times;   // s from the start, uniform spacing, last = duration
  Eigen::MatrixXd q, qd, qdd;  // points x joints
  Eigen::MatrixXd p, v, a;     // points x 3: end effector
  Motion motion = Motion::lin;
  double duration = 0;
  std::string summary;  // one line for logs and status
};

// A limit broken by a sampled motion.
struct Violation {
  enum Kind {
    none,
    joint_position,
    joint_velocity,
    joint_acceleration,
    speed,
    acceleration
  } kind = none;
  int joint = -1;
  double value = 0, limit = 0, time = 0;
  double ratio = 0;  // how much faster than allowed, as a time-scaling factor (>1 = too fast)
  [[nodiscard]] std::string describe(const config::RobotConfig& robot) const;
};

class MotionPlanner {
 public:
  explicit MotionPlanner(const config::RobotConfig& robot);
  [[nodiscard]] kinematics::Expected<PlannedMotion> plan(const MotionRequest& request) const;
  // A controlled stop from a moving reference, in joint space, within the
  // joint acceleration limits.
  [[nodiscard]] kinematics::Expected<PlannedMotion> plan_stop(const StartState& start) const;
  [[nodiscard]] const model::RobotKinematics& kinematics() const { return *kinematics_; }

 private:
  // How s(t) runs for a move from rest: one law along a LIN path, one per
  // joint for PTP (all of the same duration). Empty for moves from a moving
  // reference, which use a boundary quintic.
  struct Laws {
    std::vector<trajectory::TimeLaw> laws;
    double duration = 0;
  };
  // The laws of the chosen family lasting `duration`, or (stretch) the
  // fastest ones when `duration` is too short; an error when rejecting.
  [[nodiscard]] kinematics::Expected<Laws> laws_for(const MotionRequest& request,
                                                    const model::CartesianState& start,
                                                    const Eigen::VectorXd& q_target,
                                                    double duration, bool may_stretch) const;
  [[nodiscard]] kinematics::Expected<PlannedMotion> sample(const MotionRequest& request,
                                                           const model::CartesianState& start,
                                                           const Eigen::VectorXd& q_target,
                                                           const Laws& laws, double duration) const;
  // The worst broken limit; Cartesian limits only when `cartesian`.
  [[nodiscard]] Violation check(const PlannedMotion& motion, bool cartesian = true) const;
  [[nodiscard]] double fastest_guess(const MotionRequest& request,
                                     const model::CartesianState& start,
                                     const Eigen::VectorXd& q_target) const;

  const config::RobotConfig& robot_;
  std::unique_ptr<model::RobotKinematics> kinematics_;
  Eigen::VectorXd q_min_, q_max_, qd_max_, qdd_max_;
  double speed_max_, acceleration_max_, jerk_max_, sample_period_, max_duration_;
};

}  // namespace armstack::planning
