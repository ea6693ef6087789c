#include "tipcast/models/beam.hpp"

#include <cmath>

#include "tipcast/models/linear_system.hpp"
#include <numbers>
#include <stdexcept>

namespace tipcast::models {

namespace {
constexpr double kPi = std::numbers::pi;

/// Characteristic function divided by cosh(x) so it stays finite for large x.
double characteristic(double x, double r) {
  return 1.0 / std::cosh(x) + std::cos(x) + r * x * (std::cos(x) * std::tanh(x) - std::sin(x));
}
}  // namespace

void TipPayload::describe(FieldList<TipPayload>& f) { describe_payload(f, &TipPayload::payload); }

void BeamParams::describe(FieldList<BeamParams>& f) {
  using namespace bounds;
  f.field(&BeamParams::youngs_modulus, "youngs_modulus", "Young's modulus E (Table 5.1)")
      .unit("Pa")
      .range(kYoungsModulus.min, kYoungsModulus.max);
  f.field(&BeamParams::width, "beam_width", "beam width b (28.8 mm)").unit("m").range(kBeamWidth.min, kBeamWidth.max);
  f.field(&BeamParams::thickness, "beam_thickness", "beam thickness h (0.96 mm); I = b h^3 / 12")
      .unit("m")
      .range(kBeamThickness.min, kBeamThickness.max);
  f.field(&BeamParams::length, "beam_length", "beam length L (53 cm)").unit("m").range(kBeamLength.min, kBeamLength.max);
  f.field(&BeamParams::density, "density", "beam density rho (Table 5.1)")
      .unit("kg/m^3")
      .range(kBeamDensity.min, kBeamDensity.max);
  f.field(&BeamParams::damping, "beam_damping", "damping coefficient D (Table 5.1; zeta by eq. 3.80)").unit("N s/m").range(0, 1e3);
}

double rayleigh_coefficient() { return kPi * kPi / (4.0 * std::sqrt(3.0 - 8.0 / kPi)); }

double effective_mass_coefficient() {
  const double c = rayleigh_coefficient();
  return 3.0 / (c * c);
}

double rayleigh_frequency_hz(const BeamParams& p) {
  return rayleigh_coefficient() / (2.0 * kPi * p.length * p.length) *
         std::sqrt(p.flexural_rigidity() / (p.density * p.area()));
}

double effective_tip_mass(const BeamParams& p) { return effective_mass_coefficient() * p.mass() + p.payload; }

double natural_frequency_hz(const BeamParams& p) {
  return std::sqrt(p.stiffness() / effective_tip_mass(p)) / (2.0 * kPi);
}

double payload_from_frequency(const BeamParams& p, double f_hz) {
  if (!(f_hz > 0.0)) throw std::invalid_argument("payload_from_frequency: frequency must be positive");
  const double w = 2.0 * kPi * f_hz;
  return p.stiffness() / (w * w) - effective_mass_coefficient() * p.mass();
}

double damping_ratio(const BeamParams& p) { return p.damping / (2.0 * std::sqrt(p.stiffness() * effective_tip_mass(p))); }

double static_tip_deflection(const BeamParams& p, double force) { return force / p.stiffness(); }

BeamEquation beam_equation(const BeamParams& p) {
  BeamEquation e;
  const double beam_mass = p.mass();
  e.modal_mass = beam_mass * (6.0 * kPi - 16.0) / (4.0 * kPi) + p.payload;
  e.stiffness = p.flexural_rigidity() * kPi * kPi * kPi * kPi / (32.0 * p.length * p.length * p.length);
  e.forcing_mass = p.payload + beam_mass;
  e.damping = p.damping;
  return e;
}

BeamDynamics::BeamDynamics(const BeamParams& p) : eq_(beam_equation(p)) {
  if (!(eq_.modal_mass > 0.0) || !(eq_.stiffness > 0.0)) throw std::invalid_argument("BeamDynamics: bad beam constants");
}

void BeamDynamics::advance(double base_accel, double h) {
  if (!(h >= 0.0) || !std::isfinite(h)) throw std::invalid_argument("BeamDynamics::advance: bad step length");
  if (h == 0.0) return;
  if (h != cached_h_) {
    Eigen::MatrixXd A(2, 2), B(2, 1);
    A << 0.0, 1.0, -eq_.stiffness / eq_.modal_mass, -eq_.damping / eq_.modal_mass;
    B << 0.0, eq_.forcing_mass / eq_.modal_mass;
    const DiscreteStep s = discretize_zoh(A, B, h);
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) ad_[r][c] = s.Ad(r, c);
      bd_[r] = s.Bd(r, 0);
    }
    cached_h_ = h;
  }
  const double w = ad_[0][0] * w_ + ad_[0][1] * w_dot_ + bd_[0] * base_accel;
  const double v = ad_[1][0] * w_ + ad_[1][1] * w_dot_ + bd_[1] * base_accel;
  w_ = w;
  w_dot_ = v;
}

