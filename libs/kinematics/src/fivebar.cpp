// Five-bar planar parallel robot: forward/inverse kinematics, Jacobians, rates.
// Corrected forms of Al-azzawi et al. 2024 eqs (1)-(15); see fivebar.hpp and
// EQUATIONS.md section 2 for the conventions and the errata.

#include "armstack/kinematics/fivebar.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "armstack/kinematics/angles.hpp"
#include "common.hpp"

namespace armstack::kinematics {

using detail::num;

namespace {

constexpr const char* kJointNames[2] = {"theta1", "theta4"};
// FK flags a singularity when the normalised determinant is below this: at an exact
// type-2 pose, h = sqrt(l3^2 - a^2) of rounding-level a carries ~1e-8 relative noise.
constexpr double kFkSingularTol = 1e-6;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

struct Leg {
  Eigen::Vector2d base;
  double proximal, distal;
};

Leg leg(const FiveBarGeometry& g, int i) {
  return i == 0 ? Leg{{g.l0, 0.0}, g.l1, g.l2} : Leg{{-g.l0, 0.0}, g.l4, g.l3};
}

// Why a mode failed, with the numbers its message names: the text is built
// only when the failure is reported (see arm3r.cpp).
struct ModeFailure {
  enum Kind : unsigned char {
    beyond_reach,    // a = r, b = reach
    inside_reach,    // a = r, b = inner reach
    at_base,         //
    rates_singular,  // a = |sin|, b = tolerance, stretched
    out_of_limits,   // a = angle
  } kind;
  int joint = -1;  // the leg
  double a = 0, b = 0;
  bool stretched = false;

