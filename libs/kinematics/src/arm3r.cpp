// 3R anthropomorphic arm: forward kinematics, Jacobian and the closed-form inverse
// kinematics of Petrescu et al. 2017 (positions eqs 1-38, velocities 39-43,
// accelerations 44-48), with the corrections listed in EQUATIONS.md.

#include "armstack/kinematics/arm3r.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "armstack/kinematics/angles.hpp"
#include "common.hpp"

namespace armstack::kinematics {

using detail::num;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr const char* kJointNames[3] = {"phi10", "phi20", "theta"};

// Per-target quantities shared by every branch.
struct TargetFrame {
  double x, y, z;
  double r;          // hypot(x, y)
  bool on_axis;      // r within the tolerance: yaw is free
  double yaw_front;  // atan2(y, x), or the seed yaw on the axis
};

TargetFrame make_frame(const Arm3RGeometry& g, const Arm3RIkRequest& req, double seed_yaw) {
  TargetFrame f{};
  f.x = req.position.x();
  f.y = req.position.y();
  f.z = req.position.z();
  f.r = std::hypot(f.x, f.y);
  const double scale = g.d2 + g.d3 + std::abs(g.a1);
  f.on_axis = f.r <= detail::kReachRelTol * scale;
  f.yaw_front = f.on_axis ? seed_yaw : std::atan2(f.y, f.x);
  return f;
}

// Why a branch failed, with the numbers its message names: the text is
// built only when the failure is reported (every successful solve_all has
// branches that fail, at every path point).
struct BranchFailure {
  enum Kind : unsigned char {
    beyond_reach,       // a = d, b = reach
    inside_reach,       // a = d, b = inner reach
    at_shoulder,        // a = d
    rates_stretched,    // a = |sin theta|, b = tolerance, c = d, e = d2 + d3
    rates_folded,       // a = |sin theta|, b = tolerance, c = d, e = |d2 - d3|
    axis_velocity,      // a = velocity across the arm plane, b = yaw
    axis_acceleration,  // a = acceleration across the arm plane, b = yaw
    out_of_limits,      // joint, a = angle
  } kind;
  bool front = true;
  int joint = -1;
  double a = 0, b = 0, c = 0, e = 0;

