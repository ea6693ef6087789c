#include "tipcast/odometry/encoder.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace tipcast::odometry {

EncoderOdometry::EncoderOdometry(const EncoderParams& p)
    : p_(p), metres_per_count_(std::numbers::pi * p.wheel_diameter / p.counts_per_rev) {
  require_valid_fields(p_);
  if (p_.reverse) metres_per_count_ = -metres_per_count_;
}

void EncoderOdometry::set_velocity_timing(double zero_after, double window) {
  EncoderParams q = p_;
  q.zero_after = zero_after;
  q.window = window;
  require_valid_fields(q);
  p_ = q;
}

std::optional<EncoderReading> EncoderOdometry::add(double t, std::int64_t count) {
  error_ = EncoderError::none;
  if (!std::isfinite(t) || (started_ && !(t > last_t_))) {
    error_ = EncoderError::out_of_order;
    return std::nullopt;
  }
  const std::int64_t range = p_.counter_bits > 0 ? (std::int64_t{1} << p_.counter_bits) : 0;
  if (range && (count < 0 || count >= range)) {
    error_ = EncoderError::out_of_range;
    return std::nullopt;
  }
  if (!started_) {
    started_ = true;
    last_t_ = t;
    last_raw_ = count;
    changes_.push_back({t, 0});
    return EncoderReading{0.0, 0.0, 0};
  }
  std::int64_t delta = count - last_raw_;
  if (range) {
    delta = ((delta % range) + range) % range;  // [0, range)
    if (delta >= range / 2) delta -= range;      // signed
  }
  last_raw_ = count;
  last_t_ = t;
  if (delta != 0) {
    unwrapped_ += delta;
    changes_.push_back({t, unwrapped_});
    // Keep the newest change at least `window` before this one as the reference.
    while (changes_.size() > 2 && changes_[1].t <= t - p_.window) changes_.pop_front();
    const Change& ref = changes_.front();
    velocity_ = (unwrapped_ - ref.counts) * metres_per_count_ / (t - ref.t);
  } else if (t - changes_.back().t >= p_.zero_after) {
    velocity_ = 0;
    // A new start: the reference is this still moment, not a change long ago.
    changes_.clear();
    changes_.push_back({t, unwrapped_});
  }
  return EncoderReading{unwrapped_ * metres_per_count_, velocity_, unwrapped_};
}

std::int64_t QuadratureDecoder::add(bool a, bool b) {
  static constexpr int kPhase[2][2] = {{0, 3}, {1, 2}};  // [a][b]
  const int phase = kPhase[a][b];
  if (phase_ < 0) {
    phase_ = phase;
    return count_;
  }
  const int step = (phase - phase_ + 4) % 4;
  const int from = phase_;
  phase_ = phase;
  if (step == 0) return count_;
  if (step == 2) {
    ++illegal_;
    return count_;
  }
  const int dir = step == 1 ? 1 : -1;
  // The edge crossed lies between phases lo and lo + 1 (mod 4).
  const int lo = dir > 0 ? from : phase;
  switch (decoding_) {
    case Decoding::x4:
      count_ += dir;
      break;
    case Decoding::x2:  // A changes between phases 0-1 and 2-3
      if (lo == 0 || lo == 2) count_ += dir;
      break;
    case Decoding::x1:  // A's edge while B is low: between phases 0 and 1
      if (lo == 0) count_ += dir;
      break;
  }
  return count_;
}

}  // namespace tipcast::odometry
