#include <gtest/gtest.h>

#include <cmath>

#include "armstack/runtime/latency_histogram.hpp"

using armstack::runtime::LatencyHistogram;

TEST(LatencyHistogram, EmptyIsZero) {
  const LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile_us(0.99), 0.0);
  EXPECT_EQ(h.max_us(), 0.0);
}

TEST(LatencyHistogram, NearestRankToHalfAMicrosecond) {
  LatencyHistogram h;
  for (int i = 1; i <= 100; ++i) h.add(i);  // 1 .. 100 us
  EXPECT_EQ(h.count(), 100u);
  // Rank 50 is 50 us, in the bin [50, 50.5): reported as its centre.
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 50.25);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 99.25);
  // The top bin is clipped to the exact maximum.
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 100.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 100.0);
}

TEST(LatencyHistogram, BeyondTenMillisecondsKeepsTheExactMaximum) {
  LatencyHistogram h;
  for (int i = 0; i < 98; ++i) h.add(10);
  h.add(-5);      // counts as 0
  h.add(25'000);  // one stall beyond the bins
  EXPECT_DOUBLE_EQ(h.percentile_us(0.01), 0.25);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 10.25);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 25'000.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 25'000.0);
}

TEST(LatencyHistogram, RankIsNotPushedUpByRounding) {
  LatencyHistogram h;
  for (int i = 1; i <= 100; ++i) h.add(i);
  // 0.07 * 100 is 7.000000000000001 in doubles: still rank 7, not 8.
  EXPECT_DOUBLE_EQ(h.percentile_us(0.07), 7.25);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.0), 1.25);  // rank 1 at least
  h.add(std::nan(""));
  EXPECT_EQ(h.count(), 100u);
}
