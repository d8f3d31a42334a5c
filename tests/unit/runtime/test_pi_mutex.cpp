// PiMutex: a lock, and priority inheritance shown by the classic inversion.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "armstack/runtime/pi_mutex.hpp"
#include "armstack/runtime/realtime.hpp"

namespace armstack::runtime {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

TEST(PiMutex, ExcludesAndTryLockFails) {
  PiMutex m;
  std::unique_lock lock(m);
  std::atomic<bool> got{true};
  std::thread([&] { got = m.try_lock(); }).join();
  EXPECT_FALSE(got);
  lock.unlock();
  std::thread([&] {
    got = m.try_lock();
    if (got) m.unlock();
  }).join();
  EXPECT_TRUE(got);
}

double now_s(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

// Busy for `d` of wall time, or of this thread's CPU time (work that does
// not get done while the thread is preempted).
void spin_for(std::chrono::milliseconds d, clockid_t clock = CLOCK_MONOTONIC) {
  const double end = now_s(clock) + std::chrono::duration<double>(d).count();
  while (now_s(clock) < end) {
  }
}

// Runs `body` on a thread pinned to CPU 0 under SCHED_FIFO `priority`.
std::thread fifo_thread(int priority, std::function<void()> body) {
  return std::thread([priority, body = std::move(body)] {
    // Priority first: an ordinary thread moved onto the CPU would wait
    // there behind the real-time ones.
    sched_param sp{};
    sp.sched_priority = priority;
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(0, &one);
    pthread_setaffinity_np(pthread_self(), sizeof one, &one);
    body();
  });
}

// Low (10) holds the lock for 40 ms of its CPU time; high (30) then wants it;
// medium (20) spins for 300 ms. All on one CPU. Without inheritance medium
// keeps low from finishing and high waits ~300 ms; with it low runs at 30
// and high has the lock after low's remaining < 40 ms.
TEST(PiMutex, AHolderInheritsTheWaitersPriority) {
  if (!realtime_allowed()) GTEST_SKIP() << "SCHED_FIFO not allowed here";
  PiMutex m;
  std::atomic<bool> low_holds{false};
  std::chrono::nanoseconds high_waited{};
  std::thread low = fifo_thread(10, [&] {
    std::lock_guard lock(m);
    low_holds = true;
    spin_for(40ms, CLOCK_THREAD_CPUTIME_ID);
  });
  while (!low_holds) std::this_thread::sleep_for(1ms);
  std::thread high = fifo_thread(30, [&] {
    std::this_thread::sleep_for(5ms);  // medium is spinning by then
    const auto t0 = Clock::now();
    std::lock_guard lock(m);
    high_waited = Clock::now() - t0;
  });
  std::thread medium = fifo_thread(20, [&] { spin_for(300ms); });
  low.join();
  high.join();
  medium.join();
  EXPECT_LT(high_waited, 200ms) << "waited "
                                << std::chrono::duration<double, std::milli>(high_waited).count()
                                << " ms: the holder did not run at the waiter's priority";
}

}  // namespace
}  // namespace armstack::runtime
