// The flexible manipulator as an Euler-Bernoulli cantilever (thesis section 3.5,
// eq. 3.51-3.102; parameters of Table 5.1).
//
//   mode shapes      Phi_i(x) = sin(b x) - sinh(b x) - C (cos(b x) - cosh(b x))   (eq. 3.64)
//                    with b L the roots of 1 + cos(bL) cosh(bL) = 0 (1.8751, 4.6941, ...)
//   Rayleigh         f_n = c_R / (2 pi L^2) sqrt(EI / (rho A)), c_R = pi^2 / (4 sqrt(3 - 8/pi))
//                    (= 3.664, eq. 3.95-3.98, quarter-cosine shape of eq. 3.84)
//   effective mass   m_e = k / w_n^2 = (3 / c_R^2) m_b  (= 0.2235 m_b, eq. 3.99-3.100)
//   with payload     f_n = 1/(2 pi) sqrt(3 EI / ((c_e m_b + m_p) L^3))          (eq. 3.102)
//   free response    w(t) = A exp(-zeta w_n t) sin(w_d t + phi)                  (eq. 3.75-3.80)
//   static tip load  w = P L^3 / (3 EI)                                          (eq. 3.51)
//
// Thesis corrections: eq. 3.65 prints C = -(sin bL + sinh bL)/(cos bL + cosh bL); the
// boundary condition Phi''(L) = 0 it comes from gives the opposite sign, used here (a test
// checks the boundary conditions). Eq. 3.76 prints the amplitude over w_d^2; it is over
// w_d (as Appendix D.12 computes it). Table 5.1 prints I in kg m^2; it is m^4, and
// b h^3 / 12 = 2.1234e-12 m^4 agrees with its value. Its stiffness 9.5376 N/m does not
// follow from eq. 3.81 with its own E, I and L (3 EI / L^3 = 8.13 N/m); the model
// computes k from E, I and L.
#pragma once

#include <vector>

#include "tipcast/models/constant_bounds.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

/// D.12's beam mass, kg: the mass its frequency table adds the payload to (Table 5.1's
/// beam is 107.1 g). Every user of "the beam's 107 g" takes it from here.
inline constexpr double kD12BeamMass = 0.107;

/// The tip payload m_p (eq. 3.101), a part of BeamParams of its own so that a node can
/// declare the payload without the beam's other constants (model.platform does).
struct TipPayload {
  double payload = 0.0;  ///< m_p, kg at the tip

  /// `payload`, kg.
  static void describe(FieldList<TipPayload>& f);
  /// The same description for a struct that holds the payload deeper (MflmParams::beam):
  /// `path` is what FieldList::field takes before the name.
  template <class S, class... Path>
  static ParamBuilder describe_payload(FieldList<S>& f, Path... path);
};

/// The beam's constants (Table 5.1) and the tip payload. describe() lists the six beam
/// constants (beam_width, ..., beam_damping); the payload is TipPayload's.
struct BeamParams : TipPayload {
  double youngs_modulus = 190e9;  ///< E, Pa (Table 5.1)
  double width = 0.0288;          ///< b, m
  double thickness = 0.00096;     ///< h, m (vibration is across the thickness)
  double length = 0.53;           ///< L, m
  double density = 7308.864;      ///< rho, kg/m^3
  double damping = 0.024;         ///< D, N s/m (Table 5.1; zeta by eq. 3.80)

  /// youngs_modulus, beam_width, beam_thickness, beam_length, density, beam_damping.
  static void describe(FieldList<BeamParams>& f);

  double area() const { return width * thickness; }
  double second_moment() const { return width * thickness * thickness * thickness / 12.0; }
  double flexural_rigidity() const { return youngs_modulus * second_moment(); }
  double mass() const { return density * area() * length; }
  /// k_stiff = 3 EI / L^3 (eq. 3.81).
  double stiffness() const { return 3.0 * flexural_rigidity() / (length * length * length); }
};

/// c_R of eq. 3.98 (3.664), from the quarter-cosine Rayleigh shape.
double rayleigh_coefficient();
/// c_e of eq. 3.100 (0.2235) = 3 / c_R^2.
double effective_mass_coefficient();

