#include <gtest/gtest.h>

#include <cmath>

#include "armstack/plot/ticks.hpp"

namespace armstack::plot {
namespace {

// Every tick is an integer multiple of a step that is 1, 2, 2.5 or 5 times a power of ten.
void expect_nice(const Ticks& t) {
  ASSERT_GT(t.step, 0.0);
  const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step)));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
              std::abs(mantissa - 2.5) < 1e-9 || std::abs(mantissa - 5) < 1e-9)
      << "step " << t.step;
  for (size_t i = 0; i < t.values.size(); ++i) {
    const double k = t.values[i] / t.step;
    EXPECT_NEAR(k, std::round(k), 1e-6) << t.values[i];
    if (i > 0) {
      EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, 1e-9 * t.step);
    }
  }
}

TEST(NiceNumber, RoundsToOneTwoTwoAndAHalfFive) {
  EXPECT_DOUBLE_EQ(nice_number(0.13, true), 0.1);
  EXPECT_DOUBLE_EQ(nice_number(0.19, true), 0.2);
  EXPECT_DOUBLE_EQ(nice_number(27, true), 25);
  EXPECT_DOUBLE_EQ(nice_number(42, true), 50);
  EXPECT_DOUBLE_EQ(nice_number(8, true), 10);
  EXPECT_DOUBLE_EQ(nice_number(2.1, false), 2.5);
  EXPECT_DOUBLE_EQ(nice_number(5.1, false), 10);
  EXPECT_DOUBLE_EQ(nice_number(0.0, true), 1.0);  // not a positive number: a safe 1
}

TEST(NiceTicks, LooseCoversTheRangeWithRoundValues) {
  const Ticks t = nice_ticks(0.0, 2.0, 6);
  expect_nice(t);
  EXPECT_DOUBLE_EQ(t.lo, 0.0);
  EXPECT_DOUBLE_EQ(t.hi, 2.0);
  EXPECT_DOUBLE_EQ(t.step, 0.5);
  EXPECT_EQ(t.values.size(), 5u);
  EXPECT_EQ(format_tick(t.values[1], t), "0.5");
  EXPECT_EQ(format_tick(t.values[4], t), "2.0");
}

TEST(NiceTicks, NegativeRangesAndZeroWithoutMinusZero) {
  const Ticks t = nice_ticks(-0.37, 0.12, 5);
  expect_nice(t);
  EXPECT_LE(t.lo, -0.37);
  EXPECT_GE(t.hi, 0.12);
  EXPECT_GT(t.lo, -0.6);  // loose, but not wasteful
  EXPECT_LT(t.hi, 0.3);
  bool has_zero = false;
  for (double v : t.values) {
    if (v == 0.0) {
      has_zero = true;
      EXPECT_FALSE(std::signbit(v));
      EXPECT_EQ(format_tick(v, t), "0.0");
    }
  }
  EXPECT_TRUE(has_zero);
  EXPECT_EQ(format_tick(-0.4, t), "-0.4");
  EXPECT_GE(t.values.size(), 4u);
  EXPECT_LE(t.values.size(), 8u);
  EXPECT_EQ(format_tick(-0.4, t, true), "\u22120.4");
  EXPECT_EQ(format_tick(-1e-17, t), "0.0");  // rounding noise is not "-0.0"

  const Ticks all_negative = nice_ticks(-850.0, -120.0, 6);
  expect_nice(all_negative);
  EXPECT_LE(all_negative.lo, -850.0);
  EXPECT_GE(all_negative.hi, -120.0);
  EXPECT_LE(all_negative.hi, 0.0);
}

