#include "armstack/plot/ticks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace armstack::plot {

namespace {

constexpr int kMaxTicks = 1000;

// Digits after the point that show `step` (and so every multiple of it) exactly.
int decimals_for(double step) {
  for (int d = 0; d < 17; ++d) {
    const double scaled = step * std::pow(10.0, d);
    if (std::abs(scaled - std::round(scaled)) < 1e-6 * scaled) return d;
  }
  return 17;
}

}  // namespace

double nice_number(double x, bool round) {
  if (!(x > 0.0) || !std::isfinite(x)) return 1.0;
  const double exponent = std::floor(std::log10(x));
  const double power = std::pow(10.0, exponent);
  const double fraction = x / power;  // in [1, 10)
  double nice;
  if (round) {
    nice = fraction < 1.5    ? 1.0
           : fraction < 2.25 ? 2.0
           : fraction < 3.5  ? 2.5
           : fraction < 7.5  ? 5.0
                             : 10.0;
  } else {
    nice = fraction <= 1.0   ? 1.0
           : fraction <= 2.0 ? 2.0
           : fraction <= 2.5 ? 2.5
           : fraction <= 5.0 ? 5.0
                             : 10.0;
  }
  return nice * power;
}

Ticks nice_ticks(double lo, double hi, int target, bool loose) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (lo > hi) std::swap(lo, hi);
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo <= 1e-12 * magnitude || hi == lo) {
    const double pad = magnitude > 0.0 ? 0.1 * magnitude : 1.0;
    lo -= pad;
    hi += pad;
  }
  target = std::clamp(target, 2, 50);
  Ticks t;
  const double span = hi - lo;
  if (!std::isfinite(span)) {  // beyond double range: just the ends
    t.lo = lo;
    t.hi = hi;
    t.step = hi / 2 - lo / 2;
    t.decimals = 0;
    t.values = {lo, hi};
    return t;
  }
  const double eps = 1e-9;
  double first = 0.0, last = 0.0;
  if (loose) {
    // Among the nice steps near span / target, the one whose outer ticks waste
    // the least of the axis, with about `target` ticks (2.5 a little less nice).
    const double base = std::pow(10.0, std::floor(std::log10(span / target)));
    double best = -std::numeric_limits<double>::infinity();
    for (double scale : {0.1, 1.0, 10.0}) {
      for (double m : {1.0, 2.0, 2.5, 5.0}) {
        const double step = m * base * scale;
        const double f = std::floor(lo / step + eps), l = std::ceil(hi / step - eps);
        const double n = l - f + 1;
        if (n < 3 || n > 4.0 * target + 2) continue;
        const double density = std::max(n / target, target / n) - 1.0;  // 0 when n == target
        const double score = span / ((l - f) * step) - 0.5 * density - (m == 2.5 ? 0.05 : 0.0);
        if (score > best) {
          best = score;
          t.step = step;
          first = f;
          last = l;
        }
      }
    }
    if (!std::isfinite(best)) {
      t.step = nice_number(span / (target - 1), true);
      first = std::floor(lo / t.step + eps);
      last = std::ceil(hi / t.step - eps);
    }
  } else {
    t.step = nice_number(span / (target - 1), true);
    first = std::ceil(lo / t.step - eps);
    last = std::floor(hi / t.step + eps);
  }
  const double count = std::min(last - first, double(kMaxTicks));
  for (int k = 0; k <= int(count); ++k) {
    double v = (first + k) * t.step;
    if (std::abs(v) < 1e-9 * t.step) v = 0.0;
    t.values.push_back(v);
  }
  t.lo = loose ? first * t.step : lo;
  t.hi = loose ? last * t.step : hi;
  t.decimals = decimals_for(t.step);
  return t;
}

std::string format_tick(double value, const Ticks& ticks, bool unicode_minus) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : value > 0 ? "inf" : "-inf";
  double largest = 0.0;
  for (double v : ticks.values) largest = std::max(largest, std::abs(v));
  largest = std::max(largest, std::abs(value));
  char buffer[64];
  if (ticks.decimals > 6 || largest >= 1e7) {
    // Enough significant digits to tell neighbouring ticks apart.
    const double step = ticks.step > 0 ? ticks.step : std::max(largest, 1e-300);
    const int digits = int(std::floor(std::log10(std::max(largest, step)))) -
                       int(std::floor(std::log10(step))) +
                       (decimals_for(step / std::pow(10.0, std::floor(std::log10(step)))) > 0);
    if (std::abs(value) < 1e-9 * step) return "0";
    std::snprintf(buffer, sizeof buffer, "%.*e", std::clamp(digits, 0, 15), value);
  } else {
    if (std::abs(value) < 0.5 * std::pow(10.0, -ticks.decimals)) value = 0.0;
    std::snprintf(buffer, sizeof buffer, "%.*f", ticks.decimals, value);
  }
  std::string s = buffer;
  if (unicode_minus && !s.empty() && s[0] == '-') s.replace(0, 1, "\u2212");
  return s;
}

}  // namespace armstack::plot
