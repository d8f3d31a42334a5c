// Five-bar closed-chain dynamics reduced to the active joints; see
// fivebar_dynamics.hpp for the model and conventions.

#include "armstack/plant/fivebar_dynamics.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "dual.hpp"

namespace armstack::plant {
namespace {

using kinematics::ErrorCode;
using kinematics::FiveBarGeometry;
using kinematics::Singularity;

void require(bool ok, const char* field, const char* rule, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string("FiveBarInertial.") + field + " must be " + rule +
                                " (got " + std::to_string(value) + ")");
  }
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

template <class T>
struct Point {
  T x, y;
};

// Centres of mass and absolute angles of the moving bodies as functions of the
// active angles, index 0..3 = links l1, l2, l3, l4, centre 4 = E. The closed form
// is fivebar_forward's (same formulas, same branch), written once for any scalar
// so that it runs on doubles and on dual numbers. Precondition: the assembly
// exists and is not type-2 singular (c > 0, h > 0), checked on doubles first.
template <class T>
struct Bodies {
  Point<T> centre[5];
  T angle[4];
};

template <class T>
Bodies<T> bodies(const FiveBarGeometry& g, const T& t1, const T& t4, double kappa) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T c1 = cos(t1), s1 = sin(t1), c4 = cos(t4), s4 = sin(t4);
  const Point<T> p1{g.l0 + g.l1 * c1, g.l1 * s1};
  const Point<T> p4{-g.l0 + g.l4 * c4, g.l4 * s4};
  const T dx = p1.x - p4.x, dy = p1.y - p4.y;
  const T c2 = dx * dx + dy * dy;
  const T c = sqrt(c2);
  const T ux = dx / c, uy = dy / c;
  const T a = (g.l3 * g.l3 - g.l2 * g.l2 + c2) / (2.0 * c);
  const T h = sqrt(g.l3 * g.l3 - a * a);
  const Point<T> e{p4.x + a * ux - kappa * h * uy, p4.y + a * uy + kappa * h * ux};
  Bodies<T> b;
  b.centre[0] = {g.l0 + 0.5 * g.l1 * c1, 0.5 * g.l1 * s1};
  b.centre[1] = {0.5 * (p1.x + e.x), 0.5 * (p1.y + e.y)};
  b.centre[2] = {0.5 * (p4.x + e.x), 0.5 * (p4.y + e.y)};
  b.centre[3] = {-g.l0 + 0.5 * g.l4 * c4, 0.5 * g.l4 * s4};
  b.centre[4] = e;
  b.angle[0] = t1;
  b.angle[1] = atan2(e.y - p1.y, e.x - p1.x);
  b.angle[2] = atan2(e.y - p4.y, e.x - p4.x);
  b.angle[3] = t4;
  return b;
}

struct Massive {
  double mass[5];     // links 1..4, payload
  double inertia[4];  // about the link centres
};

Massive massive(const FiveBarInertial& p) {
  const FiveBarGeometry& g = p.geometry;
  return {{p.m1, p.m2, p.m3, p.m4, p.payload_kg},
          {p.m1 * g.l1 * g.l1 / 12.0, p.m2 * g.l2 * g.l2 / 12.0, p.m3 * g.l3 * g.l3 / 12.0,
           p.m4 * g.l4 * g.l4 / 12.0}};
}

Error make_error(ErrorCode code, std::string message, Singularity singularity = Singularity::none) {
  Error e{code, std::move(message)};
  e.singularity = singularity;
  return e;
}

// Existence and type-2 check on doubles (the dual evaluation assumes both).
std::optional<Error> check_assembly(const FiveBarInertial& p, const Eigen::Vector2d& q,
                                    double* measure) {
  auto fk = kinematics::fivebar_forward(p.geometry, q, p.kappa);
  if (!fk) {
    Error e = fk.error();
    e.message = "five-bar dynamics: " + e.message;
    return e;
  }
  const Eigen::Matrix2d P = kinematics::fivebar_elbows(p.geometry, q);
  const Eigen::Vector2d r1 = fk->xy - P.col(0), r4 = fk->xy - P.col(1);
  const double s = std::abs(r1.x() * r4.y() - r1.y() * r4.x()) / (p.geometry.l2 * p.geometry.l3);
  *measure = s;
  if (!(s >= p.type2_tolerance)) {
    return make_error(ErrorCode::singular,
                      "five-bar dynamics: type-2 singularity at q = (" + num(q.x()) + ", " +
                          num(q.y()) + ") rad: the distal links are collinear (|sin| = " + num(s) +
                          " < " + num(p.type2_tolerance) +
                          "), the passive rates and the inertia are unbounded",
                      Singularity::type2);
  }
  return std::nullopt;
}

}  // namespace

void validate(const FiveBarInertial& p) {
  if (auto e = kinematics::fivebar_check_geometry(p.geometry)) {
    throw std::invalid_argument("FiveBarInertial.geometry: " + e->message);
  }
  const auto finite = [](double v) { return std::isfinite(v); };
  require(p.kappa == 1 || p.kappa == -1, "kappa", "+1 or -1", p.kappa);
  require(finite(p.m1) && p.m1 >= 0.0, "m1", "finite and >= 0 kg", p.m1);
  require(finite(p.m2) && p.m2 >= 0.0, "m2", "finite and >= 0 kg", p.m2);
  require(finite(p.m3) && p.m3 >= 0.0, "m3", "finite and >= 0 kg", p.m3);
  require(finite(p.m4) && p.m4 >= 0.0, "m4", "finite and >= 0 kg", p.m4);
  require(finite(p.payload_kg) && p.payload_kg >= 0.0, "payload_kg", "finite and >= 0 kg",
          p.payload_kg);
  require(finite(p.rotor_inertia_1) && p.rotor_inertia_1 >= 0.0, "rotor_inertia_1",
          "finite and >= 0 kg m^2", p.rotor_inertia_1);
  require(finite(p.rotor_inertia_4) && p.rotor_inertia_4 >= 0.0, "rotor_inertia_4",
          "finite and >= 0 kg m^2", p.rotor_inertia_4);
  require(finite(p.gravity.x()), "gravity.x", "finite", p.gravity.x());
  require(finite(p.gravity.y()), "gravity.y", "finite", p.gravity.y());
  require(p.type2_tolerance > 0.0 && p.type2_tolerance < 1.0, "type2_tolerance", "in (0, 1)",
          p.type2_tolerance);
}

