#include "tipcast/rig/accelerometer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace tipcast::rig {

double expected_normal_range(std::int64_t n) {
  if (n < 2) return 0.0;
  // E[max] = int x n phi(x) Phi(x)^(n-1) dx; the range is twice that by symmetry.
  const double h = 1e-3;
  double sum = 0.0;
  for (double x = -4.0; x <= 9.0; x += h) {
    const double cdf = 0.5 * std::erfc(-x / std::numbers::sqrt2);
    if (cdf <= 0.0) continue;
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi);
    sum += x * static_cast<double>(n) * pdf * std::exp(static_cast<double>(n - 1) * std::log(cdf));
  }
  return 2.0 * sum * h;
}

std::array<double, 3> tip_specific_force(const RigTruth& s, double gravity) {
  const double a = s.base_a - s.tip_w_ddot, c = std::cos(s.tip_tilt), sn = std::sin(s.tip_tilt);
  return {a * c - gravity * sn, 0.0, a * sn + gravity * c};
}

Accelerometer::Accelerometer(const AccelerometerParams& p, std::uint64_t seed)
    : p_(p), noise_(sensor_seed(seed, 1)), walk_(sensor_seed(seed, 2)) {
  if (!(p_.rate > 0) || !(p_.gravity > 0) || p_.adc_bits < 1 || p_.adc_bits > 32 || !(p_.adc_range > 0))
    throw std::invalid_argument("accelerometer: rate, gravity, adc_bits and adc_range must be positive");
  const double dt = 1.0 / p_.rate;
  const double sigma_per_pp = 1.0 / expected_normal_range(std::llround(p_.noise_window * p_.rate));
  for (int i = 0; i < 3; ++i) {
    pole_[i] = std::exp(-2.0 * std::numbers::pi * p_.bandwidth[i] * dt);
    sigma_n_[i] = p_.noise_pp[i] * sigma_per_pp;
  }
  bias_pole_ = p_.bias_tau > 0 ? std::exp(-kBiasSubsteps * dt / p_.bias_tau) : 0.0;
  bias_kick_ = p_.bias_std * std::sqrt(1.0 - bias_pole_ * bias_pole_);
  lsb_ = 2.0 * p_.adc_range / std::ldexp(1.0, p_.adc_bits);
  code_max_ = std::ldexp(1.0, p_.adc_bits - 1) - 1.0;
  code_min_ = -std::ldexp(1.0, p_.adc_bits - 1);
}

std::array<double, 3> Accelerometer::sample(const std::array<double, 3>& a) {
  const auto& c = p_.cross_axis;
  const double g = p_.gravity;
  const std::array<double, 3> s = {(a[0] + c[0] * a[1] + c[1] * a[2]) / g, (a[1] + c[2] * a[0] + c[3] * a[2]) / g,
                                   (a[2] + c[4] * a[0] + c[5] * a[1]) / g};
  if (!started_) {
    filtered_ = s;
    for (int i = 0; i < 3; ++i) bias_[i] = p_.bias_std * walk_();
    started_ = true;
  } else {
    const bool walk = ++bias_phase_ == kBiasSubsteps;
    if (walk) bias_phase_ = 0;
    for (int i = 0; i < 3; ++i) {
      filtered_[i] = pole_[i] * filtered_[i] + (1.0 - pole_[i]) * s[i];
      if (walk) bias_[i] = bias_pole_ * bias_[i] + bias_kick_ * walk_();
    }
  }
  std::array<double, 3> v{};
  for (int i = 0; i < 3; ++i) {
    const double n = sigma_n_[i] * noise_();
    double volts = p_.offset[i] + p_.gain[i] * (filtered_[i] + (bias_[i] + n) / g);
    volts = std::clamp(volts, 0.0, p_.supply);
    const double code = std::clamp(std::round(volts / lsb_), code_min_, code_max_);
    v[i] = code * lsb_;
  }
  return v;
}

}  // namespace tipcast::rig
