// bench_ik: closed-form inverse kinematics versus KDL's numerical solvers.
//
// Targets: N (default 100,000) reachable 3R targets from random joint configurations via
// FK (fixed seed), skipping configurations within 1e-3 of a singularity (|sin theta| and
// |rho| / reach). The same targets go to every 3R solver. The five-bar gets its own N
// targets the same way (|det A|, |det B| normalised >= 1e-3).
//
// KDL: a chain whose joint angles are exactly our q (checked against arm3r_forward at
// start-up), solved from a fixed neutral pose q0 = (0, pi/4, -pi/2) (the zero pose is the
// stretched singularity), 500 iterations, eps 1e-12:
//   kdl_nr_jl  ChainIkSolverPos_NR_JL + ChainFkSolverPos_recursive + ChainIkSolverVel_pinv,
//              limits +-2 pi; it solves for a full frame, so it is given the frame of the
//              generating configuration (a 6-D pose a 3-DOF arm can reach exactly);
//   kdl_lma    ChainIkSolverPos_LMA with position-only weights L = (1, 1, 1, 0, 0, 0).
// Success: KDL position error < 1e-9 m; closed form: at least one solution and every
// returned solution within 1e-12 m. Time: median over repetitions of the whole batch,
// divided by N.
//
// The floor: a formula-only solver of the same equations (floor_all, floor_nearest
// below): the same positions and rates with no branch labels, no limits, no error
// values and no heap, compiled with the same flags. Each closed-form solver is timed
// interleaved with its floor (floor, solver, floor, ...; medians of each), and
// ratio_to_floor = solver / floor is the goal's measure (<= 1.5).
//
// Usage: bench_ik [--json] [--targets N]

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "armstack/kinematics/kinematics.hpp"

namespace ak = armstack::kinematics;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::uint64_t kSeed = 20240501;
constexpr int kKdlMaxIter = 500;
constexpr double kKdlEps = 1e-12;
const Eigen::Vector3d kNeutral(0.0, kPi / 4, -kPi / 2);

const ak::Arm3RGeometry kArm{0.40, 0.35, 0.30, 0.05};
const ak::FiveBarGeometry kFiveBar{0.10, 0.20, 0.30, 0.30, 0.20};

struct Result {
  std::string name;
  double ns_per_solve = 0;
  double floor_ns_per_solve = -1;  // the formula-only peer, same run; < 0: none
  double success_rate = 0;
  double max_error_m = 0;
  double not_converged_rate = -1;  // KDL: fraction of CartToJnt calls returning != E_NOERROR
};

// Median wall time of `reps` runs of `batch`, in ns per solve.
double time_batch(int reps, std::size_t n, const std::function<void()>& batch) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    batch();
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

KDL::Chain make_chain(const ak::Arm3RGeometry& g) {
  // q0: yaw about +z; then the shoulder at (a1, 0, d1) in the rotated frame.
  // q1, q2: elevation about -y (positive lifts the link from +x towards +z); q2 is relative.
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame(KDL::Vector(g.a1, 0, g.d1))));
  c.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::RotY, -1.0), KDL::Frame(KDL::Vector(g.d2, 0, 0))));
  c.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::RotY, -1.0), KDL::Frame(KDL::Vector(g.d3, 0, 0))));
  return c;
}

// ---- the floor: the closed-form equations alone (EQUATIONS.md section 1) ----

double wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// Positions of the four branches (front/back x sigma); returns how many exist.
// `sides` (when given) gets each one's base side sign and sigma.
int floor_all(const ak::Arm3RGeometry& g, const Eigen::Vector3d& p, Eigen::Vector3d (&q)[4],
              std::pair<double, double>* sides = nullptr) {
  const double r = std::hypot(p.x(), p.y());
  const double yaw = std::atan2(p.y(), p.x());
  const double yM = p.z() - g.d1;
  const double reach = g.d2 + g.d3, inner = std::abs(g.d2 - g.d3);
  int n = 0;
  for (const double sb : {1.0, -1.0}) {
    const double xM = sb * r - g.a1;
    const double d = std::hypot(xM, yM);
    if (d > reach || d < inner) continue;
    const double phi = std::atan2(yM, xM);
    const double cO2 =
        std::clamp((d * d + (g.d2 - g.d3) * (g.d2 + g.d3)) / (2.0 * g.d2 * d), -1.0, 1.0);
    const double O2 = std::acos(cO2);
    const double y = wrap(yaw + (sb > 0 ? 0.0 : kPi));
    for (const double sigma : {1.0, -1.0}) {
      const double phi20 = phi + sigma * O2;
      const double phi30 = std::atan2(yM - g.d2 * std::sin(phi20), xM - g.d2 * std::cos(phi20));
      if (sides != nullptr) sides[n] = {sb, sigma};
      q[n++] = Eigen::Vector3d(y, wrap(phi20), wrap(phi30 - phi20));
    }
  }
  return n;
}

// The branch nearest `current` with its rates (eqs 39-48), off the base axis.
bool floor_nearest(const ak::Arm3RGeometry& g, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                   const Eigen::Vector3d& a, const Eigen::Vector3d& current, Eigen::Vector3d& q,
                   Eigen::Vector3d& qd, Eigen::Vector3d& qdd) {
  Eigen::Vector3d all[4];
  std::pair<double, double> sides[4];
  const int n = floor_all(g, p, all, sides);
  double best = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d c = all[i];
    for (int j = 0; j < 3; ++j) c[j] = current[j] + wrap(c[j] - current[j]);
    const double dist = (c - current).norm();
    if (dist < best) {
      best = dist;
      k = i;
      q = c;
    }
  }
  if (k < 0) return false;
  const auto [sb, sigma] = sides[k];
  const double r = std::hypot(p.x(), p.y());
  const double xM = sb * r - g.a1, yM = p.z() - g.d1;
  const double d = std::hypot(xM, yM);
  const double cO2 =
      std::clamp((d * d + (g.d2 - g.d3) * (g.d2 + g.d3)) / (2.0 * g.d2 * d), -1.0, 1.0);
  const double O2 = std::acos(cO2);
  const double phi = std::atan2(yM, xM);
  const double phi20 = phi + sigma * O2;
  const double phi30 = std::atan2(yM - g.d2 * std::sin(phi20), xM - g.d2 * std::cos(phi20));
  const double M = std::abs(wrap(phi - phi30));
  const double cM = std::cos(M), sO2 = std::sin(O2), sM = std::sin(M);
  const double rdot = (p.x() * v.x() + p.y() * v.y()) / r;
  const double yaw_dot = (p.x() * v.y() - p.y() * v.x()) / (r * r);
  const double xM_dot = sb * rdot, yM_dot = v.z();
  const double cphi = xM / d, sphi = yM / d;
  const double phi_dot = (yM_dot * cphi - xM_dot * sphi) / d;
  const double d_dot = (xM * xM_dot + yM * yM_dot) / d;
  const double O2_dot = d_dot * (g.d2 * cO2 - d) / (g.d2 * d * sO2);
  const double M_dot = d_dot * (g.d3 * cM - d) / (g.d3 * d * sM);
  const double w20 = phi_dot + sigma * O2_dot, w30 = phi_dot - sigma * M_dot;
  qd = Eigen::Vector3d(yaw_dot, w20, w30 - w20);
  const double rddot =
      (v.x() * v.x() + v.y() * v.y() + p.x() * a.x() + p.y() * a.y() - rdot * rdot) / r;
  const double yaw_ddot = (p.x() * a.y() - p.y() * a.x() - 2.0 * r * rdot * yaw_dot) / (r * r);
  const double xM_ddot = sb * rddot, yM_ddot = a.z();
  const double phi_ddot = (yM_ddot * cphi - xM_ddot * sphi - 2.0 * d_dot * phi_dot) / d;
  const double d_ddot =
      (xM_dot * xM_dot + yM_dot * yM_dot + xM * xM_ddot + yM * yM_ddot - d_dot * d_dot) / d;
  const double O2_ddot = (d_ddot * (g.d2 * cO2 - d) - d_dot * d_dot -
                          2.0 * g.d2 * d_dot * O2_dot * sO2 - d * g.d2 * O2_dot * O2_dot * cO2) /
                         (g.d2 * d * sO2);
  const double M_ddot = (d_ddot * (g.d3 * cM - d) - d_dot * d_dot -
                         2.0 * g.d3 * d_dot * M_dot * sM - d * g.d3 * M_dot * M_dot * cM) /
                        (g.d3 * d * sM);
  const double e20 = phi_ddot + sigma * O2_ddot, e30 = phi_ddot - sigma * M_ddot;
  qdd = Eigen::Vector3d(yaw_ddot, e20, e30 - e20);
  return true;
}

