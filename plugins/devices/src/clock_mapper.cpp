#include "tipcast/devices/clock_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tipcast::devices {

void ClockMapper::reset() {
  window_.clear();
  have_block_ = false;
  have_fit_ = false;
  drift_ = 0.0;
  offset_ = 0.0;
  d_ref_ = 0.0;
}

void ClockMapper::add(double device_s, double host_s) {
  const Point p{device_s, host_s - device_s};
  const auto index = static_cast<long long>(std::floor(device_s / options_.block_s));
  if (!have_block_) {
    have_block_ = true;
    block_index_ = index;
    block_min_ = p;
  } else if (index != block_index_) {
    window_.push_back(block_min_);
    while (window_.size() > static_cast<std::size_t>(options_.blocks)) window_.pop_front();
    refit();
    block_index_ = index;
    block_min_ = p;
  } else if (p.y < block_min_.y) {
    block_min_ = p;
  }
  if (!have_fit_) {  // no complete block yet: the least delay seen, no drift
    d_ref_ = block_min_.d;
    offset_ = block_min_.y;
  }
}

namespace {
struct Line {
  double offset, drift;
};
/// Least squares over the points with `use` set.
template <class Points>
Line fit(const Points& pts, const std::vector<bool>& use, double d_ref) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!use[i]) continue;
    const double x = pts[i].d - d_ref;
    n += 1;
    sx += x;
    sy += pts[i].y;
    sxx += x * x;
    sxy += x * pts[i].y;
  }
  const double den = n * sxx - sx * sx;
  const double drift = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
  return Line{n > 0 ? (sy - drift * sx) / n : 0.0, drift};
}
}  // namespace

void ClockMapper::refit() {
  d_ref_ = window_.back().d;
  have_fit_ = true;
  if (window_.size() < 2) {
    offset_ = window_.back().y;
    drift_ = 0.0;
    return;
  }
  // A block in which no frame came through quickly (the host was busy for all of it) lies
  // above the envelope; delays are never negative, so such outliers are always above.
  // Fit, keep the blocks on or below the median residual, fit again (twice).
  std::vector<bool> use(window_.size(), true);
  Line line = fit(window_, use, d_ref_);
  for (int pass = 0; pass < 2 && window_.size() >= 4; ++pass) {
    std::vector<double> r(window_.size());
    for (std::size_t i = 0; i < window_.size(); ++i) r[i] = window_[i].y - (line.offset + line.drift * (window_[i].d - d_ref_));
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (std::size_t i = 0; i < window_.size(); ++i) use[i] = r[i] <= median;
    line = fit(window_, use, d_ref_);
  }
  offset_ = line.offset;
  drift_ = line.drift;
}

double ClockMapper::to_host(double device_s) const {
  double y = offset_ + drift_ * (device_s - d_ref_);
  // Never later than what the current block has shown to be possible.
  if (have_block_) {
    const double at_block = offset_ + drift_ * (block_min_.d - d_ref_);
    if (block_min_.y < at_block) y -= at_block - block_min_.y;
  }
  return device_s + y;
}

}  // namespace tipcast::devices
