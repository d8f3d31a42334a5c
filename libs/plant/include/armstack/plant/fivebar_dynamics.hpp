#pragma once
// Closed-chain rigid-body dynamics of the five-bar parallel robot (EQUATIONS.md
// section 2), reduced to its two active joints q = (theta1, theta4).
//
// Geometry and conventions as armstack/kinematics/fivebar.hpp: B1 = (+l0, 0)
// carries theta1 (proximal link l1, distal l2), B4 = (-l0, 0) carries theta4
// (proximal l4, distal l3), all angles absolute from +x, E joins the distal links,
// assembly mode kappa = +1 puts E left of the directed line P4 -> P1. SI units:
// m, kg, kg m^2, rad, rad/s, N m, m/s^2.
//
// Bodies: the four moving links are uniform slender rods (mass m_i, length l_i,
// centre at mid-length, inertia m_i l_i^2 / 12 about the centre), a point payload
// at E, and optional rotor inertias about the active joint axes (joint side; leave
// them 0 when a geared Drive already holds the rotor in its J_eq, as in
// ArmPlant).
//
// Plane: the mechanism moves in the xy plane; `gravity` is the gravitational
// acceleration vector in that plane. Default zero: the paper's robot works in a
// horizontal plane (its eq 26, V = 0). A vertically mounted robot uses (0, -9.81).
// V = -sum_b m_b gravity . c_b (zero at the origin).
//
// Passive angles: the distal angles phi2 = angle(E - P1), phi3 = angle(E - P4)
// follow from q through the closed-form position solution of the chosen assembly
// mode (the forward kinematics of fivebar.hpp), so the Lagrangian is a function of
// (q, qd) only and
//   M(q) = sum_b m_b J_cb^T J_cb + I_b J_wb^T J_wb   (+ diag(rotor inertias))
// with J_cb = d c_b / dq (2x2) and J_wb = d phi_b / dq (1x2), C from the
// Christoffel symbols of M (so Mdot - 2C is skew-symmetric) and
// gravity(q) = dV/dq = -sum_b m_b J_cb^T gravity. The Jacobians and the second
// derivatives dM/dq are exact: the closed form is evaluated once per call on
// second-order forward-mode dual numbers (no finite differences).
//
// M(q) qdd + C(q, qd) qd + gravity(q) = tau   (active joint torques, N m)
//
// Failures come back as an Error, never a crash: unreachable (the elbows are
// further apart than l2 + l3 or closer than |l2 - l3|: no assembly), singular /
// type2 (the distal links are collinear, |sin(phi3 - phi2)| = |det A| / (l2 l3) <
// type2_tolerance: the passive rates and M blow up there), invalid_input (non-finite
// q or qd; forward dynamics with a mass matrix that is not positive definite).
// The free functions never throw; they allocate only to build an error message.
//
// Limits: one assembly mode (kappa) per model; nothing here continues a motion
// through a type-2 singularity into the other mode. Unforced motions do run into
// them (a five-bar hanging under gravity swings towards the folded pose, whose
// distal links want to hang parallel). M ~ 1 / |sin|^2 near a type-2 curve, so
// type2_tolerance is also an accuracy bound for whatever integrates these terms.

#include <Eigen/Core>
#include <array>

#include "armstack/kinematics/expected.hpp"
#include "armstack/kinematics/fivebar.hpp"

namespace armstack::plant {

template <class T>
using Expected = kinematics::Expected<T>;
using kinematics::Error;

struct FiveBarInertial {
  kinematics::FiveBarGeometry geometry{0.0, 0.0, 0.0, 0.0, 0.0};  // l0 (half base), l1..l4, m
  int kappa = +1;                                                 // assembly mode, +1 or -1
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;              // kg: rods of length l1, l2, l3, l4
  double payload_kg = 0;                              // point mass at E, kg
  double rotor_inertia_1 = 0;                         // about the theta1 axis (joint side), kg m^2
  double rotor_inertia_4 = 0;                         // about the theta4 axis (joint side), kg m^2
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();  // m/s^2 in the plane; (0, -9.81) vertical
  double type2_tolerance = 1e-6;  // |sin| between the distal links below this is singular
};

// Throws std::invalid_argument naming the field unless the geometry is valid
// (FiveBarGeometry::validate), kappa is +-1, masses and inertias are finite and
// >= 0, gravity is finite and 0 < type2_tolerance < 1. Call once at setup.
void validate(const FiveBarInertial& p);

struct FiveBarDynamicsTerms {
  Eigen::Matrix2d M;                     // reduced inertia, kg m^2 (symmetric, PD with mass)
  Eigen::Matrix2d C;                     // Coriolis/centrifugal (Christoffel), N m s/rad
  Eigen::Vector2d gravity;               // dV/dq, N m
  std::array<Eigen::Matrix2d, 2> dM_dq;  // dM/dtheta1, dM/dtheta4, kg m^2/rad
  Eigen::Vector2d end_effector;          // E, m
  Eigen::Vector2d passive_angles;        // (phi2, phi3): absolute angles of the distal links
  Eigen::Vector2d passive_rates;         // their rates for qd, rad/s
  double type2_measure = 0;              // |sin(phi3 - phi2)|; 0 at a type-2 singularity
};

// All terms at (q, qd). Errors: see the header comment.
[[nodiscard]] Expected<FiveBarDynamicsTerms> fivebar_dynamics(const FiveBarInertial& p,
                                                              const Eigen::Vector2d& q,
                                                              const Eigen::Vector2d& qd);

// Energies (J): T = qd^T M qd / 2, V = -sum m_b gravity . c_b.
[[nodiscard]] Expected<double> fivebar_kinetic_energy(const FiveBarInertial& p,
                                                      const Eigen::Vector2d& q,
                                                      const Eigen::Vector2d& qd);
[[nodiscard]] Expected<double> fivebar_potential_energy(const FiveBarInertial& p,
                                                        const Eigen::Vector2d& q);

// qdd = M^-1 (tau - C qd - g) (Cholesky of the 2x2 M; invalid_input when M is not
// positive definite, e.g. every mass and rotor inertia zero).
[[nodiscard]] Expected<Eigen::Vector2d> fivebar_forward_dynamics(const FiveBarInertial& p,
                                                                 const Eigen::Vector2d& q,
                                                                 const Eigen::Vector2d& qd,
                                                                 const Eigen::Vector2d& tau);

}  // namespace armstack::plant
