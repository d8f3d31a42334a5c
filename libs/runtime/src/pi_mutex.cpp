#include "armstack/runtime/pi_mutex.hpp"

#include <cerrno>
#include <system_error>

namespace armstack::runtime {

namespace {
void check(int rc, const char* what) {
  if (rc != 0) throw std::system_error(rc, std::generic_category(), what);
}
}  // namespace

PiMutex::PiMutex() {
  pthread_mutexattr_t attr;
  check(pthread_mutexattr_init(&attr), "pthread_mutexattr_init");
  const int rc = pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
  if (rc == 0) check(pthread_mutex_init(&mutex_, &attr), "pthread_mutex_init");
  pthread_mutexattr_destroy(&attr);
  check(rc, "pthread_mutexattr_setprotocol(PTHREAD_PRIO_INHERIT)");
}

PiMutex::~PiMutex() {
  pthread_mutex_destroy(&mutex_);
}

void PiMutex::lock() {
  check(pthread_mutex_lock(&mutex_), "pthread_mutex_lock");
}

bool PiMutex::try_lock() {
  const int rc = pthread_mutex_trylock(&mutex_);
  if (rc == EBUSY) return false;
  check(rc, "pthread_mutex_trylock");
  return true;
}

void PiMutex::unlock() {
  check(pthread_mutex_unlock(&mutex_), "pthread_mutex_unlock");
}

}  // namespace armstack::runtime
