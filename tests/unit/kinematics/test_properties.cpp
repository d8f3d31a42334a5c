// Seeded property tests (std::mt19937_64, fixed seeds): >= 1e6 random configurations
// per robot for the FK/IK round trips and the Jacobian rate relations, fewer for the
// finite-difference checks along smooth paths.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "kinematics_test_support.hpp"

namespace armstack::kinematics {
namespace {

using test::kPi;
using test::property_samples;
using test::Rng;

// Collects the first few failure descriptions; the test fails if any were recorded.
class Failures {
 public:
  void add(const std::string& what) {
    if (count_++ < 10) first_ += what + "\n";
  }
  long count() const { return count_; }
  const std::string& first() const { return first_; }

 private:
  long count_ = 0;
  std::string first_;
};

double scale_of(const Arm3RGeometry& g) {
  return g.d2 + g.d3 + std::abs(g.a1);
}

// ------------------------------------------------------------------ 3R arm ----------

TEST(Arm3RProperty, ForwardOfInverseIsIdentityOverAMillionConfigurations) {
  Rng rng(0x3A3A0001);
  const long n = property_samples();
  Failures f;
  long solutions = 0, well_conditioned = 0;
  Arm3RGeometry g = test::random_arm3r_geometry(rng);
  for (long i = 0; i < n; ++i) {
    if (i % 1000 == 0) g = test::random_arm3r_geometry(rng);
    const Eigen::Vector3d q(rng.angle(), rng.angle(), rng.angle());
    const Eigen::Vector3d p = arm3r_forward(g, q);
    Arm3RIkRequest req{p};
    req.seed_yaw = q[0];
    auto r = arm3r_solve_all(g, req);
    if (!r) {
      f.add("sample " + test::fmt(i) + ": " + r.error().message);
      continue;
    }
    bool found = false;
    const Arm3RBranch original = arm3r_branch_of(g, q);
    const double L = scale_of(g);
    const bool conditioned =
        std::abs(std::sin(q[2])) > 1e-6 && std::abs(arm3r_rho(g, q)) > 1e-6 * L;
    well_conditioned += conditioned;
    for (const Arm3RSolution& s : r->solutions) {
      ++solutions;
      const double err = (arm3r_forward(g, s.q) - p).norm();
      if (!(err < 1e-9) || !s.q.allFinite()) {
        f.add("sample " + test::fmt(i) + ": FK error " + test::fmt(err));
      }
      if (std::abs(s.q[0]) > kPi || std::abs(s.q[1]) > kPi || std::abs(s.q[2]) > kPi + 1e-12) {
        f.add("sample " + test::fmt(i) + ": angle out of range " + test::str(s.q));
      }
      if (conditioned && !r->base_yaw_free && !(arm3r_branch_of(g, s.q) == s.branch)) {
        f.add("sample " + test::fmt(i) + ": branch label mismatch");
      }
      if (s.branch == original) {
        found = true;
        if (conditioned) {
          const double dq = std::max({angle_distance(s.q[0], q[0]), angle_distance(s.q[1], q[1]),
                                      angle_distance(s.q[2], q[2])});
          if (!(dq < 1e-7)) {
            f.add("sample " + test::fmt(i) + ": original branch q differs by " + test::fmt(dq));
          }
        }
      }
    }
    if (!found) f.add("sample " + test::fmt(i) + ": original branch not returned");
  }
  EXPECT_EQ(f.count(), 0) << f.first();
  EXPECT_GE(solutions, n);  // at least one solution per target (typically 2-4)
  EXPECT_GT(well_conditioned, n * 99 / 100);
  RecordProperty("samples", test::fmt(n));
}

TEST(Arm3RProperty, RatesSatisfyTheJacobianOverAMillionConfigurations) {
  Rng rng(0x3A3A0002);
  const long n = property_samples();
  Failures f;
  long checked = 0;
  Arm3RGeometry g = test::random_arm3r_geometry(rng);
  for (long i = 0; i < n; ++i) {
    if (i % 1000 == 0) g = test::random_arm3r_geometry(rng);
    const Eigen::Vector3d q(rng.angle(), rng.angle(), rng.angle());
    const double L = scale_of(g);
    const double cond = 1.0 / std::min(std::abs(std::sin(q[2])), std::abs(arm3r_rho(g, q)) / L);
    if (cond > 1e3) continue;
    // The closed-form accelerations lose accuracy like cond^2 (their recovery through the
    // forward map like cond^3): measured ~4e-14 relative at cond ~ 1, ~6e-11 at cond ~ 1e3.
    const double acc_scale = 1.0 + (cond / 100.0) * (cond / 100.0);
    const Eigen::Vector3d qd = rng.vec3(-2.0, 2.0), qdd = rng.vec3(-5.0, 5.0);
    const Eigen::Vector3d p = arm3r_forward(g, q);
    const Eigen::Vector3d v = arm3r_forward_velocity(g, q, qd);
    const Eigen::Vector3d a = arm3r_forward_acceleration(g, q, qd, qdd);
    auto r = arm3r_solve_all(g, {p, v, a});
    if (!r) {
      f.add("sample " + test::fmt(i) + ": " + r.error().message);
      continue;
    }
    ++checked;
    bool found = false;
    for (const Arm3RSolution& s : r->solutions) {
      const Eigen::Matrix3d J = arm3r_jacobian(g, s.q);
      const double vtol = 1e-9 * (v.norm() + L * s.qd.norm());
      const double atol = 1e-9 * acc_scale * (a.norm() + L * s.qdd.norm() + L * s.qd.squaredNorm());
      const double verr = (J * s.qd - v).norm();
      const double aerr = (arm3r_forward_acceleration(g, s.q, s.qd, s.qdd) - a).norm();
      if (!(verr <= vtol) || !(aerr <= atol)) {
        f.add("sample " + test::fmt(i) + ": J qd - v = " + test::fmt(verr) + " (tol " +
              test::fmt(vtol) + "), accel residual " + test::fmt(aerr));
      }
      if (s.branch == arm3r_branch_of(g, q)) {
        found = true;
        const double e1 = (s.qd - qd).norm() / (1.0 + qd.norm());
        const double e2 = (s.qdd - qdd).norm() / (1.0 + qdd.norm());
        if (!(e1 < 1e-8) || !(e2 < 1e-9 * acc_scale * (cond / 10.0 + 1.0))) {
          f.add("sample " + test::fmt(i) + ": rates differ, qd " + test::fmt(e1) + ", qdd " +
                test::fmt(e2));
        }
      }
    }
    if (!found) f.add("sample " + test::fmt(i) + ": original branch missing");
  }
  EXPECT_EQ(f.count(), 0) << f.first();
  EXPECT_GT(checked, n * 99 / 100);
}

// A smooth Cartesian path p(t) = p0 + v0 t + a0 t^2 / 2 + c sin(w t) with its exact
// derivatives; the IK rates at t = 0 must match central differences of the IK positions.
TEST(Arm3RProperty, RatesMatchFiniteDifferencesAlongSmoothPaths) {
  Rng rng(0x3A3A0003);
  const long n = property_samples(1'000'000) / 20;  // 50k by default
  Failures f;
  long checked = 0;
  for (long i = 0; i < n; ++i) {
    const Arm3RGeometry g = test::random_arm3r_geometry(rng);
    const double L = scale_of(g);
    const Eigen::Vector3d q0(rng.angle(), rng.angle(), rng.angle());
    // Away from singularities (|sin theta| = 0.05 is still only ~0.3 mm from full reach,
    // where q(t) has huge higher derivatives and would leave the workspace within 1 ms).
    if (std::abs(std::sin(q0[2])) < 0.3 || std::abs(arm3r_rho(g, q0)) < 0.3 * L) continue;
    const Eigen::Vector3d p0 = arm3r_forward(g, q0);
    const Eigen::Vector3d v0 = rng.vec3(-0.2, 0.2) * L, a0 = rng.vec3(-0.5, 0.5) * L;
    const Eigen::Vector3d c = rng.vec3(-0.05, 0.05) * L;
    const double w = rng.uniform(0.5, 3.0);
    auto pos = [&](double t) -> Eigen::Vector3d {
      return p0 + v0 * t + 0.5 * a0 * t * t + c * std::sin(w * t);
    };
    const Eigen::Vector3d vel = v0 + c * w;  // at t = 0
    const Eigen::Vector3d acc = a0;          // sin term has zero 2nd derivative at 0
    const Arm3RBranch b = arm3r_branch_of(g, q0);
    auto s = arm3r_solve(g, {p0, vel, acc}, b);
    // Five-point stencils, O(h^4): f' ~ (-f2 + 8 f1 - 8 f-1 + f-2) / 12h,
    // f'' ~ (-f2 + 16 f1 - 30 f0 + 16 f-1 - f-2) / 12h^2 (differences of wrapped angles).
    const double h1 = 1e-4, h2 = 1e-3;
    Eigen::Vector3d qv[5], qa[5];
    bool ok = s.has_value();
    for (int k = -2; k <= 2 && ok; ++k) {
      auto sv = arm3r_solve(g, {pos(k * h1)}, b), sa = arm3r_solve(g, {pos(k * h2)}, b);
      ok = sv && sa;
      if (ok) {
        qv[k + 2] = sv->q;
        qa[k + 2] = sa->q;
      }
    }
    if (!ok) {
      f.add("sample " + test::fmt(i) + ": a solve failed near a well-conditioned pose");
      continue;
    }
    ++checked;
    Eigen::Vector3d fd_v, fd_a;
    for (int k = 0; k < 3; ++k) {
      auto dv = [&](int j) { return wrap_angle(qv[j + 2][k] - s->q[k]); };
      auto da = [&](int j) { return wrap_angle(qa[j + 2][k] - s->q[k]); };
      fd_v[k] = (-dv(2) + 8 * dv(1) - 8 * dv(-1) + dv(-2)) / (12 * h1);
      fd_a[k] = (-da(2) + 16 * da(1) + 16 * da(-1) - da(-2)) / (12 * h2 * h2);
    }
    const double ev = (fd_v - s->qd).norm() / (1.0 + s->qd.norm());
    const double ea = (fd_a - s->qdd).norm() / (1.0 + s->qdd.norm() + s->qd.squaredNorm());
    if (!(ev < 1e-7) || !(ea < 1e-5)) {
      f.add("sample " + test::fmt(i) + ": FD mismatch qd " + test::fmt(ev) + ", qdd " +
            test::fmt(ea));
    }
  }
  EXPECT_EQ(f.count(), 0) << f.first();
  EXPECT_GT(checked, n / 2);
}

TEST(Arm3RProperty, JacobianAndItsRateMatchFiniteDifferences) {
  Rng rng(0x3A3A0004);
  const long n = property_samples(1'000'000) / 20;
  Failures f;
  for (long i = 0; i < n; ++i) {
    const Arm3RGeometry g = test::random_arm3r_geometry(rng);
    const Eigen::Vector3d q(rng.angle(), rng.angle(), rng.angle()), qd = rng.vec3(-2.0, 2.0);
    const double h = 1e-6;
    Eigen::Matrix3d fd;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq[k] = h;
      fd.col(k) = (arm3r_forward(g, q + dq) - arm3r_forward(g, q - dq)) / (2 * h);
    }
    const Eigen::Matrix3d Jd_fd =
        (arm3r_jacobian(g, q + h * qd) - arm3r_jacobian(g, q - h * qd)) / (2 * h);
    const double ej = (fd - arm3r_jacobian(g, q)).norm(),
                 ejd = (Jd_fd - arm3r_jacobian_dot(g, q, qd)).norm();
    if (!(ej < 1e-8) || !(ejd < 1e-7)) {
      f.add("sample " + test::fmt(i) + ": J " + test::fmt(ej) + ", Jdot " + test::fmt(ejd));
    }
  }
  EXPECT_EQ(f.count(), 0) << f.first();
}

// ------------------------------------------------------------------ five-bar --------

struct FiveBarSample {
  FiveBarGeometry g;
  Eigen::Vector2d q;
  std::vector<FiveBarFkSolution> fk;
};

// Draws a configuration that assembles (both kappa); redraws the geometry when 100
// joint draws in a row fail (some random geometries barely assemble anywhere).
FiveBarSample draw_fivebar(Rng& rng, FiveBarGeometry& g) {
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0 && attempt % 100 == 0) g = test::random_fivebar_geometry(rng);
    const Eigen::Vector2d q(rng.angle(), rng.angle());
    auto fk = fivebar_forward_all(g, q);
    if (fk) return {g, q, std::move(*fk)};
  }
}

