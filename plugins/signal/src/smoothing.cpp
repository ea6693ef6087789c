#include "tipcast/signal/smoothing.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tipcast::signal {

namespace {

double eval_position(std::size_t window, EvalPoint point) {
  // Centred: the sample (window - 1) / 2 (rounded down) back from the newest, the one whose
  // time stamps the output (eval_delay); the exact middle for an odd window.
  return point == EvalPoint::causal ? static_cast<double>(window - 1) : static_cast<double>(window - 1 - (window - 1) / 2);
}

/// Weighted least-squares line through (i, y_i) with weights w, evaluated at x0.
double weighted_line(const std::vector<double>& y, const std::vector<double>& w, double x0) {
  double s0 = 0, s1 = 0, s2 = 0, t0 = 0, t1 = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double x = static_cast<double>(i) - x0;
    s0 += w[i];
    s1 += w[i] * x;
    s2 += w[i] * x * x;
    t0 += w[i] * y[i];
    t1 += w[i] * x * y[i];
  }
  const double det = s0 * s2 - s1 * s1;
  if (!(s0 > 0)) return y.back();
  if (std::fabs(det) < 1e-12 * s0 * s0) return t0 / s0;  // one effective point: its mean
  return (s2 * t0 - s1 * t1) / det;                       // intercept at x0
}

std::vector<double> tricube(std::size_t window, double x0) {
  double d = 0;
  for (std::size_t i = 0; i < window; ++i) d = std::max(d, std::fabs(static_cast<double>(i) - x0));
  std::vector<double> w(window, 1.0);
  if (d == 0) return w;
  for (std::size_t i = 0; i < window; ++i) {
    const double u = std::fabs(static_cast<double>(i) - x0) / d;
    const double c = 1.0 - u * u * u;
    w[i] = u < 1 ? c * c * c : 0.0;
  }
  return w;
}

}  // namespace

std::vector<double> savitzky_golay_coefficients(std::size_t window, int order, EvalPoint point) {
  if (window < 1) throw std::invalid_argument("Savitzky-Golay window must be at least 1 sample");
  if (order < 0 || static_cast<std::size_t>(order) >= window)
    throw std::invalid_argument("Savitzky-Golay polynomial order must be below the window length");
  // Positions relative to the evaluation point, so the fitted value there is coefficient 0.
  const double x0 = eval_position(window, point);
  Eigen::MatrixXd a(static_cast<Eigen::Index>(window), order + 1);
  for (std::size_t i = 0; i < window; ++i) {
    double p = 1.0;
    const double x = static_cast<double>(i) - x0;
    for (int j = 0; j <= order; ++j, p *= x) a(static_cast<Eigen::Index>(i), j) = p;
  }
  // First row of the pseudo-inverse (A^T A)^-1 A^T, by a QR solve (well conditioned).
  const Eigen::MatrixXd pinv = a.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(a.rows(), a.rows()));
  std::vector<double> h(window);
  for (std::size_t i = 0; i < window; ++i) h[i] = pinv(0, static_cast<Eigen::Index>(i));
  return h;
}

std::vector<double> lowess_coefficients(std::size_t window, EvalPoint point) {
  if (window < 2) throw std::invalid_argument("Lowess window must be at least 2 samples");
  const double x0 = eval_position(window, point);
  const std::vector<double> w = tricube(window, x0);
  // The local-line value at x0 is linear in y: take it for each unit vector.
  std::vector<double> h(window), e(window, 0.0);
  for (std::size_t i = 0; i < window; ++i) {
    e[i] = 1.0;
    h[i] = weighted_line(e, w, x0);
    e[i] = 0.0;
  }
  return h;
}

double robust_lowess(const std::vector<double>& y, EvalPoint point, int iterations, std::vector<double>& scratch) {
  const std::size_t n = y.size();
  const double x0 = eval_position(n, point);
  const std::vector<double> base = tricube(n, x0);
  std::vector<double> w = base;
  double fit = weighted_line(y, w, x0);
  for (int it = 0; it < iterations; ++it) {
    // Residuals from the window's current local line (its intercept at x0 and slope).
    double s0 = 0, s1 = 0, s2 = 0, t0 = 0, t1 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = static_cast<double>(i) - x0;
      s0 += w[i], s1 += w[i] * x, s2 += w[i] * x * x, t0 += w[i] * y[i], t1 += w[i] * x * y[i];
    }
    const double det = s0 * s2 - s1 * s1;
    const double slope = std::fabs(det) > 1e-12 * s0 * s0 ? (s0 * t1 - s1 * t0) / det : 0.0;
    scratch.resize(n);
    for (std::size_t i = 0; i < n; ++i) scratch[i] = std::fabs(y[i] - (fit + slope * (static_cast<double>(i) - x0)));
    std::vector<double> sorted = scratch;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
    const double mad = sorted[n / 2];
    if (!(mad > 0)) break;  // at least half the samples on the line: nothing to down-weight
    for (std::size_t i = 0; i < n; ++i) {
      const double u = scratch[i] / (6.0 * mad);
      w[i] = u < 1 ? base[i] * (1 - u * u) * (1 - u * u) : 0.0;
    }
    fit = weighted_line(y, w, x0);
  }
  return fit;
}

double SampleWindow::dot(const std::vector<double>& h) const {
  const std::size_t n = data_.size(), first = n - head_;
  double s = 0;
  // Oldest samples are at head_..n-1, then 0..head_-1.
  for (std::size_t i = 0; i < first; ++i) s += h[i] * data_[head_ + i];
  for (std::size_t i = 0; i < head_; ++i) s += h[first + i] * data_[i];
  return s;
}

bool MovingAverage::push(double x) {
  const bool was_full = ring_.full();
  if (was_full) oldest_ = ring_[0];
  ring_.push(x);
  sum_ += x - (was_full ? oldest_ : 0.0);
  if (++since_resum_ >= ring_.size() && ring_.full()) {
    since_resum_ = 0;
    sum_ = 0;
    for (std::size_t i = 0; i < ring_.size(); ++i) sum_ += ring_[i];
  }
  return ring_.full();
}

}  // namespace tipcast::signal
