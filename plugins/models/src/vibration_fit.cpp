#include "tipcast/models/vibration_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "levenberg_marquardt.hpp"

namespace tipcast::models {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kParams = 5;  // c0, a, b, sigma', omega' (normalized units)
/// Spacing of the frequency search, cycles per window: the residual's basin around the
/// true frequency is about one cycle per window wide. Finer below kFineSearchCycles,
/// where the offset and the decay interact with the frequency most.
constexpr double kFineSearchStep = 0.1;
constexpr double kCoarseSearchStep = 0.25;
constexpr double kFineSearchCycles = 5.0;
/// Decay rates tried in the search, sigma T (the envelope falls by exp(-d) over the
/// window); fewer above kFineSearchCycles.
constexpr double kFineSearchDecays[] = {-1.0, 0.0, 1.5, 4.0};
constexpr double kCoarseSearchDecays[] = {0.0, 2.5};
/// Uniform grid the search runs on; it bounds the search at (points - 1) / 4 cycles per
/// window (the refinement uses every sample).
constexpr std::size_t kMaxSearchPoints = 512;
constexpr std::size_t kMinSearchPoints = 16;
/// Distinct starting points refined, each on at most kMaxStartSamples evenly spread
/// samples; the best is then polished on all of them.
constexpr std::size_t kStarts = 3;
constexpr std::size_t kMaxStartSamples = 1000;

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
  return buffer;
}

VibrationFitResult failure(FitStatus status, std::string reason, const VibrationFit& fit = {}) {
  VibrationFitResult r;
  r.status = status;
  r.reason = std::move(reason);
  r.fit = fit;
  return r;
}

/// exp() kept finite whatever the optimiser tries.
double safe_exp(double x) { return std::exp(std::clamp(x, -300.0, 300.0)); }

/// The model in normalized units: time u = (t - t_end) / T in [-1, 0], deflection
/// y = (w - center) / scale, and x = (c0, a, b, sigma', omega'):
///   f(u) = c0 + exp(-sigma' u) (a sin(omega' u) + b cos(omega' u)).
class DampedSine {
 public:
  DampedSine(const std::vector<double>& times, const std::vector<double>& values) : u(times), y(values) {}

  const std::vector<double>& u;
  const std::vector<double>& y;

  int values() const { return static_cast<int>(u.size()); }
  int inputs() const { return kParams; }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    basis(x);
    for (std::size_t i = 0; i < u.size(); ++i) {
      f[static_cast<Eigen::Index>(i)] = x[0] + env_[i] * (x[1] * sin_[i] + x[2] * cos_[i]) - y[i];
    }
    return 0;
  }

  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac) {
    basis(x);
    for (std::size_t i = 0; i < u.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      const double e = env_[i], s = sin_[i], c = cos_[i];
      jac(r, 0) = 1.0;
      jac(r, 1) = e * s;
      jac(r, 2) = e * c;
      jac(r, 3) = -u[i] * e * (x[1] * s + x[2] * c);
      jac(r, 4) = u[i] * e * (x[1] * c - x[2] * s);
    }
    return 0;
  }

 private:
  /// exp(-sigma' u), sin and cos of omega' u, kept for the last (sigma', omega'): the
  /// optimiser asks for the Jacobian where it last evaluated the residuals.
  void basis(const Eigen::VectorXd& x) {
    if (env_.size() == u.size() && x[3] == sigma_ && x[4] == omega_) return;
    env_.resize(u.size());
    sin_.resize(u.size());
    cos_.resize(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
      env_[i] = safe_exp(-x[3] * u[i]);
      sin_[i] = std::sin(x[4] * u[i]);
      cos_[i] = std::cos(x[4] * u[i]);
    }
    sigma_ = x[3];
    omega_ = x[4];
  }
  std::vector<double> env_, sin_, cos_;
  double sigma_ = 0.0, omega_ = 0.0;
};

/// Levenberg-Marquardt from x; returns the residual sum of squares at the end (infinite
/// when the solution is not finite).
double refine(DampedSine& functor, Eigen::VectorXd& x, int max_evaluations, int& evaluations) {
  detail::SolverOptions options;
  options.max_evaluations = max_evaluations;
  const detail::SolverResult result = detail::minimize(functor, x, options);
  evaluations += result.evaluations;
  return result.rss;
}