  [[nodiscard]] ErrorCode code() const { return detail::failure_code(kind); }
  [[nodiscard]] double out_of_reach_m() const {
    return kind == beyond_reach ? a - b : (kind == inside_reach ? b - a : 0.0);
  }
  [[nodiscard]] Error error(const JointLimits3* limits) const {
    const char* side = front ? "front" : "back";
    Error out{code(), {}};
    out.out_of_reach_m = out_of_reach_m();
    switch (kind) {
      case beyond_reach:
        out.message = std::string("target ") + num(a) + " m from the shoulder (" + side +
                      " branch) is " + num(a - b) + " m beyond the reach " + num(b) + " m";
        break;
      case inside_reach:
        out.message = std::string("target ") + num(a) + " m from the shoulder (" + side +
                      " branch) is " + num(b - a) +
                      " m inside the inner reach limit |d2 - d3| = " + num(b) + " m";
        break;
      case at_shoulder:
        out.message = "target coincides with the shoulder (d = " + num(a) +
                      " m, d2 = d3): the direction phi of the shoulder-target chord is undefined";
        out.singularity = Singularity::arm_folded;
        break;
      case rates_stretched:
      case rates_folded: {
        const bool stretched = kind == rates_stretched;
        out.message = std::string("arm ") + (stretched ? "stretched" : "folded") +
                      " (|sin(theta)| = " + num(a) + " < " + num(b) + ", d = " + num(c) + " m vs " +
                      (stretched ? "d2 + d3 = " : "|d2 - d3| = ") + num(e) +
                      " m): joint rates are undefined";
        out.singularity = stretched ? Singularity::arm_stretched : Singularity::arm_folded;
        break;
      }
      case axis_velocity:
      case axis_acceleration: {
        const bool velocity = kind == axis_velocity;
        out.message = std::string("target on the base axis with a horizontal ") +
                      (velocity ? "velocity " : "acceleration ") + num(a) +
                      (velocity ? " m/s" : " m/s^2") + " across the arm plane (yaw " + num(b) +
                      " rad): the yaw " + (velocity ? "rate" : "acceleration") +
                      " would be infinite";
        out.singularity = Singularity::base_axis;
        break;
      }
      case out_of_limits:
        return detail::limit_violation(joint, a, *limits, kJointNames);
    }
    return out;
  }
};

// A branch's solution, or why there is none.
struct BranchOutcome {
  bool ok = false;
  Arm3RSolution solution{Arm3RBranch{}, Eigen::Vector3d::Zero()};
  BranchFailure failure{BranchFailure::beyond_reach};
};

BranchOutcome fail(BranchFailure failure) {
  BranchOutcome o;
  o.failure = failure;
  return o;
}

// What the two branches of one base side (front or back) share: they differ
// in sigma only, so solve_all computes this twice, not four times.
struct BaseSide {
  bool front = true;
  double sb = 1;          // xM = +-r - a1
  double yaw = 0;         // of the arm plane
  double cy = 0, sy = 0;  // its cosine and sine, on the base axis only
  double xM = 0, yM = 0, d = 0;
  double phi = 0, cO2 = 0, O2 = 0;
  bool reachable = false;
  BranchFailure failure{BranchFailure::beyond_reach};
};

BaseSide base_side(const Arm3RGeometry& g, const TargetFrame& f, bool front) {
  BaseSide b;
  b.front = front;
  b.sb = front ? 1.0 : -1.0;
  b.yaw = f.yaw_front + (front ? 0.0 : kPi);
  if (f.on_axis) {
    b.cy = std::cos(b.yaw);
    b.sy = std::sin(b.yaw);
  }
  // Signed radial coordinate of the target along the branch's arm-plane direction.
  const double rho_b = f.on_axis ? (f.x * b.cy + f.y * b.sy) : b.sb * f.r;
  b.xM = rho_b - g.a1;
  b.yM = f.z - g.d1;
  b.d = std::hypot(b.xM, b.yM);
  const double d = b.d;

  // ---- reach (eq 1 and the triangle inequality), with the ~1e-12 tolerance ----
  const double reach = g.d2 + g.d3;
  const double inner = std::abs(g.d2 - g.d3);
  const double tol = detail::kReachRelTol * reach;
  if (d > reach + tol) {
    b.failure = {BranchFailure::beyond_reach, front, -1, d, reach};
  } else if (d < inner - tol) {
    b.failure = {BranchFailure::inside_reach, front, -1, d, inner};
  } else if (d <= tol) {  // only possible when d2 = d3: target at the shoulder
    b.failure = {BranchFailure::at_shoulder, front, -1, d};
  } else {
    b.reachable = true;
    // ---- positions, eqs 1, 10, 24, 27 (phi by atan2, not sign() * acos) ----
    // Law of cosines with the difference of squares factored, (d2 - d3)(d2 + d3), so
    // that d2 = d3 does not cancel catastrophically for small d.
    b.phi = std::atan2(b.yM, b.xM);
    const double diff2 = (g.d2 - g.d3) * (g.d2 + g.d3);
    b.cO2 = detail::clamp_unit((d * d + diff2) / (2.0 * g.d2 * d));
    b.O2 = std::acos(b.cO2);
  }
  return b;
}

// One branch of a base side, inputs already validated. Limits are not applied here.
BranchOutcome solve_branch(const Arm3RGeometry& g, const Arm3RIkRequest& req, const TargetFrame& f,
                           const BaseSide& side, int branch_sigma) {
  if (!side.reachable) {
    BranchOutcome o;
    o.failure = side.failure;
    return o;
  }
  const bool front = side.front;
  const double sb = side.sb;
  const double sigma = branch_sigma >= 0 ? 1.0 : -1.0;
  const double yaw = side.yaw;
  const double cy = side.cy, sy = side.sy;
  const double xM = side.xM, yM = side.yM, d = side.d;
  const double reach = g.d2 + g.d3;
  const double inner = std::abs(g.d2 - g.d3);
  const double phi = side.phi, cO2 = side.cO2, O2 = side.O2;
  const double phi20 = phi + sigma * O2;
  // phi30 = phi - sigma M (eq 38), evaluated as the direction of the forearm from the
  // elbow. Identical in exact arithmetic; near the reach limits, where acos is
  // ill-conditioned, two independent acos calls would round O2 and M inconsistently and
  // move the end point sideways by ~d2 * 1e-8 m. This way the end point error is second
  // order in the rounding of O2.
  const double phi30 = std::atan2(yM - g.d2 * std::sin(phi20), xM - g.d2 * std::cos(phi20));
  BranchOutcome out;
  out.ok = true;
  Arm3RSolution& sol = out.solution;
  sol.branch = Arm3RBranch{front ? Base::front : Base::back, sigma > 0 ? +1 : -1};
  sol.q = Eigen::Vector3d(wrap_angle(yaw), wrap_angle(phi20), wrap_angle(phi30 - phi20));
  if (!req.velocity) return out;
  const double M = std::abs(wrap_angle(phi - phi30));  // in [0, pi]
  const double cM = std::cos(M);

  // ---- velocities, eqs 39-43 ----
  const Eigen::Vector3d& v = *req.velocity;
  const double sin_theta = std::sin(O2 + M);  // |sin(theta)|
  if (sin_theta < req.singular_tolerance) {
    const bool stretched = cO2 > 0.0 && cM > 0.0;
    return fail({stretched ? BranchFailure::rates_stretched : BranchFailure::rates_folded, front,
                 -1, sin_theta, req.singular_tolerance, d, stretched ? reach : inner});
  }

  double yaw_dot = 0.0, xM_dot = 0.0, rdot = 0.0;
  const double vh_norm = std::hypot(v.x(), v.y());
  if (f.on_axis) {
    // On the axis the arm plane is fixed by the (seed) yaw: a horizontal velocity
    // along the arm-plane direction u is a radial rate, one across it would need an
    // infinite yaw rate. The yaw rate is free; we choose 0.
    const double along = v.x() * cy + v.y() * sy;
    const double across = -v.x() * sy + v.y() * cy;
    if (std::abs(across) > 1e-9 * vh_norm) {
      return fail({BranchFailure::axis_velocity, front, -1, across, wrap_angle(yaw)});
    }
    xM_dot = along;  // already signed for this branch
  } else {
    rdot = (f.x * v.x() + f.y * v.y()) / f.r;             // eq 39
    yaw_dot = (f.x * v.y() - f.y * v.x()) / (f.r * f.r);  // eq 39
    xM_dot = sb * rdot;
  }
  const double yM_dot = v.z();
  const double cphi = xM / d, sphi = yM / d;
  const double sO2 = std::sin(O2), sM = std::sin(M);
  const double phi_dot = (yM_dot * cphi - xM_dot * sphi) / d;         // eq 39
  const double d_dot = (xM * xM_dot + yM * yM_dot) / d;               // eq 39
  const double O2_dot = d_dot * (g.d2 * cO2 - d) / (g.d2 * d * sO2);  // eq 40
  const double M_dot = d_dot * (g.d3 * cM - d) / (g.d3 * d * sM);     // eq 42
  const double w20 = phi_dot + sigma * O2_dot;                        // eq 41
  const double w30 = phi_dot - sigma * M_dot;                         // eq 43
  sol.qd = Eigen::Vector3d(yaw_dot, w20, w30 - w20);
  if (!req.acceleration) return out;

  // ---- accelerations, eqs 44-48 (the text's "(64)" is (48); dddot uses xMdot^2) ----
  const Eigen::Vector3d& a = *req.acceleration;
  double yaw_ddot = 0.0, xM_ddot = 0.0;
  if (f.on_axis) {
    // rho = 0 and yaw_dot = 0: a_h = rho_ddot u + (rho yaw_ddot + 2 rho_dot yaw_dot) u_perp,
    // so any acceleration across the arm plane is unattainable.
    const double along = a.x() * cy + a.y() * sy;
    const double across = -a.x() * sy + a.y() * cy;
    if (std::abs(across) > 1e-9 * std::hypot(a.x(), a.y())) {
      return fail({BranchFailure::axis_acceleration, front, -1, across, wrap_angle(yaw)});
    }
    xM_ddot = along;
  } else {
    const double rddot =
        (v.x() * v.x() + v.y() * v.y() + f.x * a.x() + f.y * a.y() - rdot * rdot) / f.r;
    yaw_ddot = (f.x * a.y() - f.y * a.x() - 2.0 * f.r * rdot * yaw_dot) / (f.r * f.r);
    xM_ddot = sb * rddot;
  }
  const double yM_ddot = a.z();
  const double phi_ddot = (yM_ddot * cphi - xM_ddot * sphi - 2.0 * d_dot * phi_dot) / d;  // 44
  const double d_ddot =
      (xM_dot * xM_dot + yM_dot * yM_dot + xM * xM_ddot + yM * yM_ddot - d_dot * d_dot) /
      d;  // eq 44
  const double O2_ddot = (d_ddot * (g.d2 * cO2 - d) - d_dot * d_dot -
                          2.0 * g.d2 * d_dot * O2_dot * sO2 - d * g.d2 * O2_dot * O2_dot * cO2) /
                         (g.d2 * d * sO2);  // eq 45
  const double M_ddot = (d_ddot * (g.d3 * cM - d) - d_dot * d_dot -
                         2.0 * g.d3 * d_dot * M_dot * sM - d * g.d3 * M_dot * M_dot * cM) /
                        (g.d3 * d * sM);          // eq 47
  const double e20 = phi_ddot + sigma * O2_ddot;  // eq 46
  const double e30 = phi_ddot - sigma * M_ddot;   // eq 48
  sol.qdd = Eigen::Vector3d(yaw_ddot, e20, e30 - e20);
  return out;
}

BranchOutcome solve_branch(const Arm3RGeometry& g, const Arm3RIkRequest& req, const TargetFrame& f,
                           Arm3RBranch branch) {
  return solve_branch(g, req, f, base_side(g, f, branch.base == Base::front), branch.sigma);
}

bool better_failure(const BranchFailure& a, const BranchFailure& b) {
  if (detail::error_rank(a.code()) != detail::error_rank(b.code())) {
    return detail::error_rank(a.code()) < detail::error_rank(b.code());
  }
  return a.code() == ErrorCode::unreachable && a.out_of_reach_m() < b.out_of_reach_m();
}

std::optional<Error> validate_all(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                  const JointLimits3* limits) {
  if (auto e = arm3r_check_geometry(g)) return e;
  if (auto e = detail::check_request(req)) return e;
  if (!std::isfinite(req.seed_yaw)) {
    return detail::make_error(ErrorCode::invalid_input,
                              "seed yaw " + num(req.seed_yaw) + " is not finite");
  }
  return detail::check_limits(limits, kJointNames);
}

// The target's frame and both base sides: everything the four branches share.
struct SharedSolve {
  TargetFrame frame;
  BaseSide sides[2];  // front, back
  [[nodiscard]] const BaseSide& side(Base base) const { return sides[base == Base::front ? 0 : 1]; }
};

SharedSolve shared_solve(const Arm3RGeometry& g, const Arm3RIkRequest& req, double seed_yaw) {
  SharedSolve s{make_frame(g, req, seed_yaw), {}};
  s.sides[0] = base_side(g, s.frame, true);
  s.sides[1] = base_side(g, s.frame, false);
  return s;
}

Expected<Arm3RIkResult> solve_all_impl(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                       const JointLimits3* limits, bool drop,
                                       const SharedSolve& shared) {
  const TargetFrame& f = shared.frame;
  Arm3RIkResult result;
  result.base_yaw_free = f.on_axis;
  std::optional<BranchFailure> best;
  for (const Arm3RBranch& b : kArm3RBranches) {
    BranchOutcome o = solve_branch(g, req, f, shared.side(b.base), b.sigma);
    if (!o.ok) {
      if (!best || better_failure(o.failure, *best)) best = o.failure;
      continue;
    }
    Arm3RSolution& s = o.solution;
    if (limits) {
      const Eigen::Vector3d wrapped = s.q;
      if (const auto joint = detail::fit_into_limits(s.q, *limits, wrapped)) {
        s.within_limits = false;
        if (drop) {
          const BranchFailure e{BranchFailure::out_of_limits, b.base == Base::front, *joint,
                                s.q[*joint]};
          if (!best || better_failure(e, *best)) best = e;
          continue;
        }
      }
    }
    result.solutions.push_back(s);
  }
  if (result.solutions.empty()) {
    Error e = best->error(limits);
    e.message = "no IK branch: " + e.message;
    return e;
  }
  return result;
}

}  // namespace