double fivebar_conditioning(const FiveBarGeometry& g, const Eigen::Vector2d& q,
                            const Eigen::Vector2d& E) {
  const auto j = fivebar_jacobians(g, q, E);
  return std::min({std::abs(j.A.determinant()) / (g.l2 * g.l3), std::abs(j.B(0, 0)) / (g.l1 * g.l2),
                   std::abs(j.B(1, 1)) / (g.l4 * g.l3)});
}

TEST(FiveBarProperty, InverseOfForwardIsConsistentOverAMillionConfigurations) {
  Rng rng(0x5B5B0001);
  const long n = property_samples();
  Failures f;
  long solutions = 0;
  FiveBarGeometry g = test::random_fivebar_geometry(rng);
  for (long i = 0; i < n; ++i) {
    if (i % 1000 == 0) g = test::random_fivebar_geometry(rng);
    const FiveBarSample smp = draw_fivebar(rng, g);
    for (const FiveBarFkSolution& fk : smp.fk) {
      const Eigen::Vector2d& E = fk.xy;
      auto all = fivebar_solve_all(g, {E});
      if (!all) {
        f.add("sample " + test::fmt(i) + ": " + all.error().message);
        continue;
      }
      const FiveBarMode original = fivebar_mode_of(g, smp.q, E);
      const bool conditioned = fivebar_conditioning(g, smp.q, E) > 1e-6;
      bool found = false;
      for (const FiveBarSolution& s : *all) {
        ++solutions;
        const Eigen::Matrix2d P = fivebar_elbows(g, s.q);
        const double e2 = std::abs((E - P.col(0)).norm() - g.l2),
                     e3 = std::abs((E - P.col(1)).norm() - g.l3);
        auto back = fivebar_forward(g, s.q, fivebar_assembly_mode(g, s.q, E));
        const double efk = back ? (back->xy - E).norm() : 1.0;
        if (!(e2 < 1e-9) || !(e3 < 1e-9) || !(efk < 1e-9)) {
          f.add("sample " + test::fmt(i) + ": loop error " + test::fmt(std::max(e2, e3)) +
                ", FK error " + test::fmt(efk));
        }
        if (s.mode == original) {
          found = true;
          const double dq =
              std::max(angle_distance(s.q[0], smp.q[0]), angle_distance(s.q[1], smp.q[1]));
          if (conditioned && !(dq < 1e-7)) {
            f.add("sample " + test::fmt(i) + ": original mode q differs by " + test::fmt(dq));
          }
        }
      }
      if (!found) f.add("sample " + test::fmt(i) + ": original mode missing");
    }
  }
  EXPECT_EQ(f.count(), 0) << f.first();
  EXPECT_GE(solutions, 2 * n);
}

