#pragma once
// Seeded random inputs shared by the trajectory property tests.
#include <cmath>
#include <random>

#include "armstack/trajectory/time_law.hpp"

namespace armstack::trajectory::testing {

inline constexpr std::uint64_t kSeed = 0x7a3c5d2e1f9b4a61ULL;

// Log-uniform in [lo, hi]: covers every regime of the profiles (short moves
// that never reach a limit, long cruising moves, jerk-dominated ones).
inline double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return std::exp(u(rng));
}

inline MotionLimits random_limits(std::mt19937_64& rng) {
  return {log_uniform(rng, 1e-2, 1e1), log_uniform(rng, 1e-2, 1e2), log_uniform(rng, 1e-1, 1e3)};
}

inline double random_distance(std::mt19937_64& rng) {
  return log_uniform(rng, 1e-4, 1e2);
}

// |x| <= limit within 1e-9 relative.
inline bool within(double x, double limit) {
  return std::abs(x) <= limit * (1.0 + 1e-9);
}

}  // namespace armstack::trajectory::testing