/// Offset and sine/cosine coefficients for fixed (sigma', omega'), by least squares.
Eigen::VectorXd linear_start(const std::vector<double>& u, const std::vector<double>& y, double sigma, double omega) {
  const auto n = static_cast<Eigen::Index>(u.size());
  Eigen::MatrixXd basis(n, 3);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e = safe_exp(-sigma * u[i]);
    basis(i, 0) = 1.0;
    basis(i, 1) = e * std::sin(omega * u[i]);
    basis(i, 2) = e * std::cos(omega * u[i]);
    rhs[i] = y[i];
  }
  const Eigen::Vector3d coef = basis.colPivHouseholderQr().solve(rhs);
  Eigen::VectorXd x(kParams);
  x << coef[0], coef[1], coef[2], sigma, omega;
  return x;
}

struct SearchPoint {
  double cycles;  // per window
  double decay;   // sigma T
  double residual;
};

/// Profile of the linear-least-squares residual over frequency, on a uniform resampling
/// of the window; returns its best few local minima, best first.
std::vector<SearchPoint> frequency_search(const std::vector<double>& u, const std::vector<double>& y, double c_lo,
                                          double c_hi) {
  const std::size_t m = std::clamp(u.size(), kMinSearchPoints, kMaxSearchPoints);
  std::vector<double> ys(m);
  const double h = 1.0 / static_cast<double>(m - 1);
  std::size_t j = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const double uk = -1.0 + static_cast<double>(k) * h;
    while (j + 2 < u.size() && u[j + 1] < uk) ++j;
    const double span = u[j + 1] - u[j];
    const double f = std::clamp((uk - u[j]) / span, 0.0, 1.0);
    ys[k] = y[j] + f * (y[j + 1] - y[j]);
  }
  double sum_y = 0.0, sum_yy = 0.0;
  for (double v : ys) {
    sum_y += v;
    sum_yy += v * v;
  }

  std::vector<SearchPoint> profile;
  for (double cycles = c_lo; cycles <= c_hi + 1e-9;
       cycles += cycles < kFineSearchCycles ? kFineSearchStep : kCoarseSearchStep) {
    const double omega = 2.0 * kPi * cycles;
    const double rot_c = std::cos(omega * h), rot_s = std::sin(omega * h);
    SearchPoint best{cycles, 0.0, std::numeric_limits<double>::infinity()};
    const std::span<const double> decays =
        cycles < kFineSearchCycles ? std::span<const double>(kFineSearchDecays) : std::span<const double>(kCoarseSearchDecays);
    for (double decay : decays) {
      // Recurrences along the grid: rotate (sin, cos) by omega h, scale the envelope.
      double s = std::sin(-omega), c = std::cos(-omega), e = std::exp(decay);
      const double shrink = std::exp(-decay * h);
      double s1 = 0, s2 = 0, s11 = 0, s12 = 0, s22 = 0, y1 = 0, y2 = 0;
      for (std::size_t k = 0; k < m; ++k) {
        const double b1 = e * s, b2 = e * c;
        s1 += b1;
        s2 += b2;
        s11 += b1 * b1;
        s12 += b1 * b2;
        s22 += b2 * b2;
        y1 += ys[k] * b1;
        y2 += ys[k] * b2;
        const double s_next = s * rot_c + c * rot_s;
        c = c * rot_c - s * rot_s;
        s = s_next;
        e *= shrink;
      }
      Eigen::Matrix3d normal;
      normal << static_cast<double>(m), s1, s2, s1, s11, s12, s2, s12, s22;
      const Eigen::Vector3d rhs(sum_y, y1, y2);
      const Eigen::Vector3d coef = normal.ldlt().solve(rhs);
      const double residual = sum_yy - rhs.dot(coef);
      if (std::isfinite(residual) && residual < best.residual) best = {cycles, decay, residual};
    }
    profile.push_back(best);
  }
  const std::size_t steps = profile.size();

  std::vector<SearchPoint> minima;
  for (std::size_t i = 0; i < steps; ++i) {
    const bool left = i == 0 || profile[i].residual <= profile[i - 1].residual;
    const bool right = i + 1 == steps || profile[i].residual <= profile[i + 1].residual;
    if (left && right && std::isfinite(profile[i].residual)) minima.push_back(profile[i]);
  }
  std::sort(minima.begin(), minima.end(), [](const SearchPoint& a, const SearchPoint& b) { return a.residual < b.residual; });
  std::vector<SearchPoint> starts;
  for (const SearchPoint& p : minima) {
    const bool distinct = std::none_of(starts.begin(), starts.end(),
                                       [&](const SearchPoint& q) { return std::abs(q.cycles - p.cycles) < 0.3; });
    if (distinct) starts.push_back(p);
    if (starts.size() == kStarts) break;
  }
  return starts;
}

}  // namespace

