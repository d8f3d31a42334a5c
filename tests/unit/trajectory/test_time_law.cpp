#include <gtest/gtest.h>

#include <cmath>

#include "armstack/trajectory/time_law.hpp"

namespace armstack::trajectory {
namespace {

TEST(QuinticTimeLaw, BoundaryConditions) {
  const QuinticTimeLaw law(2.0);
  const auto start = law.at(0.0);
  const auto end = law.at(2.0);
  EXPECT_EQ(start.s, 0.0);
  EXPECT_EQ(start.sd, 0.0);
  EXPECT_EQ(start.sdd, 0.0);
  EXPECT_EQ(end.s, 1.0);
  EXPECT_EQ(end.sd, 0.0);
  EXPECT_EQ(end.sdd, 0.0);
  EXPECT_DOUBLE_EQ(law.at(1.0).s, 0.5);  // symmetric about the midpoint
}

TEST(QuinticTimeLaw, DerivativesMatchFiniteDifferences) {
  const QuinticTimeLaw law(1.7);
  const double h = 1e-6;
  for (double t = 0.05; t < 1.65; t += 0.1) {
    const auto p = law.at(t);
    EXPECT_NEAR(p.sd, (law.at(t + h).s - law.at(t - h).s) / (2 * h), 1e-8) << t;
    EXPECT_NEAR(p.sdd, (law.at(t + h).sd - law.at(t - h).sd) / (2 * h), 1e-6) << t;
    EXPECT_NEAR(p.sddd, (law.at(t + h).sdd - law.at(t - h).sdd) / (2 * h), 1e-4) << t;
  }
}

TEST(QuinticTimeLaw, PeaksAreTheAnalyticOnes) {
  const QuinticTimeLaw law(3.0);
  double vmax = 0, amax = 0;
  for (int i = 0; i <= 300000; ++i) {
    const auto p = law.at(3.0 * i / 300000.0);
    vmax = std::max(vmax, std::abs(p.sd));
    amax = std::max(amax, std::abs(p.sdd));
  }
  EXPECT_NEAR(vmax, law.peak_velocity(), 1e-9);
  EXPECT_NEAR(amax, law.peak_acceleration(), 1e-6);
}

TEST(QuinticTimeLaw, RejectsBadDuration) {
  EXPECT_THROW(QuinticTimeLaw(0.0), std::invalid_argument);
  EXPECT_THROW(QuinticTimeLaw(-1.0), std::invalid_argument);
  EXPECT_THROW(QuinticTimeLaw(NAN), std::invalid_argument);
}

}  // namespace
}  // namespace armstack::trajectory
