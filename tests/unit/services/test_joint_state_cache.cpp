// JointStateCache: how old a state is, judged at a control step's instant,
// and brakes reported between two updates.
#include <gtest/gtest.h>

#include <thread>

#include "armstack/runtime/topics.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack::services {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class JointStateCacheTest : public ::testing::Test {
 protected:
  JointStateCacheTest()
      : participant_(dds::DomainOptions{domain_.id(), {}}),
        cache_(participant_, "arm3r", 3),
        writer_(participant_, runtime::topics::name("arm3r", runtime::topics::kJointState),
                dds::profile("state")) {
    EXPECT_TRUE(writer_.wait_for_readers(1, 5s));
  }

  void write(uint32_t joint, int64_t stamp_ns, bool braked = false) {
    armstack_JointState s{};
    s.joint = joint;
    s.position_rad = 0.1 * joint;
    s.braked = braked;
    writer_.write(s, stamp_ns);
  }

  // Updates until `n` samples were taken.
  void take(size_t n) {
    const auto deadline = Clock::now() + 5s;
    for (size_t got = 0; got < n && Clock::now() < deadline;) {
      got += cache_.update();
      std::this_thread::sleep_for(1ms);
    }
  }

  testing::TestDomain domain_;
  dds::Participant participant_;
  JointStateCache cache_;
  dds::Writer<armstack_JointState> writer_;
};

TEST_F(JointStateCacheTest, AgeIsJudgedAtTheStepsInstantNotAtTheCall) {
  write(0, dds_time() - 5'000'000);  // describes an instant 5 ms ago
  take(1);
  const auto now = Clock::now();
  const int64_t now_ns = dds_time();
  const auto age = cache_.state_age(0, now, now_ns, 200ms);
  EXPECT_GE(age, 5ms);
  EXPECT_LT(age, 100ms);
  std::this_thread::sleep_for(30ms);  // a stall inside the step
  EXPECT_EQ(cache_.state_age(0, now, now_ns, 200ms), age);
  // A stamp ahead of this clock is no younger than its taking; old ones stop
  // at the limit; a joint without a state is at the limit.
  write(1, now_ns + 1'000'000'000);
  take(1);
  const auto later = Clock::now() + 7ms;
  EXPECT_GE(cache_.state_age(1, later, dds_time(), 200ms), 7ms);
  EXPECT_EQ(cache_.state_age(0, now, now_ns + 10'000'000'000, 200ms), 200ms);
  EXPECT_EQ(cache_.state_age(2, now, now_ns, 200ms), 200ms);
}

TEST_F(JointStateCacheTest, ABrakeBetweenTwoUpdatesIsSeenOnce) {
  const int64_t t = dds_time();
  write(0, t, true);        // one tick braked (the driver's watchdog) ...
  write(0, t + 1'000'000);  // ... released at the next
  take(2);
  EXPECT_FALSE(cache_.take_braked_since(0, t + 1)) << "braked before `since`";
  write(0, t + 2'000'000, true);
  write(0, t + 3'000'000);
  take(2);
  EXPECT_TRUE(cache_.take_braked_since(0, t + 1));
  EXPECT_FALSE(cache_.take_braked_since(0, t + 1)) << "seen once";
  EXPECT_FALSE(cache_.take_braked_since(1, 0));
}

}  // namespace
}  // namespace armstack::services