TEST(NiceTicks, TinyRangesGetEnoughDecimalsOrScientific) {
  const Ticks mrad = nice_ticks(0.0012, 0.0031, 5);
  expect_nice(mrad);
  EXPECT_NEAR(mrad.step, 0.0005, 1e-15);
  EXPECT_EQ(mrad.decimals, 4);
  EXPECT_EQ(format_tick(mrad.values[0], mrad), "0.0010");

  const Ticks quarter = nice_ticks(0.0, 0.75, 4);  // step 0.25 needs two decimals
  EXPECT_DOUBLE_EQ(quarter.step, 0.25);
  EXPECT_EQ(format_tick(0.75, quarter), "0.75");
  EXPECT_EQ(format_tick(0.5, quarter), "0.50");

  const Ticks nano = nice_ticks(-3e-9, 4e-9, 6);
  expect_nice(nano);
  EXPECT_GE(nano.values.size(), 4u);
  EXPECT_EQ(format_tick(2e-9, nano), "2e-09");
  EXPECT_EQ(format_tick(0.0, nano), "0");

  const Ticks offset = nice_ticks(1000.0001, 1000.0004, 4);  // small span far from zero
  expect_nice(offset);
  EXPECT_GE(offset.values.size(), 3u);
  EXPECT_NE(format_tick(offset.values[0], offset), format_tick(offset.values[1], offset));
}

TEST(NiceTicks, LooseWastesLittleOfTheAxis) {
  // A torque between -31.7 and 28.6 N m: -40..40 in steps of 20, not -50..50.
  const Ticks t = nice_ticks(-31.7, 28.6, 4);
  expect_nice(t);
  EXPECT_DOUBLE_EQ(t.lo, -40.0);
  EXPECT_DOUBLE_EQ(t.hi, 40.0);
  for (double lo : {-7.3, 0.0, 0.0012, 123.4}) {
    for (double span : {0.004, 1.0, 37.0, 5e4}) {
      for (int target : {3, 5, 8}) {
        const Ticks u = nice_ticks(lo, lo + span, target);
        expect_nice(u);
        EXPECT_LE(u.lo, lo + 1e-9 * span);  // an end on a tick may round by an ulp
        EXPECT_GE(u.hi, lo + span - 1e-9 * span);
        EXPECT_GE(span / (u.hi - u.lo), 0.45) << lo << " + " << span << ", " << target;
        EXPECT_GE(u.values.size(), 3u);
        EXPECT_LE(u.values.size(), size_t(2 * target + 2));
      }
    }
  }
}

TEST(NiceTicks, TightKeepsTheRangeAndOnlyInsideTicks) {
  const Ticks t = nice_ticks(0.013, 6.2, 8, false);
  expect_nice(t);
  EXPECT_DOUBLE_EQ(t.lo, 0.013);
  EXPECT_DOUBLE_EQ(t.hi, 6.2);
  EXPECT_DOUBLE_EQ(t.step, 1.0);
  ASSERT_FALSE(t.values.empty());
  EXPECT_DOUBLE_EQ(t.values.front(), 1.0);
  EXPECT_DOUBLE_EQ(t.values.back(), 6.0);
  EXPECT_EQ(format_tick(3.0, t), "3");
}

TEST(NiceTicks, DegenerateInputStillGivesTicks) {
  const Ticks flat = nice_ticks(0.5, 0.5);  // a constant signal
  EXPECT_LT(flat.lo, 0.5);
  EXPECT_GT(flat.hi, 0.5);
  EXPECT_GE(flat.values.size(), 2u);
  const Ticks zero = nice_ticks(0.0, 0.0);
  EXPECT_LE(zero.lo, -1.0);
  EXPECT_GE(zero.hi, 1.0);
  const Ticks reversed = nice_ticks(3.0, -2.0);
  EXPECT_LE(reversed.lo, -2.0);
  EXPECT_GE(reversed.hi, 3.0);
  const Ticks bad = nice_ticks(std::nan(""), 1.0);
  EXPECT_DOUBLE_EQ(bad.lo, 0.0);
  EXPECT_DOUBLE_EQ(bad.hi, 1.0);
  const Ticks huge = nice_ticks(-1e308, 1e308);
  EXPECT_GE(huge.values.size(), 2u);
  EXPECT_LT(nice_ticks(0.0, 1e6, 6).values.size(), 20u);
  const Ticks large = nice_ticks(0.0, 5e7, 6);
  EXPECT_EQ(format_tick(2e7, large), "2e+07");
}

}  // namespace
}  // namespace armstack::plot
