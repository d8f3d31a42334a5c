#pragma once
// The latest state of every joint, from <robot>/joint_state.
#include <Eigen/Core>
#include <chrono>
#include <vector>

#include "armstack/dds/topic.hpp"

namespace armstack::services {

class JointStateCache {
 public:
  JointStateCache(const dds::Participant& participant, const std::string& robot,
                  size_t joint_count);
  // Takes new samples. Returns the number taken.
  size_t update();
  // True when every joint in `joints` (all when empty) has a state newer than `max_age`.
  [[nodiscard]] bool fresh(std::chrono::nanoseconds max_age,
                           const std::vector<uint32_t>& joints = {}) const;
  [[nodiscard]] const Eigen::VectorXd& positions() const { return positions_; }
  [[nodiscard]] const Eigen::VectorXd& velocities() const { return velocities_; }
  // Motor torque the drive reports as applied, N m.
  [[nodiscard]] const Eigen::VectorXd& motor_torques() const { return torques_; }
  // Time since joint `j`'s last state; max() when none has come yet.
  [[nodiscard]] std::chrono::nanoseconds age(uint32_t j) const;
  [[nodiscard]] dds::Reader<armstack_JointState>& reader() { return reader_; }

 private:
  dds::Reader<armstack_JointState> reader_;
  Eigen::VectorXd positions_, velocities_, torques_;
  std::vector<std::chrono::steady_clock::time_point> received_;
};

}  // namespace armstack::services
