#include "armstack/plant/arm3r_dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armstack::plant {
namespace {

void require(bool ok, const char* field, const char* rule, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string("Arm3RInertial.") + field + " must be " + rule +
                                " (got " + std::to_string(value) + ")");
  }
}

struct Trig {
  double c2, s2, c3, s3, ct, st;
};

Trig trig(const Eigen::Vector3d& q) {
  const double phi30 = q(1) + q(2);
  return {std::cos(q(1)),  std::sin(q(1)), std::cos(phi30),
          std::sin(phi30), std::cos(q(2)), std::sin(q(2))};
}

// Planar block coefficients (absolute angles), see the header.
struct Planar {
  double a11, a22, a12_amp;  // A12 = a12_amp * cos(theta)
};

Planar planar(const Arm3RInertial& p) {
  return {p.m2 * p.d2 * p.d2 / 3.0 + (p.m3 + p.payload_kg) * p.d2 * p.d2,
          p.m3 * p.d3 * p.d3 / 3.0 + p.payload_kg * p.d3 * p.d3,
          (0.5 * p.m3 + p.payload_kg) * p.d2 * p.d3};
}

Eigen::Matrix3d mass_matrix(const Arm3RInertial& p, const Trig& t) {
  const double r2 = p.a1 + p.d2 * t.c2;
  const double rho_e = r2 + p.d3 * t.c3;
  const double izz = p.base_inertia_zz +
                     p.m2 * (p.a1 * p.a1 + p.a1 * p.d2 * t.c2 + p.d2 * p.d2 * t.c2 * t.c2 / 3.0) +
                     p.m3 * (r2 * r2 + r2 * p.d3 * t.c3 + p.d3 * p.d3 * t.c3 * t.c3 / 3.0) +
                     p.payload_kg * rho_e * rho_e;
  const Planar a = planar(p);
  const double a12 = a.a12_amp * t.ct;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 0) = izz;
  m(1, 1) = a.a11 + 2.0 * a12 + a.a22;
  m(1, 2) = m(2, 1) = a12 + a.a22;
  m(2, 2) = a.a22;
  return m;
}

// dM/dphi20 and dM/dtheta.
void mass_matrix_derivatives(const Arm3RInertial& p, const Trig& t, Eigen::Matrix3d& dm1,
                             Eigen::Matrix3d& dm2) {
  const double r2 = p.a1 + p.d2 * t.c2;
  const double rho_e = r2 + p.d3 * t.c3;
  // Partial derivatives of I_zz with respect to c2 and c3 (R2 depends on c2).
  const double di_dc2 = p.m2 * (p.a1 * p.d2 + 2.0 * p.d2 * p.d2 * t.c2 / 3.0) +
                        p.m3 * (2.0 * r2 * p.d2 + p.d2 * p.d3 * t.c3) +
                        2.0 * p.payload_kg * rho_e * p.d2;
  const double di_dc3 =
      p.m3 * (r2 * p.d3 + 2.0 * p.d3 * p.d3 * t.c3 / 3.0) + 2.0 * p.payload_kg * rho_e * p.d3;
  const double da12 = -planar(p).a12_amp * t.st;  // dA12/dtheta
  dm1.setZero();
  dm2.setZero();
  dm1(0, 0) = -t.s2 * di_dc2 - t.s3 * di_dc3;
  dm2(0, 0) = -t.s3 * di_dc3;
  dm2(1, 1) = 2.0 * da12;
  dm2(1, 2) = dm2(2, 1) = da12;
}

}  // namespace

void validate(const Arm3RInertial& p) {
  const auto finite = [](double v) { return std::isfinite(v); };
  require(finite(p.d1) && p.d1 >= 0.0, "d1", "finite and >= 0 m", p.d1);
  require(finite(p.d2) && p.d2 > 0.0, "d2", "finite and > 0 m", p.d2);
  require(finite(p.d3) && p.d3 > 0.0, "d3", "finite and > 0 m", p.d3);
  require(finite(p.m2) && p.m2 >= 0.0, "m2", "finite and >= 0 kg", p.m2);
  require(finite(p.m3) && p.m3 >= 0.0, "m3", "finite and >= 0 kg", p.m3);
  require(finite(p.payload_kg) && p.payload_kg >= 0.0, "payload_kg", "finite and >= 0 kg",
          p.payload_kg);
  require(finite(p.base_inertia_zz) && p.base_inertia_zz >= 0.0, "base_inertia_zz",
          "finite and >= 0 kg m^2", p.base_inertia_zz);
  require(finite(p.g) && p.g >= 0.0, "g", "finite and >= 0 m/s^2", p.g);
  require(finite(p.a1), "a1", "finite", p.a1);
}

void arm3r_mass_matrix_derivatives(const Arm3RInertial& p, const Eigen::Vector3d& q,
                                   Eigen::Matrix3d& dm_dq1, Eigen::Matrix3d& dm_dq2) {
  mass_matrix_derivatives(p, trig(q), dm_dq1, dm_dq2);
}

Arm3RDynamicsTerms arm3r_dynamics(const Arm3RInertial& p, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd) {
  const Trig t = trig(q);
  Arm3RDynamicsTerms out;
  out.M = mass_matrix(p, t);

  // Christoffel: C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k.
  Eigen::Matrix3d dm[3];
  dm[0].setZero();
  mass_matrix_derivatives(p, t, dm[1], dm[2]);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double c = 0.0;
      for (int k = 0; k < 3; ++k) {
        c += 0.5 * (dm[k](i, j) + dm[j](i, k) - dm[i](j, k)) * qd(k);
      }
      out.C(i, j) = c;
    }
  }

  const double w3 = (0.5 * p.m3 + p.payload_kg) * p.d3 * t.c3;
  out.gravity(0) = 0.0;
  out.gravity(1) = p.g * ((0.5 * p.m2 + p.m3 + p.payload_kg) * p.d2 * t.c2 + w3);
  out.gravity(2) = p.g * w3;
  return out;
}

double arm3r_kinetic_energy(const Arm3RInertial& p, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd) {
  return 0.5 * qd.dot(mass_matrix(p, trig(q)) * qd);
}

double arm3r_potential_energy(const Arm3RInertial& p, const Eigen::Vector3d& q) {
  const Trig t = trig(q);
  const double z2 = p.d1 + 0.5 * p.d2 * t.s2;
  const double elbow = p.d1 + p.d2 * t.s2;
  const double z3 = elbow + 0.5 * p.d3 * t.s3;
  const double ze = elbow + p.d3 * t.s3;
  return p.g * (p.m2 * z2 + p.m3 * z3 + p.payload_kg * ze);
}

Eigen::Vector3d arm3r_forward_dynamics(const Arm3RInertial& p, const Eigen::Vector3d& q,
                                       const Eigen::Vector3d& qd, const Eigen::Vector3d& tau) {
  const Arm3RDynamicsTerms d = arm3r_dynamics(p, q, qd);
  const Eigen::Vector3d rhs = tau - d.C * qd - d.gravity;
  return d.M.ldlt().solve(rhs);
}

}  // namespace armstack::plant
