#pragma once
// Rigid-body dynamics of the 3R anthropomorphic arm (EQUATIONS.md section 1),
// the load the joint drives see.
//
// Joints q = (phi10, phi20, theta): base yaw about +z from +x, absolute
// elevation of link 2 in the arm plane, relative elbow angle theta = phi30 -
// phi20. z is up, gravity acts along -z. SI units: m, kg, rad, rad/s, N m.
//
// Bodies: the base column (only its inertia about z matters), link 2 a uniform
// slender rod of length d2 and mass m2 from the shoulder O2 = (radial a1,
// height d1), link 3 a uniform slender rod of length d3 and mass m3 from the
// elbow, a point payload at the end effector. Slender rods have no inertia
// about their own axis.
//
// Lagrange: with rho(s), z(s) the radial distance and height of a point in the
// rotating arm plane, v^2 = rhodot^2 + zdot^2 + rho^2 phi10dot^2, so
//   M = [ I_zz(q)  0 ; 0  S^T A S ]            (no yaw/plane coupling)
//   I_zz = base_inertia_zz + m2 <rho^2>_2 + m3 <rho^2>_3 + m_p rho_E^2
//     <rho^2>_2 = a1^2 + a1 d2 c2 + d2^2 c2^2 / 3
//     <rho^2>_3 = R2^2 + R2 d3 c3 + d3^2 c3^2 / 3,  R2 = a1 + d2 c2,  rho_E = R2 + d3 c3
//   A (absolute angles phi20, phi30):
//     A11 = m2 d2^2/3 + (m3 + m_p) d2^2,  A22 = m3 d3^2/3 + m_p d3^2,
//     A12 = (m3/2 + m_p) d2 d3 cos(theta),  S = [1 0; 1 1]
//   V = g [ m2 (d1 + d2 s2/2) + m3 (d1 + d2 s2 + d3 s3/2) + m_p (d1 + d2 s2 + d3 s3) ]
// with c2 = cos phi20, s2 = sin phi20, c3 = cos(phi20 + theta), s3 = sin(phi20 + theta).
// C from the Christoffel symbols of M, so Mdot - 2C is skew-symmetric, and
// gravity = dV/dq.
//
// M is singular only when base_inertia_zz = 0 and the whole arm lies on the z
// axis (I_zz = 0); the free functions never throw or allocate.

#include <Eigen/Dense>

namespace armstack::plant {

struct Arm3RInertial {
  double d1 = 0, d2 = 0, d3 = 0;  // m: shoulder height, upper arm, forearm
  double m2 = 0, m3 = 0;          // link masses, kg, uniform slender rods
  double payload_kg = 0;          // point mass at the end effector, kg
  double base_inertia_zz = 0;     // base column inertia about z, kg m^2
  double g = 9.81;                // gravity, m/s^2, along -z
  double a1 = 0;                  // radial shoulder offset, m (EQUATIONS.md section 1)
};

struct Arm3RDynamicsTerms {
  Eigen::Matrix3d M;        // joint-space inertia, kg m^2
  Eigen::Matrix3d C;        // Coriolis/centrifugal matrix (Christoffel), N m s/rad
  Eigen::Vector3d gravity;  // g(q) = dV/dq, N m
};

// Throws std::invalid_argument naming the field unless lengths are > 0 (d1 >=
// 0), masses, inertia and g are >= 0 and everything is finite. Call once at
// setup; arm3r_dynamics itself does not check.
void validate(const Arm3RInertial& p);

// M(q) qdd + C(q, qd) qd + g(q) = tau (joint side, N m).
Arm3RDynamicsTerms arm3r_dynamics(const Arm3RInertial& p, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd);

// dM/dq(1) (phi20) and dM/dq(2) (theta), 0-based; dM/dq(0) = 0 (nothing depends on
// the yaw).
void arm3r_mass_matrix_derivatives(const Arm3RInertial& p, const Eigen::Vector3d& q,
                                   Eigen::Matrix3d& dm_dq1, Eigen::Matrix3d& dm_dq2);

// Energies (J): V is zero at height 0.
double arm3r_kinetic_energy(const Arm3RInertial& p, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd);
double arm3r_potential_energy(const Arm3RInertial& p, const Eigen::Vector3d& q);

// qdd = M^-1 (tau - C qd - g) (LDLT of the 3x3 M; no allocation).
Eigen::Vector3d arm3r_forward_dynamics(const Arm3RInertial& p, const Eigen::Vector3d& q,
                                       const Eigen::Vector3d& qd, const Eigen::Vector3d& tau);

}  // namespace armstack::plant
