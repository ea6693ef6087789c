// The rig's beam: assumed modes of a clamped-free Euler-Bernoulli cantilever carrying a
// tip mass, on a base that translates along the vibration direction.
//
// The deflection in the direction of travel is u(s, t) = sum_i phi_i(s) q_i(t) with the
// clamped-free shapes phi_i(s) = cosh(b s) - cos(b s) - sigma (sinh(b s) - sin(b s)),
// 1 + cos(b L) cosh(b L) = 0. With the base position x the kinetic energy is
//   T = 1/2 int rho A (x' + u')^2 ds + 1/2 m_t (x' + u'(L))^2,
// so (Lagrange) the beam obeys  M q'' + C q' + dV/dq = -P x''  and the base feels the
// reaction P' q'' (M_ij = rho A int phi_i phi_j + m_t phi_i(L) phi_j(L),
// P_i = rho A int phi_i + m_t phi_i(L), K_ij = EI int phi_i'' phi_j''). The integrals are
// computed by Simpson's rule; C is modal damping built from the clamped-base modes.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "tipcast/rig/rig_params.hpp"

namespace tipcast::rig {

using ModeMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxModes, kMaxModes>;
using ModeVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxModes, 1>;

/// Roots b_i L of 1 + cos cosh = 0 (1.8751, 4.6941, 7.8548, 10.9955, ...).
std::vector<double> clamped_free_roots(int n);

struct BeamModel {
  int n = 0;
  ModeMatrix mass, stiffness, damping;  ///< M, K (calibrated), C
  ModeVector coupling;                  ///< P
  ModeVector tip;                       ///< phi_i(L): u_tip = tip . q
  ModeVector tip_slope;                 ///< phi_i'(L): the tip's tilt du/ds = tip_slope . q, rad
  std::vector<double> omega;            ///< clamped-base natural frequencies (linear), rad/s
  double stiffness_scale = 1.0;         ///< factor applied to EI by the calibration
  double target_omega = 0.0;            ///< first-mode frequency at the calibration amplitude (0: none)
  double softening = 0.0;               ///< d
  double x_ref = 1.0;                   ///< q' K q of mode 1 at the softening amplitude
  double x_per_tip2 = 1.0;              ///< q' K q of mode 1 per squared tip deflection

  /// dV/dq for the softening potential.
  ModeVector restoring(const ModeVector& q) const {
    const ModeVector kq = stiffness * q;
    const double x = q.dot(kq);
    return kq * ((1.0 - softening) + softening / (1.0 + x / x_ref));
  }
};

/// Ratio of the squared first-mode frequency at tip amplitude `a` to the linear one, by
/// harmonic balance of the softening force (single-mode motion).
double softening_frequency_ratio2(double softening, double softening_amplitude, double a);

/// D.12's natural frequency for beam + payload mass `mass`, rad/s: 1/w^2 linear in mass
/// between table points, extrapolated from the end segments. 0 if the table is empty.
double table_frequency(const std::vector<double>& table_mass, const std::vector<double>& table_omega, double mass);

/// Builds the beam for the given parameters (payload included). With `stiffness_scale` 0 it
/// is calibrated: to first_mode_frequency when set, else to the table when not empty. A
/// positive `stiffness_scale` is applied to EI as it is, no calibration (target_omega 0): the
/// rig keeps the EI first_mode_frequency gave when a payload changes mid-run.
BeamModel build_beam(const RigParams& p, double stiffness_scale = 0.0);

}  // namespace tipcast::rig