void Arm3RGeometry::validate() const {
  if (auto e = arm3r_check_geometry(*this)) throw std::invalid_argument(e->message);
}

std::optional<Error> arm3r_check_geometry(const Arm3RGeometry& g) {
  if (!std::isfinite(g.d1) || !std::isfinite(g.d2) || !std::isfinite(g.d3) ||
      !std::isfinite(g.a1)) {
    return detail::make_error(ErrorCode::invalid_input,
                              "3R geometry is not finite: d1 = " + num(g.d1) + ", d2 = " +
                                  num(g.d2) + ", d3 = " + num(g.d3) + ", a1 = " + num(g.a1));
  }
  if (!(g.d2 > 0.0) || !(g.d3 > 0.0)) {
    return detail::make_error(
        ErrorCode::invalid_input,
        "3R link lengths must be positive: d2 = " + num(g.d2) + " m, d3 = " + num(g.d3) + " m");
  }
  return std::nullopt;
}

double arm3r_rho(const Arm3RGeometry& g, const Eigen::Vector3d& q) {
  return g.a1 + g.d2 * std::cos(q[1]) + g.d3 * std::cos(q[1] + q[2]);
}

Eigen::Vector3d arm3r_forward(const Arm3RGeometry& g, const Eigen::Vector3d& q) {
  const double phi30 = q[1] + q[2];
  const double rho = g.a1 + g.d2 * std::cos(q[1]) + g.d3 * std::cos(phi30);
  return {rho * std::cos(q[0]), rho * std::sin(q[0]),
          g.d1 + g.d2 * std::sin(q[1]) + g.d3 * std::sin(phi30)};
}

