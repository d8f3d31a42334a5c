// The success path of the IK solvers allocates nothing: this binary counts
// every operator new of the thread while a solver runs, over seeded random
// targets (reachable ones, and ones where some branches fail, which is where
// error texts used to be built), and checks the answers still come back.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <random>

#include "armstack/kinematics/kinematics.hpp"

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace armstack::kinematics {
namespace {

// Allocations made by fn().
template <class Fn>
long allocations_of(Fn&& fn) {
  g_allocations = 0;
  g_counting = true;
  fn();
  g_counting = false;
  return g_allocations;
}

constexpr Arm3RGeometry kArm{0.40, 0.35, 0.30, 0.05};
constexpr FiveBarGeometry kFiveBar{0.10, 0.20, 0.30, 0.30, 0.20};

TEST(SolverAllocations, Arm3RSolveAllAndNearestWithRatesAllocateNothingOnSuccess) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-3.1, 3.1), rate(-1, 1);
  const JointLimits3 limits{Eigen::Vector3d(-3, -3, -3), Eigen::Vector3d(3, 3, 3)};
  int solved = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng));
    if (std::abs(std::sin(q[2])) < 1e-3 || std::abs(arm3r_rho(kArm, q)) < 1e-3) continue;
    const Eigen::Vector3d qd(rate(rng), rate(rng), rate(rng));
    const Arm3RIkRequest positions{arm3r_forward(kArm, q)};
    const Arm3RIkRequest rates{arm3r_forward(kArm, q), arm3r_forward_velocity(kArm, q, qd),
                               arm3r_forward_acceleration(kArm, q, qd, qd)};
    bool ok = true;
    const long n = allocations_of([&] {
      ok = arm3r_solve_all(kArm, positions).has_value() &&
           arm3r_solve_all(kArm, positions, &limits).has_value() &&
           arm3r_solve_nearest(kArm, rates, q).has_value() &&
           arm3r_solve_nearest(kArm, rates, q, &limits).has_value() &&
           arm3r_solve(kArm, rates, arm3r_branch_of(kArm, q)).has_value();
    });
    if (!ok) continue;  // outside these limits: its error text may allocate
    ASSERT_EQ(n, 0) << "target " << positions.position.transpose();
    ++solved;
  }
  EXPECT_GT(solved, 10000);
}

TEST(SolverAllocations, FiveBarSolveAllAllocatesNothingOnSuccess) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  int solved = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    auto fk = fivebar_forward(kFiveBar, q, 1);
    if (!fk || fivebar_singularity(kFiveBar, q, fk->xy, 1e-3) != Singularity::none) continue;
    const FiveBarIkRequest req{fk->xy, Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(0.3, 0.1)};
    bool ok = true;
    const long n = allocations_of([&] { ok = fivebar_solve_all(kFiveBar, req).has_value(); });
    if (!ok) continue;
    ASSERT_EQ(n, 0) << "target " << req.position.transpose();
    ++solved;
  }
  EXPECT_GT(solved, 5000);
}

// The counter counts: a failing solve builds its message.
TEST(SolverAllocations, AFailureStillSaysWhy) {
  Expected<Arm3RIkResult> r = Error{ErrorCode::invalid_input, {}};
  const long n = allocations_of([&] { r = arm3r_solve_all(kArm, {Eigen::Vector3d(5, 0, 0)}); });
  ASSERT_FALSE(r.has_value());
  EXPECT_GT(n, 0);
  EXPECT_NE(r.error().message.find("beyond the reach"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace armstack::kinematics
