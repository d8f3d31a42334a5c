#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "armstack/plot/downsample.hpp"

namespace armstack::plot {
namespace {

TEST(Downsample, ShortSeriesComeBackWhole) {
  const std::vector<double> x = {0, 1, 2, 3}, y = {1, -1, 2, 0};
  const auto p = downsample_minmax(x, y, 0, 3, 100);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_DOUBLE_EQ(p[1].y, -1);
}

TEST(Downsample, LongSeriesKeepEverySpikeAndTheirOrder) {
  const size_t n = 200000;
  std::vector<double> x(n), y(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = double(i) * 1e-3;
    y[i] = std::sin(x[i]);
  }
  y[12345] = 7.5;  // one-sample spikes, up and down
  y[150001] = -9.0;
  const size_t columns = 800;
  const auto p = downsample_minmax(x, y, x.front(), x.back(), columns);
  EXPECT_LE(p.size(), 4 * columns + 8);
  EXPECT_GE(p.size(), 2 * columns);
  const auto [lo, hi] = std::minmax_element(
      p.begin(), p.end(), [](const Point& a, const Point& b) { return a.y < b.y; });
  EXPECT_DOUBLE_EQ(hi->y, 7.5);
  EXPECT_DOUBLE_EQ(hi->x, x[12345]);
  EXPECT_DOUBLE_EQ(lo->y, -9.0);
  EXPECT_TRUE(
      std::is_sorted(p.begin(), p.end(), [](const Point& a, const Point& b) { return a.x < b.x; }));
  EXPECT_DOUBLE_EQ(p.front().x, x.front());  // the ends are kept
  EXPECT_DOUBLE_EQ(p.back().x, x.back());

  // Per column the reduced series spans the same y interval as the full one.
  const double width = (x.back() - x.front()) / double(columns);
  for (size_t c : {size_t(0), size_t(17), size_t(400), size_t(799)}) {
    double full_lo = 1e9, full_hi = -1e9, red_lo = 1e9, red_hi = -1e9;
    for (size_t i = 0; i < n; ++i) {
      if (std::min(size_t(std::floor(x[i] / width)), columns - 1) != c) continue;
      full_lo = std::min(full_lo, y[i]);
      full_hi = std::max(full_hi, y[i]);
    }
    for (const auto& q : p) {
      if (std::min(size_t(std::floor(q.x / width)), columns - 1) != c) continue;
      red_lo = std::min(red_lo, q.y);
      red_hi = std::max(red_hi, q.y);
    }
    EXPECT_DOUBLE_EQ(full_lo, red_lo) << "column " << c;
    EXPECT_DOUBLE_EQ(full_hi, red_hi) << "column " << c;
  }
}

TEST(Downsample, WindowKeepsOneNeighbourOnEachSide) {
  std::vector<double> x(10000), y(10000);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = double(i);
    y[i] = double(i % 7);
  }
  const auto p = downsample_minmax(x, y, 2000.5, 3000.5, 100);
  ASSERT_FALSE(p.empty());
  EXPECT_DOUBLE_EQ(p.front().x, 2000.0);
  EXPECT_DOUBLE_EQ(p.back().x, 3001.0);
}

TEST(Downsample, NonFiniteValuesBreakTheLine) {
  std::vector<double> x(50000), y(50000);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = double(i);
    y[i] = (i >= 20000 && i < 20010) ? std::nan("") : 1.0;
  }
  const auto p = downsample_minmax(x, y, 0, 49999, 200);
  const auto gaps =
      std::count_if(p.begin(), p.end(), [](const Point& q) { return std::isnan(q.y); });
  EXPECT_EQ(gaps, 1);
  EXPECT_TRUE(downsample_minmax(std::vector<double>{}, std::vector<double>{}, 0, 1, 10).empty());
}

}  // namespace
}  // namespace armstack::plot