const char* to_string(FitStatus status) {
  switch (status) {
    case FitStatus::ok: return "ok";
    case FitStatus::mismatched_sizes: return "mismatched_sizes";
    case FitStatus::too_few_samples: return "too_few_samples";
    case FitStatus::non_finite: return "non_finite";
    case FitStatus::non_increasing_time: return "non_increasing_time";
    case FitStatus::constant: return "constant";
    case FitStatus::too_short: return "too_short";
    case FitStatus::no_oscillation: return "no_oscillation";
    case FitStatus::poor_fit: return "poor_fit";
    case FitStatus::out_of_band: return "out_of_band";
    case FitStatus::not_converged: return "not_converged";
  }
  return "unknown";
}

double VibrationFit::predict(double t) const {
  const double tau = t - t_end;
  return offset + amplitude * std::exp(-decay_rate() * tau) * std::sin(omega_d * tau + phase);
}

double VibrationFit::predict_rate(double t) const {
  const double tau = t - t_end;
  const double e = amplitude * std::exp(-decay_rate() * tau);
  return e * (omega_d * std::cos(omega_d * tau + phase) - decay_rate() * std::sin(omega_d * tau + phase));
}

VibrationFitResult fit_vibration(std::span<const double> t, std::span<const double> w,
                                 const VibrationFitOptions& options) {
  // --- The window itself.
  if (t.size() != w.size()) {
    return failure(FitStatus::mismatched_sizes,
                   format("%.0f times but %.0f values", static_cast<double>(t.size()), static_cast<double>(w.size())));
  }
  const std::size_t n = t.size();
  if (n < kMinFitSamples) {
    return failure(FitStatus::too_few_samples, format("%.0f samples; a fit needs at least %.0f", static_cast<double>(n),
                                                      static_cast<double>(kMinFitSamples)));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(w[i])) {
      return failure(FitStatus::non_finite, format("sample %.0f is not finite", static_cast<double>(i)));
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      return failure(FitStatus::non_increasing_time,
                     format("time %.9g at sample %.0f does not follow %.9g", t[i], static_cast<double>(i), t[i - 1]));
    }
  }
  const auto [lo_it, hi_it] = std::minmax_element(w.begin(), w.end());
  const double lo = *lo_it, hi = *hi_it;
  const double range = hi - lo;
  if (!(range > 1e-12 * std::max(std::abs(lo), std::abs(hi)))) {
    return failure(FitStatus::constant, format("the values do not change (%.9g to %.9g)", lo, hi));
  }
  const double t0 = t.front(), t_end = t.back();
  const double duration = t_end - t0;
  const double center = 0.5 * (hi + lo), scale = 0.5 * range;
  std::vector<double> u(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = (t[i] - t_end) / duration;
    y[i] = (w[i] - center) / scale;
  }

  // --- Frequency band, in cycles per window.
  const double mean_rate = static_cast<double>(n - 1) / duration;  // samples per second
  double c_lo = 0.5, c_hi = 0.25 * static_cast<double>(std::min(n, kMaxSearchPoints) - 1);
  if (options.min_frequency_hz > 0.0) c_lo = std::max(c_lo, options.min_frequency_hz * duration);
  if (options.max_frequency_hz > 0.0) c_hi = std::min(c_hi, options.max_frequency_hz * duration);
  if (options.max_frequency_hz > 0.0 && options.max_frequency_hz * duration < options.min_cycles) {
    return failure(FitStatus::too_short, format("the %.4g s window cannot hold %.3g cycles at up to %.4g Hz", duration,
                                                options.min_cycles, options.max_frequency_hz));
  }
  if (c_hi < c_lo) {
    return failure(FitStatus::out_of_band,
                   format("no frequency to search: %.4g to %.4g cycles per window", c_lo, c_hi));
  }

  // --- Search, then refine each start on every sample.
  const std::vector<SearchPoint> starts = frequency_search(u, y, c_lo, c_hi);
  // Long windows: the starts are refined on evenly spread samples, the winner on all.
  const std::size_t stride = (n + kMaxStartSamples - 1) / kMaxStartSamples;
  std::vector<double> us, ys;
  for (std::size_t i = (n - 1) % stride; i < n; i += stride) {  // keeps the last sample
    us.push_back(u[i]);
    ys.push_back(y[i]);
  }
  DampedSine start_functor(us, ys);
  DampedSine functor(u, y);
  int evaluations = 0;
  Eigen::VectorXd best;
  double best_rss = std::numeric_limits<double>::infinity();
  for (const SearchPoint& start : starts) {
    Eigen::VectorXd x = linear_start(us, ys, start.decay, 2.0 * kPi * start.cycles);
    const double rss = refine(start_functor, x, options.max_function_evaluations, evaluations);
    if (rss < best_rss) {
      best_rss = rss;
      best = x;
    }
  }
  if (best.size() == kParams && stride > 1) {
    best_rss = refine(functor, best, options.max_function_evaluations, evaluations);
    if (!std::isfinite(best_rss)) best.resize(0);
  }
  if (best.size() != kParams) return failure(FitStatus::not_converged, "the refinement found no finite solution");
  if (best[4] < 0.0) {  // sin(-w u) = -sin(w u): keep the frequency positive
    best[4] = -best[4];
    best[1] = -best[1];
  }

  // --- Physical parameters.
  const double c0 = best[0], a = best[1], b = best[2], sig = best[3], om = best[4];
  const double wn_norm = std::hypot(om, sig), radius = std::hypot(a, b);
  VibrationFit fit;
  fit.samples = n;
  fit.evaluations = evaluations;
  fit.t_start = t0;
  fit.t_end = t_end;
  fit.omega_d = om / duration;
  fit.omega_n = wn_norm / duration;
  fit.frequency_hz = fit.omega_n / (2.0 * kPi);
  fit.zeta = wn_norm > 0.0 ? sig / wn_norm : 0.0;
  fit.amplitude = scale * radius;
  fit.phase = std::atan2(b, a);
  fit.offset = center + scale * c0;
  fit.cycles = om / (2.0 * kPi);
  fit.residual_rms = scale * std::sqrt(best_rss / static_cast<double>(n));
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(n);
  double total = 0.0;
  for (double v : y) total += (v - mean) * (v - mean);
  fit.r_squared = 1.0 - best_rss / total;

  // --- Standard errors: s^2 (J^T J)^-1, propagated by the gradients of each quantity.
  const auto rows = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd jac(rows, kParams);
  functor.df(best, jac);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(jac);
  const bool full_rank = qr.rank() == kParams && radius > 0.0 && wn_norm > 0.0;
  if (full_rank) {
    const double s2 = best_rss / static_cast<double>(n - kParams);
    const Eigen::MatrixXd normal = jac.transpose() * jac;
    const Eigen::MatrixXd cov = s2 * normal.ldlt().solve(Eigen::MatrixXd::Identity(kParams, kParams));
    const auto sd = [&](const Eigen::Matrix<double, kParams, 1>& g) { return std::sqrt(std::max(0.0, g.dot(cov * g))); };
    Eigen::Matrix<double, kParams, 1> g;
    g << 0, 0, 0, sig / (wn_norm * duration), om / (wn_norm * duration);
    fit.omega_n_stderr = sd(g);
    fit.frequency_stderr_hz = fit.omega_n_stderr / (2.0 * kPi);
    const double w3 = wn_norm * wn_norm * wn_norm;
    g << 0, 0, 0, om * om / w3, -sig * om / w3;
    fit.zeta_stderr = sd(g);
    g << 0, scale * a / radius, scale * b / radius, 0, 0;
    fit.amplitude_stderr = sd(g);
    g << 0, -b / (radius * radius), a / (radius * radius), 0, 0;
    fit.phase_stderr = sd(g);
    g << scale, 0, 0, 0, 0;
    fit.offset_stderr = sd(g);
  } else {
    const double inf = std::numeric_limits<double>::infinity();
    fit.omega_n_stderr = fit.frequency_stderr_hz = fit.zeta_stderr = inf;
    fit.amplitude_stderr = fit.phase_stderr = fit.offset_stderr = inf;
  }
  const bool finite = std::isfinite(fit.omega_n) && std::isfinite(fit.zeta) && std::isfinite(fit.amplitude) &&
                      std::isfinite(fit.phase) && std::isfinite(fit.offset) && std::isfinite(fit.r_squared);
  if (!finite) return failure(FitStatus::not_converged, "the refinement diverged");

  // --- Acceptance.
  if (fit.cycles < options.min_cycles) {
    return failure(FitStatus::too_short,
                   format("the window holds %.3g cycles of the fitted %.4g Hz vibration; at least %.3g needed", fit.cycles,
                          fit.omega_d / (2.0 * kPi), options.min_cycles),
                   fit);
  }
  const double damped_hz = fit.omega_d / (2.0 * kPi);
  if (damped_hz > 0.5 * mean_rate) {
    return failure(FitStatus::out_of_band,
                   format("fitted %.4g Hz is above half the mean sample rate (%.4g Hz)", damped_hz, mean_rate), fit);
  }
  if ((options.min_frequency_hz > 0.0 && fit.frequency_hz < options.min_frequency_hz) ||
      (options.max_frequency_hz > 0.0 && fit.frequency_hz > options.max_frequency_hz)) {
    return failure(FitStatus::out_of_band,
                   format("fitted %.4g Hz is outside %.4g to %.4g Hz", fit.frequency_hz, options.min_frequency_hz,
                          options.max_frequency_hz),
                   fit);
  }
  if (!full_rank || fit.amplitude < options.min_amplitude_snr * fit.amplitude_stderr) {
    return failure(FitStatus::no_oscillation,
                   full_rank ? format("amplitude %.3g m is only %.3g standard errors", fit.amplitude,
                                      fit.amplitude / fit.amplitude_stderr)
                             : std::string("the fit is degenerate (singular Jacobian)"),
                   fit);
  }
  if (fit.r_squared < options.min_r2) {
    return failure(FitStatus::poor_fit, format("R^2 %.3g is below %.3g", fit.r_squared, options.min_r2), fit);
  }
  VibrationFitResult result;
  result.status = FitStatus::ok;
  result.fit = fit;
  return result;
}

PayloadEstimate estimate_payload(const BeamParams& beam, double f_hz, double f_stderr_hz) {
  if (!std::isfinite(f_hz) || !(f_hz > 0.0)) throw std::invalid_argument("estimate_payload: frequency must be positive");
  if (!(f_stderr_hz >= 0.0)) throw std::invalid_argument("estimate_payload: standard error must be >= 0");
  PayloadEstimate e;
  e.unclamped = payload_from_frequency(beam, f_hz);
  const double omega = 2.0 * kPi * f_hz;
  const double total = beam.stiffness() / (omega * omega);  // c_e m_b + m_p
  e.stderr_kg = 2.0 * total * f_stderr_hz / f_hz;          // |d m / d f| sd(f)
  e.clamped = e.unclamped < 0.0;
  e.payload = e.clamped ? 0.0 : e.unclamped;
  return e;
}

PayloadEstimate estimate_payload(const BeamParams& beam, const VibrationFit& fit) {
  return estimate_payload(beam, fit.frequency_hz, fit.frequency_stderr_hz);
}

}  // namespace tipcast::models
