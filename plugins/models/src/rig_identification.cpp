#include "tipcast/models/rig_identification.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "levenberg_marquardt.hpp"
#include "tipcast/models/beam.hpp"

namespace tipcast::models {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Estimate fitted(double value, double se) {
  Estimate e;
  e.value = value;
  e.std_error = se;
  e.ok = std::isfinite(value) && std::isfinite(se);
  if (!e.ok) e.error = "the fit gave no finite value";
  return e;
}

Estimate missing(std::string why) {
  Estimate e;
  e.value = kNaN;
  e.std_error = kNaN;
  e.error = std::move(why);
  return e;
}

/// Residuals of a model evaluated by `eval(x, f)`, Jacobian by central differences.
template <class Eval>
class NumericProblem {
 public:
  NumericProblem(Eval eval, int values, Eigen::VectorXd steps) : eval_(std::move(eval)), m_(values), steps_(std::move(steps)) {}
  int values() const { return m_; }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    eval_(x, f);
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac) {
    Eigen::VectorXd xp = x, fp(m_), fm(m_);
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      const double h = steps_(j) * std::max(1.0, std::abs(x(j)));
      xp(j) = x(j) + h;
      eval_(xp, fp);
      xp(j) = x(j) - h;
      eval_(xp, fm);
      xp(j) = x(j);
      jac.col(j) = (fp - fm) / (2.0 * h);
    }
    return 0;
  }

 private:
  Eval eval_;
  int m_;
  Eigen::VectorXd steps_;
};

/// Standard errors s^2 (J^T J)^-1 of a least-squares solution with residuals r, inflated by
/// (1 + rho) / (1 - rho) for the residuals' lag-one autocorrelation rho > 0 (an AR(1)
/// correction: what the model leaves out is smooth in time, so neighbouring residuals agree).
Eigen::VectorXd standard_errors(const Eigen::MatrixXd& jac, const Eigen::VectorXd& r) {
  const Eigen::Index n = jac.rows(), p = jac.cols();
  Eigen::VectorXd se = Eigen::VectorXd::Constant(p, kNaN);
  if (n <= p || r.size() != n) return se;
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (!lu.isInvertible()) return se;
  const double rss = r.squaredNorm();
  const double rho = rss > 0 ? std::clamp(r.head(n - 1).dot(r.tail(n - 1)) / rss, 0.0, 0.99) : 0.0;
  const Eigen::MatrixXd cov = lu.inverse() * (rss / static_cast<double>(n - p) * (1.0 + rho) / (1.0 - rho));
  for (Eigen::Index j = 0; j < p; ++j) se(j) = cov(j, j) >= 0 ? std::sqrt(cov(j, j)) : kNaN;
  return se;
}

struct Direction {
  double gain, tau, db;
};

/// The platform model's speed at every time of t (see the header).
void platform_speeds(std::span<const double> t, std::span<const double> u, Direction fwd, Direction bwd, double* out) {
  for (Direction* d : {&fwd, &bwd}) {
    d->tau = std::max(d->tau, 1e-4);
    d->db = std::max(d->db, 0.0);
  }
  double v = 0.0;
  out[0] = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double h = t[i + 1] - t[i], ui = u[i];
    double s;
    if (v > 0) {
      s = 1;
    } else if (v < 0) {
      s = -1;
    } else if (ui > fwd.db) {
      s = 1;
    } else if (ui < -bwd.db) {
      s = -1;
    } else {
      out[i + 1] = 0.0;
      continue;
    }
    const Direction& d = s > 0 ? fwd : bwd;
    const double steady = d.gain * (ui - s * d.db);
    double next = steady + (v - steady) * std::exp(-h / d.tau);
    if (next * s < 0) next = 0.0;  // friction stops it within the step
    v = next;
    out[i + 1] = v;
  }
}

}  // namespace

std::vector<double> central_difference(std::span<const double> t, std::span<const double> p, std::size_t half_window) {
  const std::size_t n = t.size();
  std::vector<double> v(n, 0.0);
  if (n < 2) return v;
  const std::size_t k = std::max<std::size_t>(1, half_window);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= k ? i - k : 0, b = std::min(n - 1, i + k);
    v[i] = (p[b] - p[a]) / (t[b] - t[a]);
  }
  return v;
}

