#include "tipcast/fusion/fill_sources.hpp"

#include <algorithm>

namespace tipcast::fusion {

void CameraExtrapolator::add(Time t, double z) {
  // Insert by time into the (at most) three newest frames, dropping the oldest.
  std::array<std::pair<Time, double>, 4> all;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n_; ++i) all[m++] = {t_[i], z_[i]};
  for (std::size_t i = 0; i < m; ++i) {
    if (all[i].first == t) return;  // a duplicate adds nothing
  }
  all[m++] = {t, z};
  std::sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(m), [](auto& a, auto& b) { return a.first < b.first; });
  const std::size_t keep = std::min<std::size_t>(3, m);
  for (std::size_t i = 0; i < keep; ++i) {
    t_[i] = all[m - keep + i].first;
    z_[i] = all[m - keep + i].second;
  }
  n_ = keep;
}

std::optional<double> CameraExtrapolator::last() const {
  if (n_ == 0) return std::nullopt;
  return z_[n_ - 1];
}

std::optional<double> CameraExtrapolator::at(Time t) const {
  if (n_ == 0) return std::nullopt;
  const double x = time_to_seconds(t - t_[n_ - 1]);
  if (n_ == 1) return z_[0];
  const double x0 = time_to_seconds(t_[0] - t_[n_ - 1]), x1 = time_to_seconds(t_[1] - t_[n_ - 1]);
  if (n_ == 2) return z_[1] + (z_[1] - z_[0]) / (0.0 - x0) * x;
  // Lagrange through (x0, z0), (x1, z1), (0, z2), times relative to the newest frame.
  const double x2 = 0.0;
  const double l0 = (x - x1) * (x - x2) / ((x0 - x1) * (x0 - x2));
  const double l1 = (x - x0) * (x - x2) / ((x1 - x0) * (x1 - x2));
  const double l2 = (x - x0) * (x - x1) / ((x2 - x0) * (x2 - x1));
  return l0 * z_[0] + l1 * z_[1] + l2 * z_[2];
}

void SlopeEstimator::add(Time t, double v) {
  if (!samples_.empty() && t <= samples_.back().first) return;  // out of order: ignored
  samples_.emplace_back(t, v);
  const Time span = seconds_to_time(window_);
  while (samples_.size() > 2 && t - samples_.front().first > span) samples_.pop_front();
  refit();
}

void SlopeEstimator::refit() {
  const std::size_t n = samples_.size();
  if (n < 2) return;
  const Time t0 = samples_.back().first;
  double st = 0, sv = 0, stt = 0, stv = 0;
  for (const auto& [t, v] : samples_) {
    const double x = time_to_seconds(t - t0);
    st += x;
    sv += v;
    stt += x * x;
    stv += x * v;
  }
  const double dn = static_cast<double>(n);
  const double den = dn * stt - st * st;
  if (den > 0) slope_ = (dn * stv - st * sv) / den;
}

}  // namespace tipcast::fusion
