#include <gtest/gtest.h>
#include <signal.h>

#include <thread>

#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/service.hpp"
#include "armstack/runtime/stop.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::runtime {
namespace {

using namespace std::chrono_literals;

TEST(FixedRateLoop, KeepsItsScheduleAndCountsIterations) {
  FixedRateLoop loop(500.0);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 100; ++i) loop.wait_next();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Absolute-time wake-ups: 100 periods of 2 ms take at least 198 ms (never
  // less: it does not run ahead).
  EXPECT_GE(elapsed, 0.198);
  const LoopStatistics s = loop.statistics();
  EXPECT_EQ(s.iterations, 100u);
  EXPECT_GT(s.period_p50_us, 1000.0);
  EXPECT_GE(s.period_max_us, s.period_p99_us);
  EXPECT_GE(s.period_p99_us, s.period_p50_us);
}

TEST(FixedRateLoop, OverrunsAreCountedAndSkipped) {
  FixedRateLoop loop(1000.0);
  loop.wait_next();
  std::this_thread::sleep_for(5ms);  // the work of one tick takes five periods
  loop.wait_next();
  loop.wait_next();
  EXPECT_GE(loop.statistics().overruns, 1u);
  EXPECT_THROW(FixedRateLoop(0.0), std::invalid_argument);
}

TEST(StopSource, WaitReturnsWhenStopped) {
  StopSource stop;
  EXPECT_FALSE(stop.wait_for(1ms));
  std::thread t([&] { stop.request_stop(); });
  EXPECT_TRUE(stop.wait_for(10s));
  t.join();
  EXPECT_TRUE(stop.stop_requested());
}

TEST(SignalStopper, SigtermRequestsStop) {
  StopSource stop;
  SignalStopper stopper(stop);
  ::kill(::getpid(), SIGTERM);
  EXPECT_TRUE(stop.wait_for(10s));
  EXPECT_EQ(stopper.received(), SIGTERM);
}

TEST(HealthStatus, ReportsChanges) {
  HealthStatus h;
  EXPECT_FALSE(h.set(ServiceState::starting, "waiting"));
  EXPECT_TRUE(h.set(ServiceState::ready));
  EXPECT_EQ(h.snapshot().state, ServiceState::ready);
  EXPECT_EQ(to_string(ServiceState::degraded), "degraded");
}

TEST(Topics, NamespacedByRobot) {
  EXPECT_EQ(topics::name("arm3r", topics::kGoal), "arm3r/goal");
}

}  // namespace
}  // namespace armstack::runtime