std::vector<double> simulate_platform(std::span<const double> t, std::span<const double> u, const double (&forward)[3],
                                      const double (&backward)[3]) {
  std::vector<double> v(t.size(), 0.0);
  if (t.empty()) return v;
  platform_speeds(t, u, {forward[0], forward[1], forward[2]}, {backward[0], backward[1], backward[2]}, v.data());
  return v;
}

PlatformFit fit_platform(std::span<const double> t, std::span<const double> u, std::span<const double> v,
                         const PlatformFitOptions& options) {
  PlatformFit fit;
  const std::size_t n = t.size();
  if (u.size() != n || v.size() != n) {
    fit.error = "voltage and speed series differ in length";
    return fit;
  }
  if (n < 3 || t.back() - t.front() < 2.0) {
    fit.error = "less than 2 s of voltage and encoder data";
    return fit;
  }
  // Compared samples, every residual_step.
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < n; ++i) {
    if (at.empty() || t[i] - t[at.back()] >= options.residual_step - 1e-12) at.push_back(i);
  }
  std::size_t fwd_moving = 0, bwd_moving = 0;
  double fwd_v = 0, bwd_v = 0, fwd_u = 0, bwd_u = 0;
  for (std::size_t i : at) {
    if (v[i] > options.moving_speed) ++fwd_moving;
    if (v[i] < -options.moving_speed) ++bwd_moving;
    fwd_v = std::max(fwd_v, v[i]);
    bwd_v = std::max(bwd_v, -v[i]);
    fwd_u = std::max(fwd_u, u[i]);
    bwd_u = std::max(bwd_u, -u[i]);
  }
  fit.forward.moving_samples = fwd_moving;
  fit.backward.moving_samples = bwd_moving;
  const bool have_fwd = fwd_moving >= options.min_moving, have_bwd = bwd_moving >= options.min_moving;
  if (!have_fwd && !have_bwd) {
    fit.error = "the platform hardly moves (" + std::to_string(fwd_moving + bwd_moving) + " moving samples of " +
                std::to_string(at.size()) + ")";
    return fit;
  }
  // Start: speed per volt of the fastest sample, a small dead band, the thesis's 0.2 s.
  const auto start = [](double vmax, double umax) { return Direction{umax > 0 ? 1.2 * vmax / umax : 0.05, 0.2, 0.2}; };
  const Direction fwd0 = have_fwd ? start(fwd_v, fwd_u) : start(bwd_v, bwd_u);
  const Direction bwd0 = have_bwd ? start(bwd_v, bwd_u) : fwd0;
  // Free parameters: the directions the data drives (a missing one copies the other).
  const int p = 3 * (int(have_fwd) + int(have_bwd));
  Eigen::VectorXd x(p);
  int k = 0;
  if (have_fwd) {
    x.segment<3>(k) << fwd0.gain, fwd0.tau, fwd0.db;
    k += 3;
  }
  if (have_bwd) x.segment<3>(k) << bwd0.gain, bwd0.tau, bwd0.db;
  const auto directions = [&](const Eigen::VectorXd& q) {
    Direction f{q(0), q(1), q(2)};
    Direction b = f;
    if (have_bwd) b = have_fwd ? Direction{q(3), q(4), q(5)} : f;
    return std::pair{f, b};
  };
  std::vector<double> sim(n);
  Eigen::VectorXd measured(static_cast<Eigen::Index>(at.size()));
  for (std::size_t j = 0; j < at.size(); ++j) measured(static_cast<Eigen::Index>(j)) = v[at[j]];
  const auto eval = [&](const Eigen::VectorXd& q, Eigen::VectorXd& f) {
    const auto [fw, bw] = directions(q);
    platform_speeds(t, u, fw, bw, sim.data());
    for (std::size_t j = 0; j < at.size(); ++j) f(static_cast<Eigen::Index>(j)) = sim[at[j]] - measured(static_cast<Eigen::Index>(j));
  };
  NumericProblem problem(eval, static_cast<int>(at.size()), Eigen::VectorXd::Constant(p, 1e-4));
  detail::SolverOptions so;
  so.max_evaluations = options.max_evaluations;
  so.xtol = 1e-10;
  so.ftol = 1e-10;
  const auto result = detail::minimize(problem, x, so);
  if (!std::isfinite(result.rss)) {
    fit.error = "the platform fit did not converge";
    return fit;
  }
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(at.size()), p);
  problem.df(x, jac);
  Eigen::VectorXd residual(static_cast<Eigen::Index>(at.size()));
  problem(x, residual);
  const Eigen::VectorXd se = standard_errors(jac, residual);
  fit.samples = at.size();
  fit.residual_rms = std::sqrt(result.rss / static_cast<double>(at.size()));
  const auto fill = [&](PlatformDirection& d, int j) {
    const double gain = x(j), tau = x(j + 1), db = x(j + 2);
    d.gain = fitted(gain, se(j));
    d.time_constant = fitted(tau, se(j + 1));
    d.dead_band = fitted(db, se(j + 2));
    // c = K db / tau: first-order propagation, the parameters' covariance neglected.
    const double c = gain * db / tau;
    const double rel = std::hypot(se(j) / gain, std::hypot(se(j + 1) / tau, db != 0 ? se(j + 2) / db : 0.0));
    d.coulomb = fitted(c, std::abs(c) * rel);
  };
  const auto not_driven = [&](PlatformDirection& d, const char* way) {
    const std::string why = std::string("the recording does not drive the platform ") + way + " (" +
                            std::to_string(d.moving_samples) + " moving samples, " + std::to_string(options.min_moving) +
                            " needed)";
    d.gain = d.time_constant = d.dead_band = d.coulomb = missing(why);
  };
  if (have_fwd) fill(fit.forward, 0);
  else not_driven(fit.forward, "forward");
  if (have_bwd) fill(fit.backward, have_fwd ? 3 : 0);
  else not_driven(fit.backward, "backward");
  fit.ok = true;
  return fit;
}

