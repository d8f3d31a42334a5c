#pragma once
// Shared helpers for the kinematics tests: seeded random numbers and sample counts.

#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>

#include "armstack/kinematics/kinematics.hpp"

namespace armstack::kinematics::test {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;

// Property-test sample count: 1,000,000 by default. ARMSTACK_PROPERTY_SAMPLES may lower it
// (only for slow sanitizer builds) or raise it.
inline long property_samples(long default_count = 1'000'000) {
  if (const char* env = std::getenv("ARMSTACK_PROPERTY_SAMPLES")) {
    const long n = std::strtol(env, nullptr, 10);
    if (n > 0) return n;
  }
  return default_count;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  double angle() { return uniform(-kPi, kPi); }
  Eigen::Vector3d vec3(double lo, double hi) {
    return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
  }
  Eigen::Vector2d vec2(double lo, double hi) { return {uniform(lo, hi), uniform(lo, hi)}; }
  int sign() { return uniform(0.0, 1.0) < 0.5 ? -1 : +1; }

 private:
  std::mt19937_64 engine_;
};

inline Arm3RGeometry random_arm3r_geometry(Rng& rng) {
  Arm3RGeometry g;
  g.d1 = rng.uniform(0.0, 0.6);
  g.d2 = rng.uniform(0.1, 0.8);
  g.d3 = rng.uniform(0.1, 0.8);
  g.a1 = rng.uniform(0.0, 1.0) < 0.3 ? 0.0 : rng.uniform(-0.1, 0.15);
  return g;
}

inline FiveBarGeometry random_fivebar_geometry(Rng& rng) {
  return FiveBarGeometry{rng.uniform(0.0, 0.2), rng.uniform(0.1, 0.4), rng.uniform(0.1, 0.5),
                         rng.uniform(0.1, 0.5), rng.uniform(0.1, 0.4)};
}

inline std::string fmt(long v) {
  return std::to_string(v);
}
inline std::string fmt(int v) {
  return std::to_string(v);
}
inline std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

inline std::string str(const Eigen::VectorXd& v) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt(v[i]);
  return s + ")";
}

}  // namespace armstack::kinematics::test
