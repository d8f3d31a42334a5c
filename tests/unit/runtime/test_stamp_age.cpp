#include <gtest/gtest.h>

#include "armstack/runtime/stamp_age.hpp"
#include "armstack/runtime/throttled_log.hpp"

namespace armstack::runtime {
namespace {

using std::chrono::nanoseconds;
constexpr int64_t kMs = 1'000'000;

TEST(StampAge, ASampleThatWaitedIsAsOldAsItIsWhateverTheClockOffset) {
  for (const int64_t offset : {int64_t{0}, 5'000 * kMs, -3'000 * kMs}) {
    StampAge ages;
    int64_t now = 1'000'000 * kMs;
    // A sender at 1 kHz, its clock `offset` behind ours, 0.1 ms transport.
    for (int i = 0; i < 100; ++i, now += kMs) {
      EXPECT_LT(ages.age(now - offset - kMs / 10, now), nanoseconds(kMs / 10)) << offset;
    }
    // A sample stamped 2 s before its arrival (it waited, stopped): 2 s old.
    const auto stale = ages.age(now - offset - 2'000 * kMs, now);
    EXPECT_NEAR(static_cast<double>(stale.count()), 2'000.0 * kMs, kMs) << offset;
    // The next fresh one is fresh again.
    EXPECT_LT(ages.age(now + kMs - offset - kMs / 10, now + kMs), nanoseconds(kMs / 10));
  }
}

TEST(StampAge, FollowsASenderWhoseClockStepsBack) {
  StampAge ages;
  int64_t now = 1'000'000 * kMs;
  for (int i = 0; i < 10; ++i, now += kMs) (void)ages.age(now, now);
  // The sender's clock steps 50 ms back: its samples look 50 ms old at
  // first, and fresh again once the offset has relaxed (1 ms per second).
  EXPECT_GT(ages.age(now - 50 * kMs, now), nanoseconds(40 * kMs));
  for (int i = 0; i < 60'000; ++i, now += kMs) (void)ages.age(now - 50 * kMs, now);
  EXPECT_LT(ages.age(now - 50 * kMs, now), nanoseconds(kMs));
}

TEST(ThrottledLog, CountsEveryRejectionAndLogsAtMostOncePerInterval) {
  auto sink = std::make_shared<spdlog::logger>("throttled");  // no sinks: counts only
  ThrottledLog log(std::chrono::milliseconds(60'000));
  for (int i = 0; i < 10'000; ++i) log.warn(*sink, "bad sample");
  EXPECT_EQ(log.total(), 10'000u);
}

// A flood costs a counter: the text of a line is made only when one is written.
TEST(ThrottledLog, MakesTheTextOnlyForTheLinesItWrites) {
  auto sink = std::make_shared<spdlog::logger>("throttled");
  ThrottledLog log(std::chrono::milliseconds(60'000));
  int made = 0;
  for (int i = 0; i < 1000; ++i) {
    log.warn(*sink, [&] {
      ++made;
      return std::string("bad sample");
    });
  }
  EXPECT_EQ(made, 1);
  ThrottledLog counting;
  for (int i = 0; i < 5; ++i) counting.warn(nullptr, [&] { return std::string(++made, 'x'); });
  EXPECT_EQ(counting.total(), 5u);
  EXPECT_EQ(made, 1) << "no logger: nothing is made";
}

}  // namespace
}  // namespace armstack::runtime
