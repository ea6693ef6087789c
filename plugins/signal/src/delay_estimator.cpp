#include "tipcast/signal/delay_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tipcast::signal {

DelayEstimator::DelayEstimator(const DelayEstimatorParams& p) : p_(p) {
  require_valid_fields(p_);  // the described ranges, then validate(): the lag grid
  const std::size_t n = p_.lag_count();
  for (std::size_t i = 0; i < n; ++i) lags_.push_back(p_.min_delay + static_cast<double>(i) * p_.resolution);
  ab_.assign(n, 0.0);
  a_.assign(n, 0.0);
  aa_.assign(n, 0.0);
  scratch_.assign(n, 0.0);
}

void DelayEstimator::add_reference(double t, double value) {
  const double area = reference_.empty() ? 0.0
                                         : integral_.back() + 0.5 * (t - reference_.back().first) * (value + reference_.back().second);
  reference_.emplace_back(t, value);
  integral_.push_back(area);
  // Keep what the oldest queued measurement (or the next one) can need.
  const double oldest_needed =
      (pending_.empty() ? t : std::min(t, pending_.front().first)) - p_.max_delay - p_.detrend - 1.0;
  while (reference_.size() > 2 && reference_[1].first < oldest_needed) {
    reference_.pop_front();
    integral_.pop_front();
  }
}

std::optional<double> DelayEstimator::integral_at(double t) const {
  if (reference_.empty() || t < reference_.front().first || t > reference_.back().first) return std::nullopt;
  auto it = std::lower_bound(reference_.begin(), reference_.end(), t,
                             [](const std::pair<double, double>& s, double v) { return s.first < v; });
  const auto i = static_cast<std::size_t>(it - reference_.begin());
  if (it->first == t || i == 0) return integral_[i];
  const auto& lo = reference_[i - 1];
  const double u = t - lo.first;
  // Exact integral of the linear interpolant from sample i - 1 to t.
  const double slope = (it->second - lo.second) / (it->first - lo.first);
  return integral_[i - 1] + u * (lo.second + 0.5 * slope * u);
}

std::optional<double> DelayEstimator::detrended_at(double t) const {
  const auto v = reference_at(t);
  if (!v || p_.detrend <= 0) return v;
  const auto hi = integral_at(t + 0.5 * p_.detrend), lo = integral_at(t - 0.5 * p_.detrend);
  if (!hi || !lo) return std::nullopt;
  return *v - (*hi - *lo) / p_.detrend;
}

std::optional<double> DelayEstimator::reference_at(double t) const {
  if (reference_.empty() || t < reference_.front().first || t > reference_.back().first) return std::nullopt;
  auto it = std::lower_bound(reference_.begin(), reference_.end(), t,
                             [](const std::pair<double, double>& s, double v) { return s.first < v; });
  if (it->first == t || it == reference_.begin()) return it->second;
  const auto& hi = *it;
  const auto& lo = *(it - 1);
  return lo.second + (hi.second - lo.second) * (t - lo.first) / (hi.first - lo.first);
}

std::size_t DelayEstimator::add_measurement(double s, double value) {
  pending_.emplace_back(s, value);
  if (p_.detrend > 0) camera_.emplace_back(s, value);
  return update();
}

std::size_t DelayEstimator::update() {
  std::size_t n = 0;
  const double half = 0.5 * p_.detrend;
  while (!pending_.empty() && !reference_.empty() &&
         reference_.back().first >= pending_.front().first - p_.min_delay + half &&
         (half == 0 || pending_.back().first >= pending_.front().first + half)) {
    auto [s, b] = pending_.front();
    pending_.pop_front();
    if (reference_.front().first > s - p_.max_delay - half) {
      ++uncovered_;
      continue;
    }
    if (half > 0) {
      // The camera's own centred mean; drop samples no later measurement can need.
      while (!camera_.empty() && camera_.front().first < s - half) camera_.pop_front();
      double sum = 0;
      std::size_t count = 0;
      for (const auto& [cs, cv] : camera_) {
        if (cs > s + half) break;
        sum += cv;
        ++count;
      }
      b -= sum / static_cast<double>(count);
    }
    fold(s, b);
    ++n;
  }
  return n;
}

void DelayEstimator::fold(double s, double b) {
  recent_.push_back(s);
  while (recent_.front() < s - p_.window) recent_.pop_front();
  const double m = static_cast<double>(std::min(recent_.size(), folded_ + 1));  // M, this sample included
  const double k = p_.k;
  const double w = k / ((1 - k) * (m - 1) + k);  // eq. 5.22 with P = 1
  for (std::size_t i = 0; i < lags_.size(); ++i) {
    const double a = *detrended_at(s - lags_[i]);
    ab_[i] += w * (a * b - ab_[i]);
    a_[i] += w * (a - a_[i]);
    aa_[i] += w * (a * a - aa_[i]);
  }
  b_ += w * (b - b_);
  bb_ += w * (b * b - bb_);
  ++folded_;
}

std::optional<DelayEstimate> DelayEstimator::estimate() const {
  if (folded_ < static_cast<std::size_t>(p_.min_samples)) return std::nullopt;
  const double var_b = bb_ - b_ * b_;
  std::vector<double>& c = scratch_;
  for (std::size_t i = 0; i < lags_.size(); ++i) {
    if (p_.normalise) {
      const double var_a = aa_[i] - a_[i] * a_[i];
      const double denom = std::sqrt(std::max(var_a, 0.0) * std::max(var_b, 0.0));
      c[i] = denom > 0 ? (ab_[i] - a_[i] * b_) / denom : 0.0;
    } else {
      c[i] = ab_[i];
    }
  }
  const std::size_t best = static_cast<std::size_t>(std::max_element(c.begin(), c.end()) - c.begin());
  DelayEstimate e;
  e.samples = folded_;
  e.peak = c[best];
  e.delay = lags_[best];
  if (best > 0 && best + 1 < c.size()) {
    const double y0 = c[best - 1], y1 = c[best], y2 = c[best + 1];
    const double denom = y0 - 2 * y1 + y2;
    if (denom < 0) {
      const double offset = 0.5 * (y0 - y2) / denom;  // within +-1/2 step at a true maximum
      e.delay += std::clamp(offset, -0.5, 0.5) * p_.resolution;
      e.peak = y1 - 0.25 * (y0 - y2) * offset;
    }
  }
  if (p_.normalise && e.peak < p_.min_correlation) return std::nullopt;
  return e;
}

}  // namespace tipcast::signal
