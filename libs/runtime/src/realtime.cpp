#include "armstack/runtime/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace armstack::runtime {

RealtimeMode parse_realtime_mode(const std::string& text) {
  if (text == "off") return RealtimeMode::off;
  if (text == "auto") return RealtimeMode::best_effort;
  if (text == "required") return RealtimeMode::required;
  throw std::invalid_argument("real-time mode '" + text + "' is not one of off, auto, required");
}

RealtimeOutcome lock_process_memory() {
#ifdef MCL_ONFAULT
  const int flags = MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT;
#else
  const int flags = MCL_CURRENT | MCL_FUTURE;
#endif
  if (mlockall(flags) == 0) return {true, "memory locked (mlockall)"};
  const int error = errno;
  return {false, std::string("cannot lock memory: ") + std::strerror(error) +
                     " (run as root, grant CAP_IPC_LOCK, or raise the memlock limit)"};
}

bool realtime_allowed() {
  bool granted = false;
  std::thread probe([&] { granted = make_thread_realtime(1).granted; });
  probe.join();
  return granted;
}

RealtimeOutcome make_thread_realtime(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) return {true, "SCHED_FIFO priority " + std::to_string(priority)};
  return {false, std::string("cannot use SCHED_FIFO: ") + std::strerror(rc) +
                     " (run as root, grant CAP_SYS_NICE, or set an rtprio limit)"};
}

void prepare_loop_thread(RealtimeMode mode, spdlog::logger& log) {
  if (mode == RealtimeMode::off) return;
  const RealtimeOutcome outcome = make_thread_realtime(kLoopPriority);
  if (outcome.granted) {
    log.info("loop thread: {}", outcome.detail);
  } else if (mode == RealtimeMode::required) {
    throw std::runtime_error("--realtime required: " + outcome.detail);
  } else {
    log.warn("loop thread at normal priority, expect more jitter: {}", outcome.detail);
  }
}

}  // namespace armstack::runtime