double d12_natural_frequency(double mass) {
  const auto& m = kD12TableMass;
  const auto& w = kD12TableOmega;
  std::size_t k = 0;
  while (k + 2 < 7 && mass > m[k + 1]) ++k;
  const double y0 = 1.0 / (w[k] * w[k]), y1 = 1.0 / (w[k + 1] * w[k + 1]);
  const double y = y0 + (y1 - y0) * (mass - m[k]) / (m[k + 1] - m[k]);
  return 1.0 / std::sqrt(y);
}

std::vector<double> cantilever_roots(int n, double tip_mass_ratio) {
  if (n < 1) throw std::invalid_argument("cantilever_roots: n must be >= 1");
  if (tip_mass_ratio < 0.0) throw std::invalid_argument("cantilever_roots: negative tip mass ratio");
  std::vector<double> roots;
  const double step = 1e-3;
  double a = step, fa = characteristic(a, tip_mass_ratio);
  while (static_cast<int>(roots.size()) < n) {
    const double b = a + step, fb = characteristic(b, tip_mass_ratio);
    if ((fa < 0.0) != (fb < 0.0)) {
      double lo = a, hi = b, flo = fa;
      for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        const double mid = 0.5 * (lo + hi), fm = characteristic(mid, tip_mass_ratio);
        if ((fm < 0.0) == (flo < 0.0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      roots.push_back(0.5 * (lo + hi));
    }
    a = b;
    fa = fb;
  }
  return roots;
}

double exact_first_mode_hz(const BeamParams& p) {
  const double bl = cantilever_roots(1, p.payload / p.mass())[0];
  const double beta = bl / p.length;
  return beta * beta * std::sqrt(p.flexural_rigidity() / (p.density * p.area())) / (2.0 * kPi);
}

ModeShape::ModeShape(int mode, double length) {
  if (mode < 1 || !(length > 0.0)) throw std::invalid_argument("ModeShape: mode >= 1 and length > 0");
  const double bl = cantilever_roots(mode).back();
  beta_ = bl / length;
  // Phi''(L) = 0 fixes C (eq. 3.65 with its sign corrected).
  c_ = (std::sin(bl) + std::sinh(bl)) / (std::cos(bl) + std::cosh(bl));
}

double ModeShape::value(double x) const {
  const double z = beta_ * x;
  return std::sin(z) - std::sinh(z) - c_ * (std::cos(z) - std::cosh(z));
}
double ModeShape::d1(double x) const {
  const double z = beta_ * x;
  return beta_ * (std::cos(z) - std::cosh(z) - c_ * (-std::sin(z) - std::sinh(z)));
}
double ModeShape::d2(double x) const {
  const double z = beta_ * x;
  return beta_ * beta_ * (-std::sin(z) - std::sinh(z) - c_ * (-std::cos(z) - std::cosh(z)));
}
double ModeShape::d3(double x) const {
  const double z = beta_ * x;
  return beta_ * beta_ * beta_ * (-std::cos(z) - std::cosh(z) - c_ * (std::sin(z) - std::sinh(z)));
}

FreeResponse::FreeResponse(double omega_n, double zeta, double w0, double v0) : omega_n_(omega_n), zeta_(zeta) {
  if (!(omega_n > 0.0) || !(zeta >= 0.0) || !(zeta < 1.0)) {
    throw std::invalid_argument("FreeResponse: needs omega_n > 0 and 0 <= zeta < 1 (under-damped)");
  }
  omega_d_ = omega_n * std::sqrt(1.0 - zeta * zeta);                   // eq. 3.78
  const double in_phase = v0 + zeta * omega_n * w0;
  amplitude_ = std::sqrt(in_phase * in_phase + (w0 * omega_d_) * (w0 * omega_d_)) / omega_d_;  // eq. 3.76
  phase_ = std::atan2(w0 * omega_d_, in_phase);                       // eq. 3.77, in its quadrant
}

double FreeResponse::value(double t) const {
  return amplitude_ * std::exp(-zeta_ * omega_n_ * t) * std::sin(omega_d_ * t + phase_);
}

double FreeResponse::rate(double t) const {
  const double e = amplitude_ * std::exp(-zeta_ * omega_n_ * t);
  return e * (omega_d_ * std::cos(omega_d_ * t + phase_) - zeta_ * omega_n_ * std::sin(omega_d_ * t + phase_));
}

}  // namespace tipcast::models
