#include "tipcast/devices/clock_mapper.hpp"

#include <algorithm>
#include <cmath>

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
    while (window_.size() > options_.blocks) window_.pop_front();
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

void ClockMapper::refit() {
  const double n = static_cast<double>(window_.size());
  d_ref_ = window_.back().d;
  if (window_.size() < 2) {
    offset_ = window_.back().y;
    drift_ = 0.0;
    have_fit_ = true;
    return;
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const Point& q : window_) {
    const double x = q.d - d_ref_;
    sx += x;
    sy += q.y;
    sxx += x * x;
    sxy += x * q.y;
  }
  const double den = n * sxx - sx * sx;
  drift_ = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
  offset_ = (sy - drift_ * sx) / n;
  have_fit_ = true;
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