/// Rayleigh estimate of the first natural frequency without payload, Hz (eq. 3.98).
double rayleigh_frequency_hz(const BeamParams& p);
/// First natural frequency with the payload, Hz (eq. 3.102).
double natural_frequency_hz(const BeamParams& p);
/// Effective tip mass c_e m_b + m_p, kg (eq. 3.101).
double effective_tip_mass(const BeamParams& p);
/// Payload that gives natural frequency f_hz by eq. 3.102 (can be negative when f_hz is
/// above the bare beam's frequency: the caller decides what that means).
double payload_from_frequency(const BeamParams& p, double f_hz);
/// Damping ratio zeta = D / (2 sqrt(k m)), with m the effective tip mass (eq. 3.80).
double damping_ratio(const BeamParams& p);
/// Tip deflection under a static tip force, m (eq. 3.51).
double static_tip_deflection(const BeamParams& p, double force);

/// Coefficients of the beam's equation of motion on the platform (eq. 3.128):
///   M w'' + D w' + K w = m a
/// M = rho A L (6 pi - 16) / (4 pi) + m_p (eq. 3.121), K = E I pi^4 / (32 L^3) (eq. 3.123),
/// m = m_p + rho A L (eq. 3.128).
struct BeamEquation {
  double modal_mass, stiffness, forcing_mass, damping;
};
BeamEquation beam_equation(const BeamParams& p);

/// Eq. 3.128 alone: the tip deflection driven by a measured base acceleration, held
/// constant over each step and advanced exactly (matrix exponential).
class BeamDynamics {
 public:
  explicit BeamDynamics(const BeamParams& p);
  void advance(double base_accel, double h);
  double deflection() const { return w_; }
  double rate() const { return w_dot_; }
  void reset(double w = 0.0, double w_dot = 0.0) {
    w_ = w;
    w_dot_ = w_dot;
  }
  const BeamEquation& equation() const { return eq_; }

 private:
  BeamEquation eq_;
  double w_ = 0.0, w_dot_ = 0.0;
  double cached_h_ = -1.0;
  double ad_[2][2] = {{1, 0}, {0, 1}}, bd_[2] = {0, 0};
};

/// D.12's table: beam + payload masses (kg) and the first mode's natural frequency at
/// each (rad/s). The rig's frequency calibration starts from the same table.
inline constexpr double kD12TableMass[] = {kD12BeamMass, 0.117, 0.127, 0.137, 0.147, 0.157, 0.167};
inline constexpr double kD12TableOmega[] = {16.0719862410149994, 14.16, 12.8715, 11.789484150148837,
                                            10.98, 10.26975310155627, 9.6843890106713};

/// D.12's first-mode natural frequency for beam + payload mass, rad/s (1/w^2 linear in
/// mass between its points, extrapolated from the end segments).
double d12_natural_frequency(double total_mass);
/// The masses D.12's table covers (beam 0.107 kg with payloads 0 to 60 g), kg; outside,
/// d12_natural_frequency extrapolates.
inline constexpr double kD12LightestMass = kD12TableMass[0], kD12HeaviestMass = kD12TableMass[6];

/// The first n roots b_i L of the cantilever's characteristic equation; with a tip mass
/// ratio r = m_p / m_b, of 1 + cos cosh + r bL (cos sinh - sin cosh) = 0.
std::vector<double> cantilever_roots(int n, double tip_mass_ratio = 0.0);
/// Exact first natural frequency of the Euler-Bernoulli cantilever with a tip mass, Hz.
double exact_first_mode_hz(const BeamParams& p);

/// Mode shape i (1-based) of the cantilever without tip mass, eq. 3.64 with the sign of
/// C corrected; derivatives with respect to x.
class ModeShape {
 public:
  ModeShape(int mode, double length);
  double beta() const { return beta_; }
  double value(double x) const;
  double d1(double x) const;
  double d2(double x) const;
  double d3(double x) const;

 private:
  double beta_, c_;
};

/// The damped free response of eq. 3.75 from tip initial conditions w(0), w'(0).
class FreeResponse {
 public:
  FreeResponse(double omega_n, double zeta, double w0, double v0);
  double value(double t) const;
  double rate(double t) const;
  double amplitude() const { return amplitude_; }
  double phase() const { return phase_; }
  double damped_frequency() const { return omega_d_; }

 private:
  double omega_n_, zeta_, omega_d_, amplitude_, phase_;
};

// ---------------------------------------------------------------------------------

template <class S, class... Path>
ParamBuilder TipPayload::describe_payload(FieldList<S>& f, Path... path) {
  return f.field(path..., "payload", "tip payload m_p (eq. 3.101)").unit("kg").range(bounds::kPayload.min, bounds::kPayload.max);
}

}  // namespace tipcast::models
