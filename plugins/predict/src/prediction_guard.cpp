#include "tipcast/predict/prediction_guard.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include <Eigen/Dense>

namespace tipcast::predict {

namespace {

constexpr double kMaxRoot = 0.999;         // the oscillation's roots: |z| <= this (it decays)
constexpr std::size_t kMinScored = 10;     // predictions scored before the guard may change its choice
constexpr std::size_t kMinFitSamples = 8;  // truths in the fit span before an oscillation is fitted
constexpr std::size_t kMaxPending = 20000;
constexpr double kMaxSteps = 2000;  // oscillation steps to a target at most
constexpr std::size_t kMaxFitPoints = 64;  // the fit's resampled points at most (truths at 1 kHz cost as much as at 30 fps)
constexpr double kRefresh = 0.02;          // s: the oscillation and the recent amplitude are refreshed at most this often

const char* candidate_name(std::size_t c) {
  switch (c) {
    case PredictionGuard::kZero: return "zero";
    case PredictionGuard::kOscillation: return "the recent damped oscillation";
    default: return "the model";
  }
}

std::string mm(double mse) {
  std::ostringstream s;
  s.precision(3);
  s << std::sqrt(std::max(0.0, mse)) * 1e3 << " mm";
  return s.str();
}

}  // namespace

PredictionGuard::PredictionGuard(const GuardParams& p) { set_params(p); }

void PredictionGuard::set_params(const GuardParams& p) {
  require_valid_fields(p);
  const bool turned_on = p.enabled && !p_.enabled;
  p_ = p;
  if (turned_on) reset();  // what it kept from before it was off would judge stale predictions
}

void PredictionGuard::reset() {
  truths_.clear();
  pending_.clear();
  osc_.reset();
  sum_sq_ = {};
  weight_ = 0.0;
  osc_truth_ = osc_sq_ = 0.0;
  last_scored_t_.reset();
  last_switch_t_.reset();
  refreshed_t_.reset();
  max_abs_ = mean_square_ = 0.0;
  chosen_ = kModel;
  scored_ = 0;
}

double PredictionGuard::fallback_share() const {
  return guarded_ > 0 ? static_cast<double>(fallen_back_) / static_cast<double>(guarded_) : 0.0;
}

double PredictionGuard::mse(std::size_t candidate) const {
  return weight_ > 0 ? sum_sq_.at(candidate) / weight_ : 0.0;
}

void PredictionGuard::observe(double t_capture, double w) {
  if (!p_.enabled) return;
  if (!std::isfinite(t_capture) || !std::isfinite(w)) {
    ++rejected_;
    return;
  }
  if (truths_.empty() || t_capture > truths_.back().first) {
    truths_.emplace_back(t_capture, w);
  } else {  // a frame captured before the newest (or at the same time: replaces it)
    auto it = std::lower_bound(truths_.begin(), truths_.end(), t_capture, [](const auto& s, double t) { return s.first < t; });
    if (it != truths_.end() && it->first == t_capture) it->second = w;
    else truths_.insert(it, {t_capture, w});
  }
  const double keep = std::max(p_.window, p_.fit) + 2.0;
  while (truths_.size() > 2 && truths_.back().first - truths_.front().first > keep) truths_.pop_front();
  score_ready();
  const double newest = truths_.back().first;
  if (!refreshed_t_ || newest - *refreshed_t_ >= kRefresh || newest < *refreshed_t_) {
    refreshed_t_ = newest;
    refresh_recent();
    fit_oscillation();
  }
}

std::optional<double> PredictionGuard::truth_at(double t) const {
  if (truths_.empty() || t < truths_.front().first || t > truths_.back().first) return std::nullopt;
  auto it = std::lower_bound(truths_.begin(), truths_.end(), t, [](const auto& s, double v) { return s.first < v; });
  if (it->first == t || it == truths_.begin()) return it->second;
  const auto& [t1, w1] = *it;
  const auto& [t0, w0] = *std::prev(it);
  return w0 + (w1 - w0) * (t - t0) / (t1 - t0);
}

void PredictionGuard::score_ready() {
  while (!pending_.empty()) {
    const Pending& q = pending_.front();
    if (!truths_.empty() && q.t_target > truths_.back().first) break;  // its truth has not arrived yet
    const auto truth = truth_at(q.t_target);
    if (truth) {
      const double decay = last_scored_t_ && q.t_target > *last_scored_t_ ? std::exp(-(q.t_target - *last_scored_t_) / p_.window) : 1.0;
      weight_ = weight_ * decay + 1.0;
      for (std::size_t c = 0; c < kCandidates; ++c) {
        const double e = q.value[c] - *truth;
        sum_sq_[c] = sum_sq_[c] * decay + e * e;
      }
      osc_truth_ = osc_truth_ * decay + q.oscillation * *truth;
      osc_sq_ = osc_sq_ * decay + q.oscillation * q.oscillation;
      if (!last_scored_t_ || q.t_target > *last_scored_t_) last_scored_t_ = q.t_target;
      ++scored_;
    }  // a target before the oldest truth kept cannot be scored: forgotten
    pending_.pop_front();
  }
}

void PredictionGuard::fit_oscillation() {
  osc_.reset();
  if (truths_.size() < kMinFitSamples) return;
  const double t_last = truths_.back().first;
  auto first = std::lower_bound(truths_.begin(), truths_.end(), t_last - p_.fit, [](const auto& s, double t) { return s.first < t; });
  const auto n = static_cast<std::size_t>(std::distance(first, truths_.end()));
  if (n < kMinFitSamples) return;
  const double span = t_last - first->first;
  if (!(span > 0)) return;
  const std::size_t points = std::min(n, kMaxFitPoints);
  const double dt = span / static_cast<double>(points - 1);
  // resampled on the mean spacing, newest first: y[k] = w(t_last - k dt)
  Eigen::VectorXd y(static_cast<Eigen::Index>(points));
  double amplitude = 0;
  for (std::size_t k = 0; k < points; ++k) {
    y(static_cast<Eigen::Index>(k)) = truth_at(t_last - static_cast<double>(k) * dt).value_or(first->second);
  }
  for (auto it = first; it != truths_.end(); ++it) amplitude = std::max(amplitude, std::abs(it->second));
  const auto rows = static_cast<Eigen::Index>(points - 2);
  Eigen::MatrixXd a(rows, 3);
  Eigen::VectorXd b(rows);
  for (Eigen::Index k = 0; k < rows; ++k) {
    a(k, 0) = y(k + 1);
    a(k, 1) = y(k + 2);
    a(k, 2) = 1.0;
    b(k) = y(k);
  }
  Eigen::Vector3d x = a.completeOrthogonalDecomposition().solve(b);
  if (!x.allFinite()) return;
  // roots of z^2 - a1 z - a2, pulled inside |z| <= kMaxRoot
  const std::complex<double> disc = std::sqrt(std::complex<double>(x(0) * x(0) + 4 * x(1), 0));
  std::complex<double> r1 = (x(0) + disc) / 2.0, r2 = (x(0) - disc) / 2.0;
  auto pull = [](std::complex<double> r) { return std::abs(r) > kMaxRoot ? r * (kMaxRoot / std::abs(r)) : r; };
  r1 = pull(r1);
  r2 = pull(r2);
  Oscillation o;
  o.a1 = (r1 + r2).real();
  o.a2 = -(r1 * r2).real();
  o.c = x(2);
  o.dt = dt;
  o.t0 = t_last;
  o.w0 = y(0);
  o.w1 = y(1);
  o.amplitude = amplitude;
  osc_ = o;
}

double PredictionGuard::oscillation_at(double t_target) const {
  if (!osc_) return 0.0;
  const Oscillation& o = *osc_;
  const double s = (t_target - o.t0) / o.dt;
  if (!std::isfinite(s)) return 0.0;
  if (s <= 0) return std::clamp(truth_at(t_target).value_or(o.w0), -o.amplitude, o.amplitude);
  const double steps = std::min(s, kMaxSteps);
  const auto n = static_cast<std::size_t>(std::floor(steps));
  double w0 = o.w0, w1 = o.w1;  // w(k), w(k - 1)
  for (std::size_t k = 0; k < n; ++k) {
    const double next = o.a1 * w0 + o.a2 * w1 + o.c;
    w1 = w0;
    w0 = next;
  }
  const double frac = steps - static_cast<double>(n);
  const double next = o.a1 * w0 + o.a2 * w1 + o.c;
  const double w = w0 + frac * (next - w0);
  return std::isfinite(w) ? std::clamp(w, -o.amplitude, o.amplitude) : 0.0;
}

void PredictionGuard::refresh_recent() {
  max_abs_ = 0;
  mean_square_ = 0;
  if (truths_.empty()) return;
  const double from = truths_.back().first - p_.window;
  double s = 0;
  std::size_t n = 0;
  for (auto it = truths_.rbegin(); it != truths_.rend() && it->first >= from; ++it, ++n) {
    max_abs_ = std::max(max_abs_, std::abs(it->second));
    s += it->second * it->second;
  }
  mean_square_ = n > 0 ? s / static_cast<double>(n) : 0.0;
}

std::size_t PredictionGuard::best_fallback() const {
  return sum_sq_[kOscillation] < sum_sq_[kZero] ? kOscillation : kZero;
}

std::optional<std::string> PredictionGuard::decide(double t_now) {
  if (!fallback_allowed_ || scored_ < kMinScored || weight_ <= 0) return std::nullopt;
  const bool may_change = !last_switch_t_ || t_now - *last_switch_t_ >= p_.dwell;
  const std::size_t best = best_fallback();
  const double model = sum_sq_[kModel], fallback = sum_sq_[best];
  const double tolerance = p_.tolerance * p_.tolerance * weight_;  // on the sums' scale
  if (chosen_ == kModel) {
    if (!may_change || !(model > p_.margin * fallback + tolerance)) return std::nullopt;
    chosen_ = best;
    last_switch_t_ = t_now;
    return "guard: the model's recent error (" + mm(model / weight_) + " RMS) exceeds " + candidate_name(best) + "'s (" +
           mm(fallback / weight_) + "): predicting " + candidate_name(best) + " until the model fits again";
  }
  if (may_change && model < p_.return_ratio * fallback + tolerance) {
    chosen_ = kModel;
    last_switch_t_ = t_now;
    return "guard: the model fits again (" + mm(model / weight_) + " RMS against " + candidate_name(best) + "'s " +
           mm(fallback / weight_) + "): predicting with the model";
  }
  chosen_ = best;  // among the fallbacks, the better one predicts (no event: the model is still out)
  return std::nullopt;
}

GuardedPrediction PredictionGuard::guard(double t_now, double t_target, double value, double variance) {
  if (!p_.enabled) return {value, variance, false, std::nullopt};
  ++guarded_;
  std::array<double, kCandidates> v{};
  bool model_ok = std::isfinite(value);
  if (!model_ok) ++rejected_;
  if (!std::isfinite(variance) || variance < 0) {
    ++rejected_;
    variance = 0.0;
  }
  double m = model_ok ? value : 0.0;
  if (!truths_.empty()) {
    const bool trusted = chosen_ == kModel && scored_ >= kMinScored && weight_ > 0 &&
                         sum_sq_[kModel] <= sum_sq_[best_fallback()] + p_.tolerance * p_.tolerance * weight_;
    const double limit = p_.bound * max_abs_ + (trusted ? std::max(p_.floor, p_.trusted_floor) : p_.floor);
    if (std::abs(m) > limit) {
      ++clamped_;
      m = std::clamp(m, -limit, limit);
    }
  }
  v[kModel] = m;
  v[kZero] = 0.0;
  // The oscillation shrunk toward zero by its least-squares gain against the truths so far
  // (discounted, in [0, 1]): where its phase or size keeps going wrong it predicts less of
  // itself. The gain is the best in hindsight; applied ahead it lags a change of regime.
  const double oscillation = oscillation_at(t_target);
  const double shrink = osc_sq_ > 0 ? std::clamp(osc_truth_ / osc_sq_, 0.0, 1.0) : 1.0;
  v[kOscillation] = shrink * oscillation;
  GuardedPrediction out;
  out.event = decide(t_now);
  if (std::isfinite(t_target)) {
    if (pending_.size() >= kMaxPending) pending_.pop_front();
    pending_.push_back({t_target, v, oscillation});
  } else {
    ++rejected_;
  }
  const std::size_t c = model_ok ? chosen_ : (chosen_ == kModel ? best_fallback() : chosen_);
  out.value = v[c];
  out.fallback = c != kModel;
  if (out.fallback) ++fallen_back_;
  const double floor_var = scored_ > 0 ? mse(c) : mean_square_;
  out.variance = c == kModel ? std::max(variance, floor_var) : floor_var;
  return out;
}

}  // namespace tipcast::predict
