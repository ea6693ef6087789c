#include "tipcast/rig/accelerometer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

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

void AccelerometerParams::describe(FieldList<AccelerometerParams>& f) {
  using P = AccelerometerParams;
  f.field(&P::rate, "accel_rate", "accelerometer sample rate (section 3.1.3)").unit("Hz").range(1, 1e6);
  f.field(&P::offset, "accel_offset", "accelerometer x, y, z output at 0 g (Table 4.2)").unit("V").range(-10, 10);
  f.field(&P::gain, "accel_gain", "accelerometer x, y, z gain (Table 4.2)").unit("V/g").range(-10, 10);
  f.field(&P::cross_axis, "accel_cross_axis",
          "cross-axis sensitivities c_xy, c_xz, c_yx, c_yz, c_zx, c_zy (Table 4.3; datasheet: up to 5 %)")
      .range(-1, 1);
  f.field(&P::bandwidth, "accel_bandwidth", "x, y, z bandwidth of the single-pole output filter (section 3.1.3)")
      .unit("Hz")
      .range(1e-3, 1e6);
  f.field(&P::noise_pp, "accel_noise_pp",
          "x, y, z white noise: expected peak to peak at rest over accel_noise_window (section 4.1.1)")
      .unit("m/s^2")
      .range(0, 1e3);
  f.field(&P::noise_window, "accel_noise_window", "window over which accel_noise_pp is the expected range")
      .unit("s")
      .range(1e-3, 1e4);
  f.field(&P::bias_std, "accel_bias_std", "walking bias: stationary standard deviation (section 4.1.4)")
      .unit("m/s^2")
      .range(0, 100);
  f.field(&P::bias_tau, "accel_bias_tau", "walking bias: correlation time (0: white)").unit("s").range(0, 1e6);
  f.field(&P::supply, "accel_supply", "supply voltage: the outputs clip to [0, supply]").unit("V").range(0.1, 10);
  f.field(&P::adc_range, "accel_adc_range", "acquisition input range +-accel_adc_range").unit("V").range(0.1, 100);
  f.field(&P::adc_bits, "accel_adc_bits", "acquisition resolution").range(1, 32);
}

std::optional<FieldProblem> AccelerometerParams::validate() const {
  const std::pair<const std::vector<double>*, const char*> axes[] = {
      {&offset, "accel_offset"}, {&gain, "accel_gain"}, {&bandwidth, "accel_bandwidth"}, {&noise_pp, "accel_noise_pp"}};
  for (const auto& [values, name] : axes) {
    if (values->size() != 3) return FieldProblem{name, "needs 3 values (x, y, z)"};
  }
  if (cross_axis.size() != 6) return FieldProblem{"accel_cross_axis", "needs 6 values (c_xy, c_xz, c_yx, c_yz, c_zx, c_zy)"};
  return std::nullopt;
}

Accelerometer::Accelerometer(const AccelerometerParams& p, std::uint64_t seed)
    : p_(p), noise_(sensor_seed(seed, 1)), walk_(sensor_seed(seed, 2)) {
  if (auto problem = p_.validate()) throw std::invalid_argument(problem->field + " " + problem->message);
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
