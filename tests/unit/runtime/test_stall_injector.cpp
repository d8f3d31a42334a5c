#include <gtest/gtest.h>
#include <stdlib.h>

#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/stall_injector.hpp"

namespace armstack::runtime {
namespace {

constexpr int64_t kMs = 1'000'000;

// Sets ARMSTACK_INJECT_STALLS for one scope.
class StallEnvironment {
 public:
  explicit StallEnvironment(const char* value) { ::setenv(kStallEnvironmentVariable, value, 1); }
  ~StallEnvironment() { ::unsetenv(kStallEnvironmentVariable); }
  StallEnvironment(const StallEnvironment&) = delete;
  StallEnvironment& operator=(const StallEnvironment&) = delete;
};

TEST(StallRules, ParseEveryForm) {
  const auto rules =
      parse_stall_rules("controller:5-20ms@3hz,motor_driver:10ms@2.5Hz/seed=7,*:1ms@1hz");
  ASSERT_EQ(rules.size(), 3u);
  EXPECT_EQ(rules[0].loop, "controller");
  EXPECT_DOUBLE_EQ(rules[0].min_ms, 5);
  EXPECT_DOUBLE_EQ(rules[0].max_ms, 20);
  EXPECT_DOUBLE_EQ(rules[0].rate_hz, 3);
  EXPECT_EQ(rules[0].seed, 1u);
  EXPECT_EQ(rules[1].loop, "motor_driver");
  EXPECT_DOUBLE_EQ(rules[1].min_ms, 10);
  EXPECT_DOUBLE_EQ(rules[1].max_ms, 10);
  EXPECT_DOUBLE_EQ(rules[1].rate_hz, 2.5);
  EXPECT_EQ(rules[1].seed, 7u);
  EXPECT_EQ(rules[2].loop, "*");
  EXPECT_TRUE(parse_stall_rules("").empty());
}

TEST(StallRules, BadRulesNameTheRuleAndTheProblem) {
  const auto message = [](const char* text) {
    try {
      (void)parse_stall_rules(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  for (const auto& [text, expected] : std::vector<std::pair<const char*, const char*>>{
           {"controller", "no loop name before ':'"},
           {":5ms@3hz", "no loop name"},
           {"controller:5ms", "no '@<rate>hz'"},
           {"controller:5@3hz", "must end in 'ms'"},
           {"controller:5ms@3", "must end in 'hz'"},
           {"controller:x-20ms@3hz", "minimum length 'x' is not a number"},
           {"controller:20-5ms@3hz", "0 < min <= max"},
           {"controller:0ms@3hz", "0 < min <= max"},
           {"controller:5ms@0hz", "rate must be in (0, 100]"},
           {"controller:5ms@3hz/sed=2", "only seed=<n>"},
           {"controller:5ms@3hz/seed=-1", "seed '-1' is not an unsigned integer"},
       }) {
    const std::string m = message(text);
    EXPECT_NE(m.find(expected), std::string::npos) << text << ": " << m;
    EXPECT_NE(m.find(std::string("rule '") + text + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("e.g. controller:5-20ms@3hz"), std::string::npos) << m;
  }
}

TEST(StallInjector, SameRuleSameStallsWithinTheRule) {
  const StallRule rule{"controller", 5, 20, 3, 42};
  StallInjector a(rule), b(rule);
  int64_t total = 0;
  int stalls = 0;
  // 100 s of 1 ms ticks; a stall freezes the clock forward by its length.
  for (int64_t now = 0; now < 100'000 * kMs; now += kMs) {
    const int64_t length = a.stall_due(now);
    ASSERT_EQ(length, b.stall_due(now));
    if (length > 0) {
      ASSERT_GE(length, 5 * kMs);
      ASSERT_LE(length, 20 * kMs);
      total += length;
      ++stalls;
      now += length;
    }
  }
  // A Poisson process of 3 per second: 300 expected, sd ~17.
  EXPECT_GT(stalls, 230);
  EXPECT_LT(stalls, 370);
  EXPECT_NEAR(static_cast<double>(total) / stalls / kMs, 12.5, 1.5);  // uniform mean
  StallInjector other({"controller", 5, 20, 3, 43});
  bool differs = false;
  StallInjector again(rule);
  for (int64_t now = 0; now < 10'000 * kMs && !differs; now += kMs) {
    differs = other.stall_due(now) != again.stall_due(now);
  }
  EXPECT_TRUE(differs) << "another seed gives other stalls";
}

TEST(StallInjector, FromTheEnvironmentByLoopName) {
  {
    const StallEnvironment env("motor_driver:10ms@2hz");
    EXPECT_FALSE(StallInjector::from_environment("controller"));
    const auto injector = StallInjector::from_environment("motor_driver");
    ASSERT_TRUE(injector);
    EXPECT_DOUBLE_EQ(injector->rule().min_ms, 10);
    EXPECT_NE(injector->describe().find("10-10 ms stalls at 2 per second"), std::string::npos);
  }
  {
    const StallEnvironment env(" controller:5ms@3hz , *:1ms@1hz ");
    EXPECT_DOUBLE_EQ(StallInjector::from_environment("controller")->rule().min_ms, 5);
    EXPECT_DOUBLE_EQ(StallInjector::from_environment("anything")->rule().min_ms, 1);
    EXPECT_FALSE(StallInjector::from_environment("")) << "an unnamed loop is never stalled";
  }
  {
    const StallEnvironment env("controller:5ms");
    EXPECT_THROW(FixedRateLoop(1000.0, "controller"), std::invalid_argument);
  }
  EXPECT_FALSE(StallInjector::from_environment("controller"));
}

TEST(FixedRateLoop, InjectedStallsMakeLateTicks) {
  const StallEnvironment env("stalled:8ms@50hz/seed=3");
  FixedRateLoop stalled(1000.0, "stalled");
  FixedRateLoop other(1000.0, "other");
  ASSERT_TRUE(stalled.stall_injector());
  EXPECT_FALSE(other.stall_injector());
  for (int i = 0; i < 300; ++i) stalled.wait_next();
  const LoopStatistics s = stalled.statistics();
  // 50 per second over at least 0.3 s (plus the stalls themselves): expected
  // ~ 12, and each one is a tick at least 8 ms late.
  EXPECT_GE(s.injected_stalls, 3u);
  EXPECT_NEAR(s.injected_stall_ms, 8.0 * static_cast<double>(s.injected_stalls), 0.01);
  EXPECT_GE(s.overruns, s.injected_stalls);
  EXPECT_GE(s.period_max_us, 8000.0);
  EXPECT_NE(format(s, 1000).find("injected stalls"), std::string::npos);
}

}  // namespace
}  // namespace armstack::runtime