Eigen::Matrix3d arm3r_jacobian(const Arm3RGeometry& g, const Eigen::Vector3d& q) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c23 = std::cos(q[1] + q[2]), s23 = std::sin(q[1] + q[2]);
  const double rho = g.a1 + g.d2 * c2 + g.d3 * c23;
  const double rho2 = -g.d2 * s2 - g.d3 * s23, z2 = g.d2 * c2 + g.d3 * c23;
  const double rho3 = -g.d3 * s23, z3 = g.d3 * c23;
  Eigen::Matrix3d J;
  J << -rho * s1, rho2 * c1, rho3 * c1,  //
      rho * c1, rho2 * s1, rho3 * s1,    //
      0.0, z2, z3;
  return J;
}

Eigen::Vector3d arm3r_forward_velocity(const Arm3RGeometry& g, const Eigen::Vector3d& q,
                                       const Eigen::Vector3d& qd) {
  return arm3r_jacobian(g, q) * qd;
}

Eigen::Matrix3d arm3r_jacobian_dot(const Arm3RGeometry& g, const Eigen::Vector3d& q,
                                   const Eigen::Vector3d& qd) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c23 = std::cos(q[1] + q[2]), s23 = std::sin(q[1] + q[2]);
  const double w1 = qd[0], w2 = qd[1], w3 = qd[1] + qd[2];  // yaw, phi20, phi30 rates
  const double rho = g.a1 + g.d2 * c2 + g.d3 * c23;
  const double rho2 = -g.d2 * s2 - g.d3 * s23;
  const double rho3 = -g.d3 * s23;
  const double rho_dot = -g.d2 * s2 * w2 - g.d3 * s23 * w3;
  const double rho2_dot = -g.d2 * c2 * w2 - g.d3 * c23 * w3;
  const double rho3_dot = -g.d3 * c23 * w3;
  const double z2_dot = -g.d2 * s2 * w2 - g.d3 * s23 * w3;
  const double z3_dot = -g.d3 * s23 * w3;
  Eigen::Matrix3d Jd;
  Jd << -rho_dot * s1 - rho * c1 * w1, rho2_dot * c1 - rho2 * s1 * w1,
      rho3_dot * c1 - rho3 * s1 * w1,  //
      rho_dot * c1 - rho * s1 * w1, rho2_dot * s1 + rho2 * c1 * w1,
      rho3_dot * s1 + rho3 * c1 * w1,  //
      0.0, z2_dot, z3_dot;
  return Jd;
}