void simulate_beam(std::span<const double> t, std::span<const double> v, double omega, double zeta, double gain,
                   std::vector<double>& w, std::vector<double>* w_rate) {
  const std::size_t n = t.size();
  w.assign(n, 0.0);
  if (w_rate) w_rate->assign(n, 0.0);
  const double s = omega * omega, z = 2.0 * zeta * omega;
  // State (w, p), p = w' - g v:  w' = p + g v,  p' = -s w - z (p + g v).
  double x0 = 0.0, x1 = 0.0;
  const auto deriv = [&](double a, double b, double vin, double& da, double& db) {
    da = b + gain * vin;
    db = -s * a - z * (b + gain * vin);
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = t[i + 1] - t[i], v0 = v[i], v1 = v[i + 1], vm = 0.5 * (v0 + v1);
    double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
    deriv(x0, x1, v0, k1a, k1b);
    deriv(x0 + 0.5 * h * k1a, x1 + 0.5 * h * k1b, vm, k2a, k2b);
    deriv(x0 + 0.5 * h * k2a, x1 + 0.5 * h * k2b, vm, k3a, k3b);
    deriv(x0 + h * k3a, x1 + h * k3b, v1, k4a, k4b);
    x0 += h / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a);
    x1 += h / 6.0 * (k1b + 2 * k2b + 2 * k3b + k4b);
    w[i + 1] = x0;
    if (w_rate) (*w_rate)[i + 1] = x1 + gain * v1;
  }
}

namespace {

/// Linear interpolation of (t, y) at the increasing times tq (inside t's span).
void interpolate(std::span<const double> t, const std::vector<double>& y, std::span<const double> tq, Eigen::VectorXd& out) {
  std::size_t k = 0;
  for (std::size_t j = 0; j < tq.size(); ++j) {
    while (k + 2 < t.size() && t[k + 1] < tq[j]) ++k;
    const double a = (tq[j] - t[k]) / (t[k + 1] - t[k]);
    out(static_cast<Eigen::Index>(j)) = y[k] + (y[k + 1] - y[k]) * std::clamp(a, 0.0, 1.0);
  }
}

}  // namespace