// Medians of `solver` and `floor` timed alternately, `reps` times each.
std::pair<double, double> time_against_floor(int reps, std::size_t n,
                                             const std::function<void()>& solver,
                                             const std::function<void()>& floor) {
  std::vector<double> ts, tf;
  for (int r = 0; r < reps; ++r) {
    tf.push_back(time_batch(1, n, floor));
    ts.push_back(time_batch(1, n, solver));
  }
  std::sort(ts.begin(), ts.end());
  std::sort(tf.begin(), tf.end());
  return {ts[ts.size() / 2], tf[tf.size() / 2]};
}

KDL::JntArray to_kdl(const Eigen::Vector3d& q) {
  KDL::JntArray j(3);
  for (unsigned i = 0; i < 3; ++i) j(i) = q[i];
  return j;
}

Eigen::Vector3d from_kdl(const KDL::JntArray& j) {
  return {j(0), j(1), j(2)};
}

void print_json(const std::vector<Result>& results, double speedup_lma, double speedup_nr,
                std::size_t n) {
  // Required keys first; "config" documents how the numbers were obtained.
  std::printf("{\"solvers\":{");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Result& r = results[i];
    std::printf("%s\"%s\":{\"ns_per_solve\":%.6g,\"success_rate\":%.6g,\"max_error_m\":%.6g",
                i ? "," : "", r.name.c_str(), r.ns_per_solve, r.success_rate, r.max_error_m);
    if (r.floor_ns_per_solve > 0) {
      const double ratio = r.ns_per_solve / r.floor_ns_per_solve;
      std::printf(",\"floor_ns_per_solve\":%.6g,\"ratio_to_floor\":%.4g,\"goal_met\":%s",
                  r.floor_ns_per_solve, ratio, ratio <= 1.5 ? "true" : "false");
    }
    std::printf("}");
  }
  std::printf("},\"speedup_vs_kdl_lma\":%.6g,\"speedup_vs_kdl_nr_jl\":%.6g", speedup_lma,
              speedup_nr);
  std::printf(
      ",\"config\":{\"targets\":%zu,\"seed\":%llu,\"kdl_seed\":\"neutral pose (0, pi/4, "
      "-pi/2)\",\"kdl_max_iterations\":%d,\"kdl_eps\":%.3g,\"kdl_success_threshold_m\":1e-9,"
      "\"closed_form_success_threshold_m\":1e-12,\"kdl_nr_jl_target\":\"full frame of the "
      "generating configuration\",\"kdl_lma_target\":\"position only, L = (1,1,1,0,0,0)\","
      "\"kdl_nr_jl_not_converged_rate\":%.6g,\"kdl_lma_not_converged_rate\":%.6g}}\n",
      n, static_cast<unsigned long long>(kSeed), kKdlMaxIter, kKdlEps,
      results[4].not_converged_rate, results[5].not_converged_rate);
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  std::size_t n = 100000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--targets") == 0 && i + 1 < argc) {
      const long v = std::strtol(argv[++i], nullptr, 10);
      if (v <= 0) {
        std::fprintf(stderr, "bench_ik: --targets needs a positive count\n");
        return 2;
      }
      n = static_cast<std::size_t>(v);
    } else {
      std::fprintf(stderr, "usage: %s [--json] [--targets N]\n", argv[0]);
      return 2;
    }
  }

  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const double reach = kArm.d2 + kArm.d3;

  // ---- 3R targets ----
  std::vector<Eigen::Vector3d> q_true, targets;
  std::vector<ak::Arm3RBranch> branch;
  q_true.reserve(n);
  while (q_true.size() < n) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng));
    if (std::abs(std::sin(q[2])) < 1e-3 || std::abs(ak::arm3r_rho(kArm, q)) < 1e-3 * reach)
      continue;
    q_true.push_back(q);
    targets.push_back(ak::arm3r_forward(kArm, q));
    branch.push_back(ak::arm3r_branch_of(kArm, q));
  }

  // ---- KDL chain, checked against arm3r_forward ----
  const KDL::Chain chain = make_chain(kArm);
  KDL::ChainFkSolverPos_recursive fk(chain);
  double worst_fk = 0.0;
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 10000); ++i) {
    KDL::Frame f;
    fk.JntToCart(to_kdl(q_true[i]), f);
    worst_fk = std::max(worst_fk, (Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z()) - targets[i]).norm());
  }
  if (!(worst_fk < 1e-12)) {
    std::fprintf(stderr, "bench_ik: the KDL chain disagrees with arm3r_forward by %g m; aborting\n",
                 worst_fk);
    return 1;
  }

  std::vector<Result> results;
  volatile double sink = 0.0;

  // ---- closed form, all branches ----
  {
    Result r{"arm3r_closed_form_all"};
    std::tie(r.ns_per_solve, r.floor_ns_per_solve) = time_against_floor(
        7, n,
        [&] {
          double acc = 0.0;
          for (std::size_t i = 0; i < n; ++i) {
            auto s = ak::arm3r_solve_all(kArm, {targets[i]});
            if (s) acc += s->solutions.front().q[0];
          }
          sink = sink + acc;
        },
        [&] {
          double acc = 0.0;
          Eigen::Vector3d q[4];
          for (std::size_t i = 0; i < n; ++i) {
            if (floor_all(kArm, targets[i], q) > 0) acc += q[0][0];
          }
          sink = sink + acc;
        });
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
      auto s = ak::arm3r_solve_all(kArm, {targets[i]});
      if (!s) continue;
      bool good = !s->solutions.empty();
      for (const auto& sol : s->solutions) {
        const double e = (ak::arm3r_forward(kArm, sol.q) - targets[i]).norm();
        r.max_error_m = std::max(r.max_error_m, e);
        good = good && e < 1e-12;
      }
      ok += good;
    }
    r.success_rate = static_cast<double>(ok) / static_cast<double>(n);
    results.push_back(r);
  }

  // ---- closed form, single branch (the generating configuration's branch) ----
  {
    Result r{"arm3r_closed_form_single"};
    r.ns_per_solve = time_batch(7, n, [&] {
      double acc = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        auto s = ak::arm3r_solve(kArm, {targets[i]}, branch[i]);
        if (s) acc += s->q[0];
      }
      sink = sink + acc;
    });
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
      auto s = ak::arm3r_solve(kArm, {targets[i]}, branch[i]);
      if (!s) continue;
      const double e = (ak::arm3r_forward(kArm, s->q) - targets[i]).norm();
      r.max_error_m = std::max(r.max_error_m, e);
      ok += e < 1e-12;
    }
    r.success_rate = static_cast<double>(ok) / static_cast<double>(n);
    results.push_back(r);
  }

  // ---- closed form, the branch nearest a configuration, with rates (a path point) ----
  {
    // Cartesian rates of the generating configuration's motion, and a
    // configuration near it, as a path gives them.
    std::vector<Eigen::Vector3d> v(n), a(n), current(n);
    std::uniform_real_distribution<double> rate(-1.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d qd(rate(rng), rate(rng), rate(rng));
      const Eigen::Vector3d qdd(rate(rng), rate(rng), rate(rng));
      v[i] = ak::arm3r_forward_velocity(kArm, q_true[i], qd);
      a[i] = ak::arm3r_forward_acceleration(kArm, q_true[i], qd, qdd);
      current[i] = q_true[i] + Eigen::Vector3d(0.01, -0.01, 0.01);
    }
    Result r{"arm3r_closed_form_nearest_rates"};
    std::tie(r.ns_per_solve, r.floor_ns_per_solve) = time_against_floor(
        7, n,
        [&] {
          double acc = 0.0;
          for (std::size_t i = 0; i < n; ++i) {
            ak::Arm3RIkRequest req{targets[i], v[i], a[i]};
            auto s = ak::arm3r_solve_nearest(kArm, req, current[i]);
            if (s) acc += s->qdd[1];
          }
          sink = sink + acc;
        },
        [&] {
          double acc = 0.0;
          Eigen::Vector3d q, qd, qdd;
          for (std::size_t i = 0; i < n; ++i) {
            if (floor_nearest(kArm, targets[i], v[i], a[i], current[i], q, qd, qdd)) acc += qdd[1];
          }
          sink = sink + acc;
        });
    // The floor is the same mathematics: it must agree.
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ak::Arm3RIkRequest req{targets[i], v[i], a[i]};
      auto s = ak::arm3r_solve_nearest(kArm, req, current[i]);
      Eigen::Vector3d q, qd, qdd;
      const bool f = floor_nearest(kArm, targets[i], v[i], a[i], current[i], q, qd, qdd);
      if (!s || !f) continue;
      const double e = (ak::arm3r_forward(kArm, s->q) - targets[i]).norm();
      r.max_error_m = std::max(r.max_error_m, e);
      const bool good = e < 1e-12 && (s->q - q).norm() < 1e-9 &&
                        (s->qd - qd).norm() < 1e-6 * (1 + qd.norm()) &&
                        (s->qdd - qdd).norm() < 1e-6 * (1 + qdd.norm());
      ok += good;
    }
    r.success_rate = static_cast<double>(ok) / static_cast<double>(n);
    results.push_back(r);
  }

  // ---- five-bar, all four working modes, on its own targets ----
  {
    std::vector<Eigen::Vector2d> fb_targets;
    fb_targets.reserve(n);
    while (fb_targets.size() < n) {
      const Eigen::Vector2d q(angle(rng), angle(rng));
      auto fkr = ak::fivebar_forward(kFiveBar, q, rng() % 2 ? 1 : -1);
      if (!fkr || ak::fivebar_singularity(kFiveBar, q, fkr->xy, 1e-3) != ak::Singularity::none)
        continue;
      fb_targets.push_back(fkr->xy);
    }
    Result r{"fivebar_closed_form_all"};
    r.ns_per_solve = time_batch(7, n, [&] {
      double acc = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        auto s = ak::fivebar_solve_all(kFiveBar, {fb_targets[i]});
        if (s) acc += s->front().q[0];
      }
      sink = sink + acc;
    });
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
      auto s = ak::fivebar_solve_all(kFiveBar, {fb_targets[i]});
      if (!s) continue;
      bool good = !s->empty();
      for (const auto& sol : *s) {
        auto back = ak::fivebar_forward(kFiveBar, sol.q,
                                        ak::fivebar_assembly_mode(kFiveBar, sol.q, fb_targets[i]));
        const double e = back ? (back->xy - fb_targets[i]).norm() : 1.0;
        r.max_error_m = std::max(r.max_error_m, e);
        good = good && e < 1e-12;
      }
      ok += good;
    }
    r.success_rate = static_cast<double>(ok) / static_cast<double>(n);
    results.push_back(r);
  }

  // ---- KDL ----
  const KDL::JntArray q_init = to_kdl(kNeutral);
  auto kdl_accuracy = [&](Result& r, const std::vector<Eigen::Vector3d>& out,
                          const std::vector<int>& rc) {
    r.not_converged_rate =
        static_cast<double>(std::count_if(rc.begin(), rc.end(),
                                          [](int c) { return c != KDL::SolverI::E_NOERROR; })) /
        static_cast<double>(n);
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = (ak::arm3r_forward(kArm, out[i]) - targets[i]).norm();
      r.max_error_m = std::max(r.max_error_m, std::isfinite(e) ? e : 1e300);
      ok += e < 1e-9;
    }
    r.success_rate = static_cast<double>(ok) / static_cast<double>(n);
  };
  {
    KDL::JntArray q_min(3), q_max(3);
    for (unsigned i = 0; i < 3; ++i) {
      q_min(i) = -2 * kPi;
      q_max(i) = 2 * kPi;
    }
    KDL::ChainIkSolverVel_pinv vel(chain);
    KDL::ChainIkSolverPos_NR_JL nr(chain, q_min, q_max, fk, vel, kKdlMaxIter, kKdlEps);
    std::vector<KDL::Frame> frames(n);
    for (std::size_t i = 0; i < n; ++i) fk.JntToCart(to_kdl(q_true[i]), frames[i]);
    std::vector<Eigen::Vector3d> out(n);
    std::vector<int> rc(n);
    Result r{"kdl_nr_jl"};
    KDL::JntArray q_out(3);
    r.ns_per_solve = time_batch(3, n, [&] {
      for (std::size_t i = 0; i < n; ++i) {
        rc[i] = nr.CartToJnt(q_init, frames[i], q_out);
        out[i] = from_kdl(q_out);
      }
    });
    kdl_accuracy(r, out, rc);
    results.push_back(r);
  }
  {
    Eigen::Matrix<double, 6, 1> L;
    L << 1, 1, 1, 0, 0, 0;
    KDL::ChainIkSolverPos_LMA lma(chain, L, kKdlEps, kKdlMaxIter);
    std::vector<Eigen::Vector3d> out(n);
    std::vector<int> rc(n);
    Result r{"kdl_lma"};
    KDL::JntArray q_out(3);
    r.ns_per_solve = time_batch(3, n, [&] {
      for (std::size_t i = 0; i < n; ++i) {
        const KDL::Frame goal(KDL::Vector(targets[i].x(), targets[i].y(), targets[i].z()));
        rc[i] = lma.CartToJnt(q_init, goal, q_out);
        out[i] = from_kdl(q_out);
      }
    });
    kdl_accuracy(r, out, rc);
    results.push_back(r);
  }

  const double single = results[1].ns_per_solve;
  const double speedup_nr = results[4].ns_per_solve / single;
  const double speedup_lma = results[5].ns_per_solve / single;
  if (json) {
    print_json(results, speedup_lma, speedup_nr, n);
    return 0;
  }
  std::printf("bench_ik: %zu targets (seed %llu), 3R d = (%.2f, %.2f, %.2f), a1 = %.2f\n", n,
              static_cast<unsigned long long>(kSeed), kArm.d1, kArm.d2, kArm.d3, kArm.a1);
  std::printf("KDL seeded from the neutral pose (0, pi/4, -pi/2), %d iterations max, eps %.0e\n",
              kKdlMaxIter, kKdlEps);
  std::printf("%-28s %14s %14s %14s %16s\n", "solver", "ns/solve", "success", "max error [m]",
              "not converged");
  for (const Result& r : results) {
    std::printf("%-28s %14.1f %13.4f%% %14.3g", r.name.c_str(), r.ns_per_solve,
                100.0 * r.success_rate, r.max_error_m);
    if (r.not_converged_rate >= 0) std::printf(" %15.2f%%", 100.0 * r.not_converged_rate);
    if (r.floor_ns_per_solve > 0) {
      std::printf("   floor %.1f ns, ratio %.2f", r.floor_ns_per_solve,
                  r.ns_per_solve / r.floor_ns_per_solve);
    }
    std::printf("\n");
  }
  std::printf(
      "(KDL success = position error < 1e-9 m whatever the return code; closed form: all\n"
      " returned solutions within 1e-12 m. kdl_nr_jl solves for the full frame of the\n"
      " generating configuration, kdl_lma for the position only.)\n");
  std::printf("speedup of arm3r_closed_form_single: %.1fx vs kdl_lma, %.1fx vs kdl_nr_jl\n",
              speedup_lma, speedup_nr);
  return 0;
}
