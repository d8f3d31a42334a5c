#pragma once
// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT), for state that a
// SCHED_FIFO loop shares with a lower-priority thread such as a DDS listener:
// while the listener holds it and the loop waits, the listener runs at the
// loop's priority, so no thread of middle priority can keep the loop waiting.
// Meets Lockable, so std::lock_guard and std::unique_lock work with it.
#include <pthread.h>

namespace armstack::runtime {

class PiMutex {
 public:
  PiMutex();
  ~PiMutex();
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;

  void lock();
  bool try_lock();
  void unlock();

 private:
  pthread_mutex_t mutex_;
};

}  // namespace armstack::runtime