Eigen::Vector3d arm3r_forward_acceleration(const Arm3RGeometry& g, const Eigen::Vector3d& q,
                                           const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd) {
  return arm3r_jacobian(g, q) * qdd + arm3r_jacobian_dot(g, q, qd) * qd;
}

Arm3RBranch arm3r_branch_of(const Arm3RGeometry& g, const Eigen::Vector3d& q) {
  const double rho = arm3r_rho(g, q);
  const double theta = wrap_angle(q[2]);
  return Arm3RBranch{rho >= 0.0 ? Base::front : Base::back, theta > 0.0 ? -1 : +1};
}

Expected<Arm3RSolution> arm3r_solve(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                    Arm3RBranch branch, const JointLimits3* limits) {
  if (auto e = validate_all(g, req, limits)) return std::move(*e);
  if (branch.sigma != 1 && branch.sigma != -1) {
    return detail::make_error(ErrorCode::invalid_input,
                              "branch sigma must be +1 or -1, got " + std::to_string(branch.sigma));
  }
  const TargetFrame f = make_frame(g, req, req.seed_yaw);
  BranchOutcome o = solve_branch(g, req, f, branch);
  if (!o.ok) return o.failure.error(limits);
  if (limits) {
    const Eigen::Vector3d wrapped = o.solution.q;
    if (auto e = detail::apply_limits(o.solution.q, *limits, wrapped, kJointNames)) {
      return std::move(*e);
    }
  }
  return o.solution;
}