  [[nodiscard]] ErrorCode code() const { return detail::failure_code(kind); }
  [[nodiscard]] Error error(const JointLimits2* limits) const {
    if (kind == out_of_limits) return detail::limit_violation(joint, a, *limits, kJointNames);
    const std::string who =
        std::string("leg ") + std::to_string(joint) + " (" + kJointNames[joint] + ")";
    Error e{code(), {}};
    e.joint = joint;
    switch (kind) {
      case beyond_reach:
        e.message = "target " + num(a) + " m from the base of " + who + " is " + num(a - b) +
                    " m beyond its reach " + num(b) + " m";
        e.out_of_reach_m = a - b;
        break;
      case inside_reach:
        e.message = "target " + num(a) + " m from the base of " + who + " is " + num(b - a) +
                    " m inside its inner reach limit " + num(b) + " m";
        e.out_of_reach_m = b - a;
        break;
      case at_base:
        e.message = "target coincides with the base of " + who +
                    " (equal link lengths): its angle is undefined";
        e.singularity = Singularity::type1;
        break;
      case rates_singular:
        e.message = "type-1 singularity: " + who + " is " + (stretched ? "stretched" : "folded") +
                    " (|sin| = " + num(a) + " < " + num(b) + "): the joint rate is undefined";
        e.singularity = Singularity::type1;
        break;
      case out_of_limits:
        break;
    }
    return e;
  }
};

struct ModeOutcome {
  bool ok = false;
  FiveBarSolution solution{FiveBarMode{}, Eigen::Vector2d::Zero()};
  ModeFailure failure{ModeFailure::beyond_reach};
};

ModeOutcome fail(ModeFailure::Kind kind, int leg, double a = 0, double b = 0,
                 bool stretched = false) {
  ModeOutcome o;
  o.failure = ModeFailure{kind, leg, a, b, stretched};
  return o;
}

// Inputs validated; limits not applied.
ModeOutcome solve_mode(const FiveBarGeometry& g, const FiveBarIkRequest& req, FiveBarMode mode) {
  const Eigen::Vector2d& E = req.position;
  ModeOutcome out;
  FiveBarSolution& sol = out.solution;
  sol.mode = mode;
  Eigen::Vector2d P[2];
  for (int i = 0; i < 2; ++i) {
    const Leg L = leg(g, i);
    const Eigen::Vector2d rel = E - L.base;
    const double r = rel.norm();
    const double reach = L.proximal + L.distal;
    const double inner = std::abs(L.proximal - L.distal);
    const double tol = detail::kReachRelTol * reach;
    if (r > reach + tol) return fail(ModeFailure::beyond_reach, i, r, reach);
    if (r < inner - tol) return fail(ModeFailure::inside_reach, i, r, inner);
    if (r <= tol) return fail(ModeFailure::at_base, i);
    const double s = i == 0 ? mode.s1 : mode.s4;
    const double cb = detail::clamp_unit((L.proximal * L.proximal + r * r - L.distal * L.distal) /
                                         (2.0 * L.proximal * r));
    const double t = std::atan2(rel.y(), rel.x()) + (s >= 0 ? 1.0 : -1.0) * std::acos(cb);
    sol.q[i] = wrap_angle(t);
    P[i] = L.base + L.proximal * Eigen::Vector2d(std::cos(t), std::sin(t));
  }
  out.ok = true;
  if (!req.velocity) return out;

  const Eigen::Vector2d& Ed = *req.velocity;
  double k[2];
  for (int i = 0; i < 2; ++i) {
    const Leg L = leg(g, i);
    const Eigen::Vector2d n(-std::sin(sol.q[i]), std::cos(sol.q[i]));
    k[i] = (E - P[i]).dot(n);  // = l_distal sin(angle proximal -> distal)
    if (std::abs(k[i]) < req.singular_tolerance * L.distal) {
      return fail(ModeFailure::rates_singular, i, std::abs(k[i]) / L.distal, req.singular_tolerance,
                  (E - P[i]).dot(P[i] - L.base) > 0);
    }
    sol.qd[i] = (E - P[i]).dot(Ed) / (L.proximal * k[i]);  // row i of B^-1 A Edot
  }
  if (!req.acceleration) return out;

  const Eigen::Vector2d& Edd = *req.acceleration;
  for (int i = 0; i < 2; ++i) {
    const Leg L = leg(g, i);
    const Eigen::Vector2d e_i(std::cos(sol.q[i]), std::sin(sol.q[i]));
    const Eigen::Vector2d n(-e_i.y(), e_i.x());
    const Eigen::Vector2d Pd = L.proximal * sol.qd[i] * n;
    const Eigen::Vector2d rel = E - P[i];
    // tddot_i = [(E-P_i).Eddot + l_i tdot_i^2 (E-P_i).e_i + |Edot - Pdot_i|^2] / (l_i k_i)
    sol.qdd[i] = (rel.dot(Edd) + L.proximal * sol.qd[i] * sol.qd[i] * rel.dot(e_i) +
                  (Ed - Pd).squaredNorm()) /
                 (L.proximal * k[i]);
  }
  return out;
}

}  // namespace

void FiveBarGeometry::validate() const {
  if (auto e = fivebar_check_geometry(*this)) throw std::invalid_argument(e->message);
}

std::optional<Error> fivebar_check_geometry(const FiveBarGeometry& g) {
  const bool finite = std::isfinite(g.l0) && std::isfinite(g.l1) && std::isfinite(g.l2) &&
                      std::isfinite(g.l3) && std::isfinite(g.l4);
  if (!finite || !(g.l0 >= 0.0) || !(g.l1 > 0.0) || !(g.l2 > 0.0) || !(g.l3 > 0.0) ||
      !(g.l4 > 0.0)) {
    return detail::make_error(ErrorCode::invalid_input,
                              "five-bar geometry needs finite l0 >= 0 and l1..l4 > 0: l0 = " +
                                  num(g.l0) + ", l1 = " + num(g.l1) + ", l2 = " + num(g.l2) +
                                  ", l3 = " + num(g.l3) + ", l4 = " + num(g.l4));
  }
  return std::nullopt;
}

Eigen::Matrix2d fivebar_elbows(const FiveBarGeometry& g, const Eigen::Vector2d& q) {
  Eigen::Matrix2d P;
  P.col(0) = Eigen::Vector2d(g.l0 + g.l1 * std::cos(q[0]), g.l1 * std::sin(q[0]));
  P.col(1) = Eigen::Vector2d(-g.l0 + g.l4 * std::cos(q[1]), g.l4 * std::sin(q[1]));
  return P;
}

Expected<FiveBarSolution> fivebar_solve(const FiveBarGeometry& g, const FiveBarIkRequest& req,
                                        FiveBarMode mode, const JointLimits2* limits) {
  if (auto e = fivebar_check_geometry(g)) return std::move(*e);
  if (auto e = detail::check_request(req)) return std::move(*e);
  if (auto e = detail::check_limits(limits, kJointNames)) return std::move(*e);
  if ((mode.s1 != 1 && mode.s1 != -1) || (mode.s4 != 1 && mode.s4 != -1)) {
    return detail::make_error(ErrorCode::invalid_input, "working mode signs must be +1 or -1");
  }
  ModeOutcome o = solve_mode(g, req, mode);
  if (!o.ok) return o.failure.error(limits);
  if (limits) {
    const Eigen::Vector2d wrapped = o.solution.q;
    if (auto e = detail::apply_limits(o.solution.q, *limits, wrapped, kJointNames)) {
      return std::move(*e);
    }
  }
  return o.solution;
}

Expected<FiveBarSolutions> fivebar_solve_all(const FiveBarGeometry& g, const FiveBarIkRequest& req,
                                             const JointLimits2* limits) {
  return fivebar_solve_all(g, req, limits, FiveBarSolveOptions{});
}

Expected<FiveBarSolutions> fivebar_solve_all(const FiveBarGeometry& g, const FiveBarIkRequest& req,
                                             const JointLimits2* limits,
                                             const FiveBarSolveOptions& options) {
  if (auto e = fivebar_check_geometry(g)) return std::move(*e);
  if (auto e = detail::check_request(req)) return std::move(*e);
  if (auto e = detail::check_limits(limits, kJointNames)) return std::move(*e);
  FiveBarSolutions out;
  std::optional<ModeFailure> best;
  for (const FiveBarMode& m : kFiveBarModes) {
    ModeOutcome o = solve_mode(g, req, m);
    if (!o.ok) {
      // Reachability does not depend on the mode: the first failure says it all,
      // except that rates may fail in one mode only.
      if (!best || detail::error_rank(o.failure.code()) < detail::error_rank(best->code()))
        best = o.failure;
      continue;
    }
    FiveBarSolution& s = o.solution;
    if (limits) {
      const Eigen::Vector2d wrapped = s.q;
      if (const auto joint = detail::fit_into_limits(s.q, *limits, wrapped)) {
        s.within_limits = false;
        if (options.drop_out_of_limits) {
          const ModeFailure e{ModeFailure::out_of_limits, *joint, s.q[*joint]};
          if (!best || detail::error_rank(e.code()) < detail::error_rank(best->code())) best = e;
          continue;
        }
      }
    }
    out.push_back(s);
  }
  if (out.empty()) {
    Error e = best->error(limits);
    e.message = "no IK working mode: " + e.message;
    return e;
  }
  return out;
}

Expected<FiveBarFkSolution> fivebar_forward(const FiveBarGeometry& g, const Eigen::Vector2d& q,
                                            int kappa) {
  if (auto e = fivebar_check_geometry(g)) return std::move(*e);
  if (!q.allFinite()) {
    return detail::make_error(ErrorCode::invalid_input,
                              "joint angles " + detail::describe_vector(q) + " are not finite");
  }
  if (kappa != 1 && kappa != -1) {
    return detail::make_error(ErrorCode::invalid_input,
                              "assembly mode kappa must be +1 or -1, got " + std::to_string(kappa));
  }
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  const Eigen::Vector2d P1 = P.col(0), P4 = P.col(1);
  const double c = (P1 - P4).norm();
  const double reach = g.l2 + g.l3;
  const double inner = std::abs(g.l2 - g.l3);
  const double tol = detail::kReachRelTol * reach;
  if (c > reach + tol) {
    Error e = detail::make_error(
        ErrorCode::unreachable, "no assembly: the elbows are " + num(c) + " m apart, " +
                                    num(c - reach) + " m more than l2 + l3 = " + num(reach) + " m");
    e.out_of_reach_m = c - reach;
    return e;
  }
  if (c < inner - tol) {
    Error e =
        detail::make_error(ErrorCode::unreachable,
                           "no assembly: the elbows are " + num(c) + " m apart, " + num(inner - c) +
                               " m less than |l2 - l3| = " + num(inner) + " m");
    e.out_of_reach_m = inner - c;
    return e;
  }
  if (c <= tol) {
    Error e = detail::make_error(ErrorCode::singular,
                                 "the elbows coincide (l2 = l3): the end effector can be "
                                 "anywhere on a circle");
    e.singularity = Singularity::type2;
    return e;
  }
  const Eigen::Vector2d u = (P1 - P4) / c;
  const double a = (g.l3 * g.l3 - g.l2 * g.l2 + c * c) / (2.0 * c);
  const double h2 = g.l3 * g.l3 - a * a;
  const double h = h2 > 0.0 ? std::sqrt(h2) : 0.0;  // within tolerance of a type-2 pose
  FiveBarFkSolution out;
  out.kappa = kappa;
  out.xy = P4 + a * u + static_cast<double>(kappa) * h * Eigen::Vector2d(-u.y(), u.x());
  out.singular = fivebar_singularity(g, q, out.xy, kFkSingularTol);
  return out;
}

Expected<std::vector<FiveBarFkSolution>> fivebar_forward_all(const FiveBarGeometry& g,
                                                             const Eigen::Vector2d& q) {
  std::vector<FiveBarFkSolution> out;
  out.reserve(2);
  for (int kappa : {+1, -1}) {
    auto s = fivebar_forward(g, q, kappa);
    if (!s) return s.error();
    out.push_back(*s);
  }
  return out;
}

FiveBarJacobians fivebar_jacobians(const FiveBarGeometry& g, const Eigen::Vector2d& q,
                                   const Eigen::Vector2d& E) {
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  const Eigen::Vector2d r1 = E - P.col(0), r4 = E - P.col(1);
  const Eigen::Vector2d n1(-std::sin(q[0]), std::cos(q[0]));
  const Eigen::Vector2d n4(-std::sin(q[1]), std::cos(q[1]));
  FiveBarJacobians j;
  j.A << r1.x(), r1.y(), r4.x(), r4.y();
  j.B << g.l1 * r1.dot(n1), 0.0, 0.0, g.l4 * r4.dot(n4);
  return j;
}

Singularity fivebar_singularity(const FiveBarGeometry& g, const Eigen::Vector2d& q,
                                const Eigen::Vector2d& E, double tol) {
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  const Eigen::Vector2d r1 = E - P.col(0), r4 = E - P.col(1);
  if (std::abs(cross2(r1, r4)) < tol * g.l2 * g.l3) return Singularity::type2;
  const Eigen::Vector2d n1(-std::sin(q[0]), std::cos(q[0]));
  const Eigen::Vector2d n4(-std::sin(q[1]), std::cos(q[1]));
  if (std::abs(r1.dot(n1)) < tol * g.l2 || std::abs(r4.dot(n4)) < tol * g.l3) {
    return Singularity::type1;
  }
  return Singularity::none;
}

Expected<Eigen::Vector2d> fivebar_forward_velocity(const FiveBarGeometry& g,
                                                   const Eigen::Vector2d& q,
                                                   const Eigen::Vector2d& E,
                                                   const Eigen::Vector2d& qd, double tol) {
  if (auto e = fivebar_check_geometry(g)) return std::move(*e);
  if (!q.allFinite() || !E.allFinite() || !qd.allFinite()) {
    return detail::make_error(ErrorCode::invalid_input, "five-bar rate inputs are not finite");
  }
  const FiveBarJacobians j = fivebar_jacobians(g, q, E);
  const double det_a = j.A.determinant();
  if (!(std::abs(det_a) >= tol * g.l2 * g.l3)) {
    Error e = detail::make_error(ErrorCode::singular,
                                 "type-2 singularity: the distal links are collinear "
                                 "(|det A| / (l2 l3) = " +
                                     num(std::abs(det_a) / (g.l2 * g.l3)) + " < " + num(tol) +
                                     "): the end-effector rate is undefined");
    e.singularity = Singularity::type2;
    return e;
  }
  return Eigen::Vector2d(j.A.inverse() * (j.B * qd));
}

Expected<Eigen::Vector2d> fivebar_forward_acceleration(const FiveBarGeometry& g,
                                                       const Eigen::Vector2d& q,
                                                       const Eigen::Vector2d& E,
                                                       const Eigen::Vector2d& qd,
                                                       const Eigen::Vector2d& qdd, double tol) {
  if (!qdd.allFinite()) {
    return detail::make_error(ErrorCode::invalid_input, "five-bar rate inputs are not finite");
  }
  auto vel = fivebar_forward_velocity(g, q, E, qd, tol);
  if (!vel) return vel;
  const Eigen::Vector2d Ed = *vel;
  const FiveBarJacobians j = fivebar_jacobians(g, q, E);
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  const double l[2] = {g.l1, g.l4};
  Eigen::Vector2d c;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d e_i(std::cos(q[i]), std::sin(q[i]));
    const Eigen::Vector2d Pd = l[i] * qd[i] * Eigen::Vector2d(-e_i.y(), e_i.x());
    c[i] = l[i] * qd[i] * qd[i] * (E - P.col(i)).dot(e_i) + (Ed - Pd).squaredNorm();
  }
  return Eigen::Vector2d(j.A.inverse() * (j.B * qdd - c));
}

FiveBarMode fivebar_mode_of(const FiveBarGeometry& g, const Eigen::Vector2d& q,
                            const Eigen::Vector2d& E) {
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  const Eigen::Vector2d B1(g.l0, 0.0), B4(-g.l0, 0.0);
  return FiveBarMode{cross2(E - B1, P.col(0) - B1) >= 0.0 ? +1 : -1,
                     cross2(E - B4, P.col(1) - B4) >= 0.0 ? +1 : -1};
}

int fivebar_assembly_mode(const FiveBarGeometry& g, const Eigen::Vector2d& q,
                          const Eigen::Vector2d& E) {
  const Eigen::Matrix2d P = fivebar_elbows(g, q);
  return cross2(P.col(0) - P.col(1), E - P.col(1)) >= 0.0 ? +1 : -1;
}

}  // namespace armstack::kinematics
