#include <gtest/gtest.h>

#include <cmath>

#include "armstack/trajectory/sampled.hpp"
#include "armstack/trajectory/time_law.hpp"

namespace armstack::trajectory {
namespace {

// Samples q(t) = q0 + dq * s(t) of a quintic law at `n` points.
SampledTrajectory sample_quintic(double T, int n, double q0, double dq) {
  const QuinticTimeLaw law(T);
  std::vector<double> times;
  Eigen::MatrixXd p(n, 1), v(n, 1), a(n, 1);
  for (int i = 0; i < n; ++i) {
    const double t = T * i / (n - 1);
    const auto s = law.at(t);
    times.push_back(t);
    p(i, 0) = q0 + dq * s.s;
    v(i, 0) = dq * s.sd;
    a(i, 0) = dq * s.sdd;
  }
  return {times, p, v, a};
}

TEST(SampledTrajectory, ReproducesAQuinticExactlyFromTwoSamples) {
  // Hermite quintic interpolation of a quintic polynomial is the polynomial.
  const SampledTrajectory traj = sample_quintic(2.0, 2, 0.3, -1.1);
  const QuinticTimeLaw law(2.0);
  JointSample out;
  for (double t = 0; t <= 2.0; t += 0.01) {
    traj.evaluate(t, out);
    const auto s = law.at(t);
    EXPECT_NEAR(out.position[0], 0.3 - 1.1 * s.s, 1e-14);
    EXPECT_NEAR(out.velocity[0], -1.1 * s.sd, 1e-13);
    EXPECT_NEAR(out.acceleration[0], -1.1 * s.sdd, 1e-12);
  }
}

TEST(SampledTrajectory, ContinuousAcrossSamples) {
  // A non-polynomial signal: sin(t) sampled every 10 ms.
  const int n = 201;
  std::vector<double> times;
  Eigen::MatrixXd p(n, 1), v(n, 1), a(n, 1);
  for (int i = 0; i < n; ++i) {
    const double t = 0.01 * i;
    times.push_back(t);
    p(i, 0) = std::sin(t);
    v(i, 0) = std::cos(t);
    a(i, 0) = -std::sin(t);
  }
  const SampledTrajectory traj(times, p, v, a);
  JointSample out;
  for (double t = 0; t <= 2.0; t += 0.00037) {
    traj.evaluate(t, out);
    EXPECT_NEAR(out.position[0], std::sin(t), 1e-13);
    EXPECT_NEAR(out.velocity[0], std::cos(t), 1e-10);
    EXPECT_NEAR(out.acceleration[0], -std::sin(t), 1e-7);
  }
}

TEST(SampledTrajectory, HoldsAfterTheEndAndBeforeTheStart) {
  const SampledTrajectory traj = sample_quintic(1.0, 11, 0.0, 1.0);
  JointSample out;
  traj.evaluate(5.0, out);
  EXPECT_DOUBLE_EQ(out.position[0], 1.0);
  EXPECT_DOUBLE_EQ(out.velocity[0], 0.0);
  traj.evaluate(-1.0, out);
  EXPECT_DOUBLE_EQ(out.position[0], 0.0);
  // Going back in time after a forward evaluation still finds the interval.
  traj.evaluate(0.95, out);
  traj.evaluate(0.05, out);
  EXPECT_NEAR(out.position[0], QuinticTimeLaw(1.0).at(0.05).s, 1e-14);
}

TEST(SampledTrajectory, RejectsInconsistentInput) {
  Eigen::MatrixXd one = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_THROW(SampledTrajectory({0.0, 0.0}, one, one, one), std::invalid_argument);
  EXPECT_THROW(SampledTrajectory({0.1, 0.2}, one, one, one), std::invalid_argument);
  EXPECT_THROW(SampledTrajectory({0.0}, one, one, one), std::invalid_argument);
  Eigen::MatrixXd nan = one;
  nan(1, 0) = NAN;
  EXPECT_THROW(SampledTrajectory({0.0, 1.0}, nan, one, one), std::invalid_argument);
}

}  // namespace
}  // namespace armstack::trajectory
