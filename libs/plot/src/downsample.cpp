#include "armstack/plot/downsample.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace armstack::plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Appends the reduced points of the finite run [begin, end).
void reduce_run(std::span<const double> x, std::span<const double> y, size_t begin, size_t end,
                double x_lo, double x_hi, size_t columns, std::vector<Point>& out) {
  const size_t n = end - begin;
  if (n <= 4 * columns) {
    for (size_t i = begin; i < end; ++i) out.push_back({x[i], y[i]});
    return;
  }
  const double scale = double(columns) / (x_hi - x_lo);
  auto column_of = [&](size_t i) {
    const double c = std::floor((x[i] - x_lo) * scale);
    return static_cast<long>(std::clamp(c, -1.0, double(columns)));
  };
  size_t i = begin;
  size_t picked[4];
  while (i < end) {
    const long column = column_of(i);
    size_t first = i, last = i, lowest = i, highest = i;
    for (; i < end && column_of(i) == column; ++i) {
      last = i;
      if (y[i] < y[lowest]) lowest = i;
      if (y[i] > y[highest]) highest = i;
    }
    picked[0] = first;
    picked[1] = lowest;
    picked[2] = highest;
    picked[3] = last;
    std::sort(picked, picked + 4);
    const size_t* unique_end = std::unique(picked, picked + 4);
    for (const size_t* p = picked; p != unique_end; ++p) out.push_back({x[*p], y[*p]});
  }
}

}  // namespace

std::vector<Point> downsample_minmax(std::span<const double> x, std::span<const double> y,
                                     double x_lo, double x_hi, std::size_t columns) {
  std::vector<Point> out;
  const size_t n = std::min(x.size(), y.size());
  if (n == 0) return out;
  if (x_hi < x_lo) std::swap(x_lo, x_hi);
  columns = std::max<size_t>(columns, 1);
  // The visible index range, with one neighbour outside on either side.
  size_t begin = static_cast<size_t>(std::lower_bound(x.begin(), x.begin() + n, x_lo) - x.begin());
  size_t end = static_cast<size_t>(std::upper_bound(x.begin(), x.begin() + n, x_hi) - x.begin());
  if (begin > 0) --begin;
  if (end < n) ++end;
  if (!(x_hi > x_lo)) {  // no width to reduce over
    for (size_t i = begin; i < end; ++i) out.push_back({x[i], y[i]});
    return out;
  }
  out.reserve(std::min(end - begin, 4 * columns + 16));
  size_t i = begin;
  while (i < end) {
    if (!std::isfinite(y[i]) || !std::isfinite(x[i])) {
      if (!out.empty() && !std::isnan(out.back().y)) out.push_back({x[i], kNaN});
      ++i;
      continue;
    }
    size_t run_end = i;
    while (run_end < end && std::isfinite(y[run_end]) && std::isfinite(x[run_end])) ++run_end;
    reduce_run(x, y, i, run_end, x_lo, x_hi, columns, out);
    i = run_end;
  }
  return out;
}

}  // namespace armstack::plot