Expected<FiveBarDynamicsTerms> fivebar_dynamics(const FiveBarInertial& p, const Eigen::Vector2d& q,
                                                const Eigen::Vector2d& qd) {
  if (!qd.allFinite()) {
    return make_error(ErrorCode::invalid_input, "five-bar dynamics: joint rates are not finite");
  }
  FiveBarDynamicsTerms out;
  if (auto e = check_assembly(p, q, &out.type2_measure)) return std::move(*e);

  using Jet = detail::Jet2<2>;
  const Bodies<Jet> b = bodies(p.geometry, detail::variable2<2>(q(0), 0),
                               detail::variable2<2>(q(1), 1), static_cast<double>(p.kappa));
  const Massive w = massive(p);

  out.M.setZero();
  out.dM_dq[0].setZero();
  out.dM_dq[1].setZero();
  out.gravity.setZero();
  for (int i = 0; i < 5; ++i) {
    // Jc(r, k) = d c_r / dq_k; H[k](r, j) = d2 c_r / dq_j dq_k.
    const Jet* c[2] = {&b.centre[i].x, &b.centre[i].y};
    Eigen::Matrix2d jc;
    Eigen::Matrix2d hc[2];
    for (int r = 0; r < 2; ++r) {
      for (int k = 0; k < 2; ++k) {
        jc(r, k) = c[r]->d[k].v;
        for (int j = 0; j < 2; ++j) hc[k](r, j) = c[r]->d[j].d[k];
      }
    }
    out.M += w.mass[i] * jc.transpose() * jc;
    for (int k = 0; k < 2; ++k) {
      out.dM_dq[k] += w.mass[i] * (hc[k].transpose() * jc + jc.transpose() * hc[k]);
    }
    out.gravity -= w.mass[i] * jc.transpose() * p.gravity;
    if (i == 4) continue;  // the payload is a point
    const Jet& a = b.angle[i];
    const Eigen::RowVector2d jw(a.d[0].v, a.d[1].v);
    out.M += w.inertia[i] * jw.transpose() * jw;
    for (int k = 0; k < 2; ++k) {
      const Eigen::RowVector2d hw(a.d[0].d[k], a.d[1].d[k]);
      out.dM_dq[k] += w.inertia[i] * (hw.transpose() * jw + jw.transpose() * hw);
    }
    if (i == 1 || i == 2) out.passive_rates(i - 1) = jw * qd;
  }
  out.M(0, 0) += p.rotor_inertia_1;
  out.M(1, 1) += p.rotor_inertia_4;
  // Exact symmetry (the sums above agree only up to rounding).
  out.M(1, 0) = out.M(0, 1);
  for (auto& d : out.dM_dq) d(1, 0) = d(0, 1);

  // Christoffel: C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k.
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      double s = 0.0;
      for (int k = 0; k < 2; ++k) {
        s += 0.5 * (out.dM_dq[k](i, j) + out.dM_dq[j](i, k) - out.dM_dq[i](j, k)) * qd(k);
      }
      out.C(i, j) = s;
    }
  }
  out.end_effector = {b.centre[4].x.v.v, b.centre[4].y.v.v};
  out.passive_angles = {b.angle[1].v.v, b.angle[2].v.v};
  return out;
}

Expected<double> fivebar_kinetic_energy(const FiveBarInertial& p, const Eigen::Vector2d& q,
                                        const Eigen::Vector2d& qd) {
  auto d = fivebar_dynamics(p, q, qd);
  if (!d) return d.error();
  return 0.5 * qd.dot(d->M * qd);
}

Expected<double> fivebar_potential_energy(const FiveBarInertial& p, const Eigen::Vector2d& q) {
  double measure = 0.0;
  if (auto e = check_assembly(p, q, &measure)) return std::move(*e);
  const Bodies<double> b = bodies(p.geometry, q(0), q(1), static_cast<double>(p.kappa));
  const Massive w = massive(p);
  double v = 0.0;
  for (int i = 0; i < 5; ++i) {
    v -= w.mass[i] * (p.gravity.x() * b.centre[i].x + p.gravity.y() * b.centre[i].y);
  }
  return v;
}

Expected<Eigen::Vector2d> fivebar_forward_dynamics(const FiveBarInertial& p,
                                                   const Eigen::Vector2d& q,
                                                   const Eigen::Vector2d& qd,
                                                   const Eigen::Vector2d& tau) {
  if (!tau.allFinite()) {
    return make_error(ErrorCode::invalid_input, "five-bar dynamics: joint torques are not finite");
  }
  auto d = fivebar_dynamics(p, q, qd);
  if (!d) return d.error();
  const Eigen::LLT<Eigen::Matrix2d> llt(d->M);
  if (llt.info() != Eigen::Success) {
    return make_error(ErrorCode::invalid_input,
                      "five-bar dynamics: the mass matrix is not positive definite (every mass "
                      "and rotor inertia zero?)");
  }
  return Eigen::Vector2d(llt.solve(tau - d->C * qd - d->gravity));
}

}  // namespace armstack::plant
