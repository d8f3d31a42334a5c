#pragma once
// Every control tick as a CSV row ("armstack control log v1", read by
// `armstack plot`): reference, measurement and the command's parts per joint.
// Rows go through a 1 MiB stdio buffer, so the loop writes to memory and the
// kernel sees one write per ~1,300 ticks (3 joints).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace armstack::services {

struct ControlLogJoint {
  double q_ref = 0, qd_ref = 0, qdd_ref = 0;  // reference, rad, rad/s, rad/s^2
  double q = 0, qd = 0;                       // measured
  double command_nm = 0, feedforward_nm = 0, feedback_nm = 0;
  bool saturated = false;
  double applied_nm = 0;  // motor torque the driver reports
};

class ControlLog {
 public:
  // Throws std::runtime_error naming the file when it cannot be created.
  ControlLog(const std::string& path, const std::string& robot, const std::vector<uint32_t>& joints,
             double rate_hz);
  ControlLog(const ControlLog&) = delete;
  ControlLog& operator=(const ControlLog&) = delete;
  ~ControlLog();
  // `joints` in the order given to the constructor.
  // t_s: CLOCK_MONOTONIC seconds, shared by every process on the host, so
  // the logs of per-joint controllers merge on it.
  void write(double t_s, uint64_t goal_id, const std::vector<ControlLogJoint>& joints);

 private:
  std::FILE* file_ = nullptr;
  std::unique_ptr<char[]> buffer_;
};

}  // namespace armstack::services
