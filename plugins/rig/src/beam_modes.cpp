#include "tipcast/rig/beam_modes.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace tipcast::rig {

std::vector<double> clamped_free_roots(int n) {
  std::vector<double> roots;
  for (int i = 1; i <= n; ++i) {
    double b = (i == 1) ? 1.8751 : (2.0 * i - 1.0) * std::numbers::pi / 2.0;
    for (int it = 0; it < 50; ++it) {
      const double f = 1.0 + std::cos(b) * std::cosh(b);
      const double df = -std::sin(b) * std::cosh(b) + std::cos(b) * std::sinh(b);
      const double step = f / df;
      b -= step;
      if (std::abs(step) < 1e-14) break;
    }
    roots.push_back(b);
  }
  return roots;
}

double softening_frequency_ratio2(double softening, double softening_amplitude, double a) {
  // (2/pi) int_0^pi cos^2 / (1 + c cos^2) = (2/c) (1 - 1/sqrt(1 + c)), c = (a/a_r)^2.
  const double c = (a / softening_amplitude) * (a / softening_amplitude);
  const double avg = c < 1e-9 ? 1.0 - 0.75 * c : (2.0 / c) * (1.0 - 1.0 / std::sqrt(1.0 + c));
  return 1.0 - softening + softening * avg;
}

double table_frequency(const std::vector<double>& m, const std::vector<double>& w, double mass) {
  if (m.empty() || m.size() != w.size()) return 0.0;
  if (m.size() == 1) return w[0];
  std::size_t k = 0;  // segment [k, k+1]
  while (k + 2 < m.size() && mass > m[k + 1]) ++k;
  const double y0 = 1.0 / (w[k] * w[k]), y1 = 1.0 / (w[k + 1] * w[k + 1]);
  const double y = y0 + (y1 - y0) * (mass - m[k]) / (m[k + 1] - m[k]);
  if (!(y > 0)) return 0.0;
  return 1.0 / std::sqrt(y);
}

namespace {

struct Shape {
  double b, sigma;
  double value(double s) const { return std::cosh(b * s) - std::cos(b * s) - sigma * (std::sinh(b * s) - std::sin(b * s)); }
  double d1(double s) const {
    return b * (std::sinh(b * s) + std::sin(b * s) - sigma * (std::cosh(b * s) - std::cos(b * s)));
  }
  double d2(double s) const {
    return b * b * (std::cosh(b * s) + std::cos(b * s) - sigma * (std::sinh(b * s) + std::sin(b * s)));
  }
};

struct Modal {
  Eigen::VectorXd omega;
  Eigen::MatrixXd phi;  // mass-normalized columns
};

Modal solve_modes(const ModeMatrix& m, const ModeMatrix& k) {
  const Eigen::MatrixXd mdense = m;
  const Eigen::LLT<Eigen::MatrixXd> llt(mdense);
  const Eigen::MatrixXd l = llt.matrixL();
  const Eigen::MatrixXd linv = l.inverse();
  const Eigen::MatrixXd a = linv * Eigen::MatrixXd(k) * linv.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (a + a.transpose()));
  Modal out;
  out.omega = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  out.phi = linv.transpose() * es.eigenvectors();
  return out;
}

}  // namespace

BeamModel build_beam(const RigParams& p, double stiffness_scale) {
  const int n = p.modes;
  if (n < 1 || n > kMaxModes) throw std::invalid_argument("modes must be 1 to 4");
  const double length = p.beam_length;
  const double rho_a = p.beam_density * p.beam_width * p.beam_thickness;
  const double ei = p.youngs_modulus * p.beam_width * std::pow(p.beam_thickness, 3) / 12.0;
  const double m_tip = p.tip_mass + p.payload;

  std::vector<Shape> shapes;
  for (double bl : clamped_free_roots(n)) {
    const double s = (std::cosh(bl) + std::cos(bl)) / (std::sinh(bl) + std::sin(bl));
    shapes.push_back({bl / length, s});
  }
  // Simpson integrals over the length.
  const int segments = 2000;
  const double ds = length / segments;
  ModeMatrix mint = ModeMatrix::Zero(n, n), kint = ModeMatrix::Zero(n, n);
  ModeVector pint = ModeVector::Zero(n);
  for (int j = 0; j <= segments; ++j) {
    const double s = j * ds;
    const double wgt = (j == 0 || j == segments) ? 1.0 : (j % 2 ? 4.0 : 2.0);
    ModeVector v(n), c(n);
    for (int i = 0; i < n; ++i) {
      v(i) = shapes[i].value(s);
      c(i) = shapes[i].d2(s);
    }
    mint += wgt * v * v.transpose();
    kint += wgt * c * c.transpose();
    pint += wgt * v;
  }
  mint *= ds / 3.0;
  kint *= ds / 3.0;
  pint *= ds / 3.0;

  BeamModel beam;
  beam.n = n;
  beam.tip.resize(n);
  beam.tip_slope.resize(n);
  for (int i = 0; i < n; ++i) {
    beam.tip(i) = shapes[i].value(length);
    beam.tip_slope(i) = shapes[i].d1(length);
  }
  beam.mass = rho_a * mint + m_tip * beam.tip * beam.tip.transpose();
  beam.coupling = rho_a * pint + m_tip * beam.tip;
  beam.softening = p.softening;
  ModeMatrix k = ei * kint;

  Modal modal = solve_modes(beam.mass, k);
  // Calibration: scale EI so that mode 1 at the calibration amplitude has the set (or the
  // table's) frequency; or keep a given scale.
  if (stiffness_scale > 0) {
    beam.stiffness_scale = stiffness_scale;
    k *= stiffness_scale;
    modal.omega *= std::sqrt(stiffness_scale);
  } else if (p.first_mode_frequency > 0) {
    beam.target_omega = 2.0 * std::numbers::pi * p.first_mode_frequency;
  } else {
    beam.target_omega = table_frequency(p.table_mass, p.table_omega, p.table_beam_mass + p.payload);
  }
  if (beam.target_omega > 0) {
    const double r2 = softening_frequency_ratio2(p.softening, p.softening_amplitude, p.calibration_amplitude);
    beam.stiffness_scale = beam.target_omega * beam.target_omega / (modal.omega(0) * modal.omega(0) * r2);
    k *= beam.stiffness_scale;
    modal.omega *= std::sqrt(beam.stiffness_scale);
  }
  beam.stiffness = k;
  beam.omega.assign(modal.omega.data(), modal.omega.data() + n);

  // Modal damping: C = M Phi diag(2 zeta_i w_i) Phi' M with mass-normalized Phi.
  Eigen::VectorXd two_zeta_w(n);
  for (int i = 0; i < n; ++i) two_zeta_w(i) = 2.0 * (i == 0 ? p.damping_ratio : p.damping_ratio_higher) * modal.omega(i);
  const Eigen::MatrixXd mm(beam.mass);
  beam.damping = mm * modal.phi * two_zeta_w.asDiagonal() * modal.phi.transpose() * mm;

  // Softening reference: q' K q of mode 1 per unit squared tip deflection.
  const ModeVector v1 = modal.phi.col(0);
  const double tip1 = beam.tip.dot(v1);
  beam.x_per_tip2 = v1.dot(k * v1) / (tip1 * tip1);
  beam.x_ref = beam.x_per_tip2 * p.softening_amplitude * p.softening_amplitude;
  return beam;
}

}  // namespace tipcast::rig
