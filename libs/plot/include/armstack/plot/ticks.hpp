#pragma once
// Axis ticks at "nice" values (1, 2, 2.5 or 5 times a power of ten) and
// their labels.
#include <string>
#include <vector>

namespace armstack::plot {

struct Ticks {
  double lo = 0.0;    // axis range the ticks were made for (loose: widened to
  double hi = 1.0;    // the outer ticks; tight: the range asked for)
  double step = 0.1;  // distance between ticks
  int decimals = 1;   // digits after the point that label every tick exactly
  std::vector<double> values;
};

// The nice number nearest to x (round) or the smallest one >= x (!round), for
// x > 0: 1, 2, 2.5, 5 or 10 times a power of ten.
double nice_number(double x, bool round);

// About `target` ticks over [lo, hi] (swapped when reversed). `loose` widens
// the range out to the enclosing ticks (for a value axis); otherwise the
// range stays as given and only ticks inside it are returned (for a time
// axis). An empty range (lo == hi) is widened around the value; non-finite
// input gives the ticks of [0, 1].
Ticks nice_ticks(double lo, double hi, int target = 6, bool loose = true);

// A tick label: fixed with `decimals` digits, or scientific (e.g. "2.5e-07")
// when the magnitudes make fixed notation unreadable. Never "-0". With
// `unicode_minus`, negative values start with U+2212 (typographic minus).
std::string format_tick(double value, const Ticks& ticks, bool unicode_minus = false);

}  // namespace armstack::plot