Expected<Arm3RIkResult> arm3r_solve_all(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                        const JointLimits3* limits) {
  return arm3r_solve_all(g, req, limits, Arm3RSolveOptions{});
}

Expected<Arm3RIkResult> arm3r_solve_all(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                        const JointLimits3* limits,
                                        const Arm3RSolveOptions& options) {
  if (auto e = validate_all(g, req, limits)) return std::move(*e);
  return solve_all_impl(g, req, limits, options.drop_out_of_limits,
                        shared_solve(g, req, req.seed_yaw));
}

namespace {
// The solution nearest `current` among `all`, moved to the 2 pi
// representatives nearest it (within `limits` when given); else the first
// limit violation seen (joint, angle), for a message built only then.
std::optional<Arm3RSolution> nearest_of(FixedList<Arm3RSolution, 4>& all,
                                        const Eigen::Vector3d& current, const JointLimits3* limits,
                                        std::optional<std::pair<int, double>>& first_violation) {
  double best_dist = std::numeric_limits<double>::infinity();
  std::optional<Arm3RSolution> best;
  for (Arm3RSolution& s : all) {
    Eigen::Vector3d q = s.q;
    if (limits) {
      if (const auto i = detail::fit_into_limits(q, *limits, current)) {
        if (!first_violation) first_violation = {{*i, q[*i]}};
        continue;
      }
    } else {
      for (int i = 0; i < 3; ++i) q[i] = current[i] + wrap_angle(q[i] - current[i]);
    }
    const double dist = (q - current).norm();
    if (dist < best_dist) {
      best_dist = dist;
      s.q = q;
      best = s;
    }
  }
  return best;
}
}  // namespace

