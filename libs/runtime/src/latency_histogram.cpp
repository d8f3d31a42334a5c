#include "armstack/runtime/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace armstack::runtime {

void LatencyHistogram::add(double us) {
  if (std::isnan(us)) return;
  us = std::max(us, 0.0);
  const double bin = us / kBinUs;
  ++bins_[bin < static_cast<double>(kBins) ? static_cast<size_t>(bin) : kBins];
  ++count_;
  max_us_ = std::max(max_us_, us);
}

double LatencyHistogram::percentile_us(double q) const {
  if (count_ == 0) return 0;
  // The epsilon keeps q * n from rounding up past a whole rank (0.07 * 100
  // is 7.000000000000001 in doubles).
  const double exact = std::clamp(q, 0.0, 1.0) * static_cast<double>(count_);
  const auto rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(exact - 1e-9)));
  uint64_t seen = 0;
  for (size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= rank) return std::min((static_cast<double>(i) + 0.5) * kBinUs, max_us_);
  }
  return max_us_;  // in the bin beyond 10 ms: its only known value is the maximum
}

}  // namespace armstack::runtime
