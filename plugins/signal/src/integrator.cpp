#include "tipcast/signal/integrator.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace tipcast::signal {

std::optional<IntegrationRule> integration_rule_from_name(std::string_view name) {
  if (name == "rectangular") return IntegrationRule::rectangular;
  if (name == "trapezoidal") return IntegrationRule::trapezoidal;
  if (name == "simpson") return IntegrationRule::simpson;
  return std::nullopt;
}

Integrator::Integrator(const IntegratorParams& p) {
  require_valid_fields(p);
  rule_ = *integration_rule_from_name(p.rule);  // one of the described choices
  leak_tau_ = p.leak;
  reset(p.initial);
}

double Integrator::decay(double h) const { return leak_tau_ > 0 ? std::exp(-h / leak_tau_) : 1.0; }

void Integrator::reset(double y0) {
  y0_ = y0;
  n_ = 0;
  last_y_ = y0;
}

namespace {

/// Simpson's rule over [t0, t2] through three samples, unequal steps allowed.
double simpson_area(double t0, double x0, double t1, double x1, double t2, double x2) {
  const double h1 = t1 - t0, h2 = t2 - t1, s = h1 + h2;
  return s / 6.0 * ((2.0 - h2 / h1) * x0 + s * s / (h1 * h2) * x1 + (2.0 - h1 / h2) * x2);
}

/// Integral over [t[0], t[1]] of the cubic through the four samples.
double cubic_first_interval(const std::array<double, 4>& t, const std::array<double, 4>& x) {
  Eigen::Matrix4d a;
  Eigen::Vector4d b;
  const double scale = t[3] - t[0];
  for (int i = 0; i < 4; ++i) {
    const double u = (t[i] - t[0]) / scale;
    a(i, 0) = 1, a(i, 1) = u, a(i, 2) = u * u, a(i, 3) = u * u * u;
    b(i) = x[i];
  }
  const Eigen::Vector4d c = a.colPivHouseholderQr().solve(b);
  const double u1 = (t[1] - t[0]) / scale;
  return scale * (c(0) * u1 + c(1) * u1 * u1 / 2 + c(2) * u1 * u1 * u1 / 3 + c(3) * u1 * u1 * u1 * u1 / 4);
}

}  // namespace

void Integrator::push(double t, double x, std::vector<Output>& out) {
  const std::int64_t n = n_++;
  if (rule_ != IntegrationRule::simpson) {
    double y = y0_;
    if (n > 0) {
      const double h = t - t_[0];
      const double inc = rule_ == IntegrationRule::rectangular ? h * x : 0.5 * h * (x_[0] + x);
      y = decay(h) * y_prev_ + inc;
    }
    t_[0] = t, x_[0] = x;
    y_prev_ = y;
    last_y_ = y;
    out.push_back({t, y});
    return;
  }
  // Simpson: start-up over the first four samples.
  if (n < 4) {
    t_[n] = t, x_[n] = x;
    if (n < 3) return;
    const double y1 = decay(t_[1] - t_[0]) * y0_ + cubic_first_interval(t_, x_);
    const double y2 = decay(t_[2] - t_[0]) * y0_ + simpson_area(t_[0], x_[0], t_[1], x_[1], t_[2], x_[2]);
    const double y3 = decay(t_[3] - t_[1]) * y1 + simpson_area(t_[1], x_[1], t_[2], x_[2], t_[3], x_[3]);
    out.push_back({t_[0], y0_});
    out.push_back({t_[1], y1});
    out.push_back({t_[2], y2});
    out.push_back({t_[3], y3});
    // Keep the last three samples in t_[0..2] and y_(n-1), y_(n-2).
    t_ = {t_[1], t_[2], t_[3], 0};
    x_ = {x_[1], x_[2], x_[3], 0};
    y_prev2_ = y2;
    y_prev_ = y3;
    last_y_ = y3;
    return;
  }
  // t_[1], t_[2] are samples n-2, n-1.
  const double y = decay(t - t_[1]) * y_prev2_ + simpson_area(t_[1], x_[1], t_[2], x_[2], t, x);
  t_ = {t_[1], t_[2], t, 0};
  x_ = {x_[1], x_[2], x, 0};
  y_prev2_ = y_prev_;
  y_prev_ = y;
  last_y_ = y;
  out.push_back({t, y});
}

}  // namespace tipcast::signal