TEST(FiveBarProperty, RatesSatisfyTheLoopJacobiansOverAMillionConfigurations) {
  Rng rng(0x5B5B0002);
  const long n = property_samples();
  Failures f;
  long checked = 0;
  FiveBarGeometry g = test::random_fivebar_geometry(rng);
  for (long i = 0; i < n; ++i) {
    if (i % 1000 == 0) g = test::random_fivebar_geometry(rng);
    const FiveBarSample smp = draw_fivebar(rng, g);
    const Eigen::Vector2d E = smp.fk[rng.uniform(0, 1) < 0.5 ? 0 : 1].xy;
    // Rates are compared up to cond = 100; the closed-chain accelerations lose accuracy
    // roughly like cond^3 (measured up to ~6e-8 relative at cond ~ 100).
    const double cond = 1.0 / fivebar_conditioning(g, smp.q, E);
    if (cond > 100.0) continue;
    const double acc_scale = 1.0 + 1e-3 * cond * cond * cond;
    const Eigen::Vector2d qd = rng.vec2(-2.0, 2.0), qdd = rng.vec2(-5.0, 5.0);
    auto Ed = fivebar_forward_velocity(g, smp.q, E, qd);
    auto Edd = fivebar_forward_acceleration(g, smp.q, E, qd, qdd);
    if (!Ed || !Edd) {
      f.add("sample " + test::fmt(i) + ": forward rates failed");
      continue;
    }
    auto s = fivebar_solve(g, {E, *Ed, *Edd}, fivebar_mode_of(g, smp.q, E));
    if (!s) {
      f.add("sample " + test::fmt(i) + ": " + s.error().message);
      continue;
    }
    ++checked;
    const auto j = fivebar_jacobians(g, s->q, E);
    const double res = (j.A * *Ed - j.B * s->qd).norm();
    const double tol = 1e-9 * (j.A.norm() * Ed->norm() + j.B.norm() * s->qd.norm());
    const double e1 = (s->qd - qd).norm() / (1.0 + qd.norm());
    const double e2 = (s->qdd - qdd).norm() / (1.0 + qdd.norm() + qd.squaredNorm());
    if (!(res <= tol) || !(e1 < 1e-8) || !(e2 < 1e-9 * acc_scale)) {
      f.add("sample " + test::fmt(i) + ": residual " + test::fmt(res) + ", qd " + test::fmt(e1) +
            ", qdd " + test::fmt(e2));
    }
  }
  EXPECT_EQ(f.count(), 0) << f.first();
  EXPECT_GT(checked, n / 2);
}

