#include "armstack/services/control_log.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace armstack::services {

namespace {
constexpr size_t kBufferBytes = 1 << 20;
}

ControlLog::ControlLog(const std::string& path, const std::string& robot,
                       const std::vector<uint32_t>& joints, double rate_hz)
    : file_(std::fopen(path.c_str(), "w")), buffer_(new char[kBufferBytes]) {
  if (file_ == nullptr) {
    throw std::runtime_error("--control-log " + path + ": cannot create it (" +
                             std::strerror(errno) + ")");
  }
  std::setvbuf(file_, buffer_.get(), _IOFBF, kBufferBytes);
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
}

ControlLog::~ControlLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void ControlLog::write(double t_s, uint64_t goal_id, const std::vector<ControlLogJoint>& joints) {
  std::fprintf(file_, "%.6f,%llu", t_s, static_cast<unsigned long long>(goal_id));
  for (const ControlLogJoint& j : joints) {
    // %.17g: the values read back bit for bit.
    std::fprintf(file_, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g", j.q_ref,
                 j.qd_ref, j.qdd_ref, j.q, j.qd, j.command_nm, j.feedforward_nm, j.feedback_nm,
                 j.saturated ? 1 : 0, j.applied_nm);
  }
  std::fputc('\n', file_);
}

}  // namespace armstack::services
