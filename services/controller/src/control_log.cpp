#include "armstack/services/control_log.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "armstack/model/robot_kinematics.hpp"

namespace armstack::services {

ControlLog::ControlLog(const std::string& path, const std::string& robot,
                       const std::vector<uint32_t>& joints, double rate_hz)
    : file_(std::fopen(path.c_str(), "w")),
      joint_count_(joints.size()),
      t_(kRingRows),
      goal_(kRingRows),
      joints_(kRingRows * joints.size()) {
  if (file_ == nullptr) {
    throw std::runtime_error("--control-log " + path + ": cannot create it (" +
                             std::strerror(errno) + ")");
  }
  std::string list, columns = "t_s,goal_id";
  for (uint32_t j : joints) {
    const std::string n = std::to_string(j);
    list += (list.empty() ? "" : ",") + n;
    for (const char* c :
         {"q_ref_", "qd_ref_", "qdd_ref_", "q_", "qd_", "u_", "ff_", "fb_", "sat_", "tau_"}) {
      columns += std::string(",") + c + n;
    }
  }
  std::fprintf(file_, "# armstack control log v1\n# robot: %s\n# joints: %s\n# rate_hz: %g\n%s\n",
               robot.c_str(), list.c_str(), rate_hz, columns.c_str());
  thread_ = std::thread([this] {
    while (!stopping_.load()) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    drain();
  });
}

ControlLog::~ControlLog() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
  if (dropped_ > 0) {
    std::fprintf(file_, "# dropped_rows: %llu\n", static_cast<unsigned long long>(dropped_.load()));
  }
  std::fclose(file_);
}

void ControlLog::write(double t_s, uint64_t goal_id, const std::vector<ControlLogJoint>& joints) {
  const uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kRingRows) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const size_t slot = head % kRingRows;
  t_[slot] = t_s;
  goal_[slot] = goal_id;
  std::copy_n(joints.begin(), std::min(joints.size(), joint_count_),
              joints_.begin() + static_cast<std::ptrdiff_t>(slot * joint_count_));
  head_.store(head + 1, std::memory_order_release);
}

void ControlLog::drain() {
  const uint64_t head = head_.load(std::memory_order_acquire);
  uint64_t tail = tail_.load(std::memory_order_relaxed);
  for (; tail != head; ++tail) {
    format_row(tail % kRingRows);
    // Each row frees its slot at once: the loop may refill it while the
    // rest are formatted.
    tail_.store(tail + 1, std::memory_order_release);
  }
  std::fflush(file_);
}

void ControlLog::format_row(size_t slot) {
  std::fprintf(file_, "%.6f,%llu", t_[slot], static_cast<unsigned long long>(goal_[slot]));
  for (size_t k = 0; k < joint_count_; ++k) {
    const ControlLogJoint& j = joints_[slot * joint_count_ + k];
    // %.17g: the values read back bit for bit.
    std::fprintf(file_, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g", j.q_ref,
                 j.qd_ref, j.qdd_ref, j.q, j.qd, j.command_nm, j.feedforward_nm, j.feedback_nm,
                 j.saturated ? 1 : 0, j.applied_nm);
  }
  std::fputc('\n', file_);
}

}  // namespace armstack::services

namespace armstack::services {

TrackingError tracking_error(const std::string& control_log, const config::RobotConfig& robot,
                             std::optional<uint64_t> goal) {
  std::ifstream in(control_log);
  if (!in) throw std::runtime_error(control_log + ": cannot open the control log");
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    if (line.rfind('#', 0) == 0) continue;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) header.push_back(c);
    break;
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw std::runtime_error(control_log + ": no column " + name +
                               " (a log of every joint is needed for the Cartesian error)");
    }
    return static_cast<size_t>(it - header.begin());
  };
  const auto kinematics = model::make_kinematics(robot);
  const auto dof = static_cast<Eigen::Index>(robot.joint_count());
  const size_t goal_column = column("goal_id");
  std::vector<size_t> q_column, q_ref_column;
  for (Eigen::Index j = 0; j < dof; ++j) {
    q_column.push_back(column("q_" + std::to_string(j)));
    q_ref_column.push_back(column("q_ref_" + std::to_string(j)));
  }
  const size_t needed = std::max(*std::max_element(q_column.begin(), q_column.end()),
                                 *std::max_element(q_ref_column.begin(), q_ref_column.end()));
  Eigen::VectorXd q(dof), q_ref(dof);
  double sum = 0;
  TrackingError out;
  std::vector<double> v;
  int line_no = 0;
  while (std::getline(in, line)) {
    if (line.rfind('#', 0) == 0) continue;
    ++line_no;
    v.clear();
    std::stringstream s(line);
    bool numbers = true;
    uint64_t id = 0;
    for (std::string c; std::getline(s, c, ',');) {
      char* end = nullptr;
      if (v.size() == goal_column) {
        id = std::strtoull(c.c_str(), &end, 10);
        v.push_back(0.0);  // the id is kept exact in `id`
      } else {
        v.push_back(std::strtod(c.c_str(), &end));
      }
      numbers = numbers && end != c.c_str() && *end == '\0';
    }
    if (v.size() <= std::max(needed, goal_column)) continue;  // the last row, cut by a kill
    if (!numbers) {
      throw std::runtime_error(control_log + ": data row " + std::to_string(line_no) +
                               ": a field is not a number; is this an armstack control log?");
    }
    if (goal ? id != *goal : id == 0) continue;
    for (Eigen::Index j = 0; j < dof; ++j) {
      q[j] = v[q_column[static_cast<size_t>(j)]];
      q_ref[j] = v[q_ref_column[static_cast<size_t>(j)]];
    }
    const auto p = kinematics->forward(q), p_ref = kinematics->forward(q_ref);
    if (!p || !p_ref) continue;
    const double e = (*p - *p_ref).norm();
    sum += e * e;
    out.max_m = std::max(out.max_m, e);
    ++out.rows;
  }
  out.rms_m = out.rows > 0 ? std::sqrt(sum / out.rows) : std::nan("");
  return out;
}

}  // namespace armstack::services