TEST(FiveBarProperty, RatesMatchFiniteDifferencesAlongSmoothPaths) {
  Rng rng(0x5B5B0003);
  const long n = property_samples(1'000'000) / 20;
  Failures f;
  long checked = 0;
  for (long i = 0; i < n; ++i) {
    FiveBarGeometry g = test::random_fivebar_geometry(rng);
    const FiveBarSample smp = draw_fivebar(rng, g);
    const Eigen::Vector2d p0 = smp.fk[0].xy;
    if (fivebar_conditioning(g, smp.q, p0) < 0.3) continue;
    const double L = g.l1 + g.l2;
    const Eigen::Vector2d v0 = rng.vec2(-0.2, 0.2) * L, a0 = rng.vec2(-0.5, 0.5) * L;
    const Eigen::Vector2d c = rng.vec2(-0.05, 0.05) * L;
    const double w = rng.uniform(0.5, 3.0);
    auto pos = [&](double t) -> Eigen::Vector2d {
      return p0 + v0 * t + 0.5 * a0 * t * t + c * std::sin(w * t);
    };
    const FiveBarMode m = fivebar_mode_of(g, smp.q, p0);
    auto s = fivebar_solve(g, {p0, Eigen::Vector2d(v0 + c * w), a0}, m);
    // Five-point stencils, O(h^4): f' ~ (-f2 + 8 f1 - 8 f-1 + f-2) / 12h,
    // f'' ~ (-f2 + 16 f1 - 30 f0 + 16 f-1 - f-2) / 12h^2 (differences of wrapped angles).
    const double h1 = 1e-4, h2 = 1e-3;
    Eigen::Vector2d qv[5], qa[5];
    bool ok = s.has_value();
    for (int k = -2; k <= 2 && ok; ++k) {
      auto sv = fivebar_solve(g, {pos(k * h1)}, m), sa = fivebar_solve(g, {pos(k * h2)}, m);
      ok = sv && sa;
      if (ok) {
        qv[k + 2] = sv->q;
        qa[k + 2] = sa->q;
      }
    }
    if (!ok) {
      f.add("sample " + test::fmt(i) + ": a solve failed near a well-conditioned pose");
      continue;
    }
    ++checked;
    Eigen::Vector2d fd_v, fd_a;
    for (int k = 0; k < 2; ++k) {
      auto dv = [&](int j) { return wrap_angle(qv[j + 2][k] - s->q[k]); };
      auto da = [&](int j) { return wrap_angle(qa[j + 2][k] - s->q[k]); };
      fd_v[k] = (-dv(2) + 8 * dv(1) - 8 * dv(-1) + dv(-2)) / (12 * h1);
      fd_a[k] = (-da(2) + 16 * da(1) + 16 * da(-1) - da(-2)) / (12 * h2 * h2);
    }
    const double ev = (fd_v - s->qd).norm() / (1.0 + s->qd.norm());
    const double ea = (fd_a - s->qdd).norm() / (1.0 + s->qdd.norm() + s->qd.squaredNorm());
    if (!(ev < 1e-7) || !(ea < 1e-5)) {
      f.add("sample " + test::fmt(i) + ": FD mismatch qd " + test::fmt(ev) + ", qdd " +
            test::fmt(ea));
    }
  }
  EXPECT_EQ(f.count(), 0) << f.first();
  EXPECT_GT(checked, n / 10);
}

}  // namespace
}  // namespace armstack::kinematics