BeamFit fit_beam(std::span<const double> t, std::span<const double> v, std::span<const double> t_cam,
                 std::span<const double> w_cam, const BeamFitOptions& options) {
  BeamFit fit;
  if (t.size() != v.size() || t_cam.size() != w_cam.size()) {
    fit.error = "series differ in length";
    return fit;
  }
  if (t.size() < 10 || t_cam.size() < 20) {
    fit.error = "too few samples (" + std::to_string(t_cam.size()) + " camera deflections)";
    return fit;
  }
  // The camera samples inside the platform's span.
  std::vector<double> tc, wc;
  for (std::size_t j = 0; j < t_cam.size(); ++j) {
    if (t_cam[j] >= t.front() && t_cam[j] <= t.back() && std::isfinite(w_cam[j])) {
      tc.push_back(t_cam[j]);
      wc.push_back(w_cam[j]);
    }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(tc.size());
  if (m < 20) {
    fit.error = "fewer than 20 camera deflections inside the encoder's time span";
    return fit;
  }
  const Eigen::Map<const Eigen::VectorXd> y(wc.data(), m);
  std::vector<double> w1;
  Eigen::VectorXd at(m);
  // Grid: g and the offset by linear least squares for each (omega, zeta).
  double best_rss = std::numeric_limits<double>::infinity();
  Eigen::Vector4d best(0, 0, 0, 0);
  Eigen::MatrixXd a(m, 2);
  a.col(1).setOnes();
  for (double f = options.min_frequency_hz; f <= options.max_frequency_hz; f *= 1.01) {
    for (double zeta : {0.005, 0.015, 0.04}) {
      const double omega = 2.0 * std::numbers::pi * f;
      simulate_beam(t, v, omega, zeta, 1.0, w1);
      interpolate(t, w1, tc, at);
      a.col(0) = at;
      const Eigen::Vector2d c = a.colPivHouseholderQr().solve(y);
      const double rss = (a * c - y).squaredNorm();
      if (rss < best_rss) {
        best_rss = rss;
        best << omega, zeta, c(0), c(1);
      }
    }
  }
  if (!std::isfinite(best_rss) || best(2) == 0.0) {
    fit.error = "the camera deflection shows no response to the platform's motion";
    return fit;
  }
  Eigen::VectorXd x = best;
  const auto eval = [&](const Eigen::VectorXd& q, Eigen::VectorXd& f) {
    simulate_beam(t, v, q(0), q(1), q(2), w1);
    interpolate(t, w1, tc, at);
    f = at.array() + q(3) - y.array();
  };
  Eigen::VectorXd steps(4);
  steps << 1e-6, 1e-4, 1e-6, 1e-6;
  NumericProblem problem(eval, static_cast<int>(m), steps);
  detail::SolverOptions so;
  so.max_evaluations = options.max_evaluations;
  const auto result = detail::minimize(problem, x, so);
  if (!std::isfinite(result.rss) || !(x(0) > 0)) {
    fit.error = "the beam fit did not converge";
    return fit;
  }
  Eigen::MatrixXd jac(m, 4);
  problem.df(x, jac);
  Eigen::VectorXd residual(m);
  problem(x, residual);
  const Eigen::VectorXd se = standard_errors(jac, residual);
  fit.omega = fitted(x(0), se(0));
  fit.zeta = fitted(x(1), se(1));
  fit.forcing_gain = fitted(x(2), se(2));
  fit.offset = fitted(x(3), se(3));
  fit.samples = static_cast<std::size_t>(m);
  fit.residual_rms = std::sqrt(result.rss / static_cast<double>(m));
  const double tss = (y.array() - y.mean()).square().sum();
  fit.r_squared = tss > 0 ? 1.0 - result.rss / tss : 0.0;
  fit.ok = true;
  return fit;
}

Estimate payload_from_d12(const Estimate& omega) {
  if (!omega.ok || !(omega.value > 0)) return missing("no first-mode frequency");
  const auto& m = kD12TableMass;
  const auto& w = kD12TableOmega;
  const double y = 1.0 / (omega.value * omega.value);
  // 1/omega^2 is linear in mass on each segment and grows with the mass.
  std::size_t k = 0;
  while (k + 2 < 7 && y > 1.0 / (w[k + 1] * w[k + 1])) ++k;
  const double y0 = 1.0 / (w[k] * w[k]), y1 = 1.0 / (w[k + 1] * w[k + 1]);
  const double slope = (m[k + 1] - m[k]) / (y1 - y0);  // kg per (s^2)
  const double mass = m[k] + (y - y0) * slope;
  const double dm_domega = slope * (-2.0 / (omega.value * omega.value * omega.value));
  return fitted(mass - kD12BeamMass, std::abs(dm_domega) * omega.std_error);
}

DelayEstimate camera_delay(std::span<const double> t, std::span<const double> t_avail) {
  DelayEstimate d;
  const std::size_t n = std::min(t.size(), t_avail.size());
  d.frames = n;
  if (n < 2) {
    d.delay = missing("fewer than 2 camera frames");
    return d;
  }
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) mean += t_avail[i] - t[i];
  mean /= static_cast<double>(n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) ss += (t_avail[i] - t[i] - mean) * (t_avail[i] - t[i] - mean);
  d.spread = std::sqrt(ss / static_cast<double>(n - 1));
  d.delay = fitted(mean, d.spread / std::sqrt(static_cast<double>(n)));
  return d;
}