namespace {
// A path point: the branch `current` is on, alone, when it is provably the
// nearest. Each other branch differs from it by pi in yaw (the other base
// side) or by theta -> -theta (the other sigma), so by the triangle inequality
// it lies at least D - d from `current`, where d is this branch's distance
// and D that separation: 2 d < D makes this one strictly nearest, the very
// answer of the full search. Otherwise (near a stretched or folded elbow,
// out of reach or limits, singular rates) nullopt, and the full search runs.
std::optional<Arm3RSolution> solve_tracked(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                           const Eigen::Vector3d& current,
                                           const JointLimits3* limits) {
  // Far out (a joint many turns round), `current + wrap(q - current)` rounds
  // to the precision of `current` and the branches' separations shrink: at
  // 1e3 rad that rounding is ~1e-13 rad, far inside the margin below.
  if (!(current.cwiseAbs().maxCoeff() <= 1e3)) return std::nullopt;
  const TargetFrame f = make_frame(g, req, current[0]);
  const bool front = angle_distance(f.yaw_front, current[0]) <= kPi / 2;
  const int sigma = wrap_angle(current[2]) > 0 ? -1 : +1;  // sigma = -sign(theta)
  BranchOutcome o = solve_branch(g, req, f, base_side(g, f, front), sigma);
  if (!o.ok) return std::nullopt;
  Eigen::Vector3d q = o.solution.q;
  if (limits) {
    if (detail::fit_into_limits(q, *limits, current)) return std::nullopt;
  } else {
    for (int i = 0; i < 3; ++i) q[i] = current[i] + wrap_angle(q[i] - current[i]);
  }
  const double d = (q - current).norm();
  const double theta = std::abs(o.solution.q[2]);  // wrapped: in [0, pi]
  const double separation = std::min(kPi, std::min(2 * theta, 2 * kPi - 2 * theta));
  // The other branches' angles come from their own atan2 and acos: allow
  // for their rounding, far above it and far below a path step.
  constexpr double kRoundingMargin = 1e-6;
  if (!(2 * d + kRoundingMargin < separation)) return std::nullopt;
  o.solution.q = q;
  return o.solution;
}
}  // namespace

Expected<Arm3RSolution> arm3r_solve_nearest(const Arm3RGeometry& g, const Arm3RIkRequest& req,
                                            const Eigen::Vector3d& current,
                                            const JointLimits3* limits) {
  if (auto e = validate_all(g, req, limits)) return std::move(*e);
  if (!current.allFinite()) {
    return detail::make_error(
        ErrorCode::invalid_input,
        "current configuration " + detail::describe_vector(current) + " is not finite");
  }
  if (auto tracked = solve_tracked(g, req, current, limits)) return std::move(*tracked);
  std::optional<std::pair<int, double>> first_violation;  // joint, angle
  if (req.velocity) {
    // Positions of every branch, rates of the nearest only: the rates cost as
    // much as the positions, and a path needs one branch per point. If the
    // nearest branch has no rates, the full search below says why.
    // The frame and base sides depend on the position alone: the rates pass
    // reuses them (the same numbers, computed once).
    Arm3RIkRequest positions_only = req;
    positions_only.velocity.reset();
    positions_only.acceleration.reset();
    const SharedSolve shared = shared_solve(g, positions_only, current[0]);
    auto all = solve_all_impl(g, positions_only, nullptr, false, shared);
    if (all) {
      if (auto best = nearest_of(all->solutions, current, limits, first_violation)) {
        BranchOutcome o =
            solve_branch(g, req, shared.frame, shared.side(best->branch.base), best->branch.sigma);
        if (o.ok) {
          o.solution.q = best->q;
          return o.solution;
        }
      }
    }
    first_violation.reset();
  }
  auto all = solve_all_impl(g, req, nullptr, false, shared_solve(g, req, current[0]));
  if (!all) return all.error();
  auto best = nearest_of(all->solutions, current, limits, first_violation);
  if (!best) {
    Error e = detail::limit_violation(first_violation->first, first_violation->second, *limits,
                                      kJointNames);
    e.message = "no IK branch within the joint limits: " + e.message;
    return e;
  }
  return std::move(*best);
}

}  // namespace armstack::kinematics
