#pragma once
// Reducing a long series to what a chart can show without losing spikes.
#include <cstddef>
#include <span>
#include <vector>

namespace armstack::plot {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// The points of (x, y) to draw over [x_lo, x_hi] on `columns` pixel columns.
// x must be non-decreasing. Per column it keeps the first, the smallest, the
// largest and the last point, in their original order, so the drawn line has
// the same extent in every column as the full series (spikes survive) and
// joins its neighbours where the full series does. Series short enough to
// draw whole come back unchanged. Points outside the range are dropped except
// the nearest one on either side (the line runs on to the edge). A
// non-finite y ends a line: it comes back as one NaN point between the runs.
std::vector<Point> downsample_minmax(std::span<const double> x, std::span<const double> y,
                                     double x_lo, double x_hi, std::size_t columns);

}  // namespace armstack::plot