Estimate accel_bias_at_rest(std::span<const double> t, std::span<const double> ax, std::span<const double> w,
                            std::span<const double> w_rate, const std::vector<bool>& rest, double block) {
  const std::size_t n = t.size();
  if (ax.size() != n || w.size() != n || w_rate.size() != n || rest.size() != n) return missing("series differ in length");
  std::vector<std::size_t> idx;
  double rest_time = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!rest[i]) continue;
    if (i > 0 && rest[i - 1]) rest_time += t[i] - t[i - 1];
    idx.push_back(i);
  }
  if (rest_time < 0.5 || idx.size() < 10) return missing("less than 0.5 s with the platform at rest");
  const Eigen::Index m = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd a(m, 3);
  Eigen::VectorXd y(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    const std::size_t i = idx[static_cast<std::size_t>(j)];
    a.row(j) << w[i], w_rate[i], 1.0;
    y(j) = ax[i];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(y);
  const double bias = c(2);
  // Batch means of bias + residual over `block` s of contiguous rest.
  const Eigen::VectorXd r = y - a.leftCols<2>() * c.head<2>();
  std::vector<double> means;
  double sum = 0, start = t[idx[0]];
  std::size_t count = 0, prev = idx[0];
  for (Eigen::Index j = 0; j < m; ++j) {
    const std::size_t i = idx[static_cast<std::size_t>(j)];
    if (i != prev + 1 && j > 0) {  // a gap in the rest: a new block
      if (count && t[prev] - start >= 0.5 * block) means.push_back(sum / static_cast<double>(count));
      sum = 0, count = 0, start = t[i];
    } else if (t[i] - start >= block) {
      means.push_back(sum / static_cast<double>(count));
      sum = 0, count = 0, start = t[i];
    }
    sum += r(j);
    ++count;
    prev = i;
  }
  if (count && t[prev] - start >= 0.5 * block) means.push_back(sum / static_cast<double>(count));
  if (means.size() < 2) return fitted(bias, kNaN);
  const double mean = std::accumulate(means.begin(), means.end(), 0.0) / static_cast<double>(means.size());
  double ss = 0;
  for (double b : means) ss += (b - mean) * (b - mean);
  const double se = std::sqrt(ss / static_cast<double>(means.size() - 1) / static_cast<double>(means.size()));
  return fitted(bias, se);
}

}  // namespace tipcast::models
