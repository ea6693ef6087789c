#include "tipcast/signal/butterworth.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace tipcast::signal {

std::vector<Biquad> design_butterworth_lowpass(int order, double cutoff_hz, double rate_hz) {
  if (order < 1 || order > 20) throw std::invalid_argument("Butterworth order must be 1 to 20");
  if (!(rate_hz > 0) || !(cutoff_hz > 0) || !(cutoff_hz < 0.5 * rate_hz))
    throw std::invalid_argument(std::string("Butterworth cut-off ")
                                    .append(std::to_string(cutoff_hz))
                                    .append(" Hz must lie between 0 and half the sample rate ")
                                    .append(std::to_string(rate_hz))
                                    .append(" Hz"));
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);  // pre-warped cut-off / (2 rate)
  std::vector<Biquad> out;
  for (int i = 1; i <= order / 2; ++i) {
    // Poles at angles pi/2 + (2i - 1) pi / (2 order) from the positive real axis: the pair is
    // s^2 + 2 sin((2i - 1) pi / (2 order)) s + 1 (the real pole of an odd order comes last).
    const double c = 2.0 * std::sin((2.0 * i - 1.0) * std::numbers::pi / (2.0 * order));
    const double norm = 1.0 + c * k + k * k;
    Biquad s;
    s.b0 = k * k / norm;
    s.b1 = 2.0 * s.b0;
    s.b2 = s.b0;
    s.a1 = 2.0 * (k * k - 1.0) / norm;
    s.a2 = (1.0 - c * k + k * k) / norm;
    out.push_back(s);
  }
  if (order % 2 == 1) {
    Biquad s;
    s.b0 = k / (1.0 + k);
    s.b1 = s.b0;
    s.a1 = (k - 1.0) / (k + 1.0);
    out.push_back(s);
  }
  return out;
}

std::complex<double> sos_response(const std::vector<Biquad>& sections, double f_hz, double rate_hz) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / rate_hz);  // z^-1
  std::complex<double> h = 1.0;
  for (const Biquad& s : sections) h *= (s.b0 + s.b1 * z1 + s.b2 * z1 * z1) / (1.0 + s.a1 * z1 + s.a2 * z1 * z1);
  return h;
}

double butterworth_magnitude(int order, double cutoff_hz, double rate_hz, double f_hz) {
  const double r = std::tan(std::numbers::pi * f_hz / rate_hz) / std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  return 1.0 / std::sqrt(1.0 + std::pow(r, 2.0 * order));
}

SosFilter::SosFilter(std::vector<Biquad> sections) : sections_(std::move(sections)), state_(2 * sections_.size(), 0.0) {}

void SosFilter::settle(double x) {
  // Each section has unit DC gain, so in steady state its output equals x too.
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const Biquad& s = sections_[i];
    state_[2 * i + 1] = (s.b2 - s.a2) * x;
    state_[2 * i] = (s.b1 - s.a1) * x + state_[2 * i + 1];
  }
}

}  // namespace tipcast::signal
