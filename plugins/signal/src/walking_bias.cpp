#include "tipcast/signal/walking_bias.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tipcast::signal {

WalkingBiasRemover::WalkingBiasRemover(const WalkingBiasParams& p) : p_(p) {
  require_valid_fields(p_);  // window >= 2, 1 <= step <= window, thresholds >= 0
  window_n_ = static_cast<std::size_t>(p_.window);
  step_n_ = static_cast<std::size_t>(p_.step);
}

bool WalkingBiasRemover::push(double x, std::vector<double>& block) {
  window_.push_back(x);
  sum_ += x;
  sum_sq_ += x * x;
  if (window_.size() > window_n_) {
    const double old = window_.front();
    window_.pop_front();
    sum_ -= old;
    sum_sq_ -= old * old;
  }
  // Re-sum now and then so that rounding in the running sums cannot build up.
  if (++since_resum_ >= 4 * window_n_) {
    since_resum_ = 0;
    sum_ = sum_sq_ = 0;
    for (double v : window_) sum_ += v, sum_sq_ += v * v;
  }
  if (++in_block_ < step_n_) return false;
  in_block_ = 0;
  block.assign(window_.end() - static_cast<std::ptrdiff_t>(step_n_), window_.end());
  if (window_.size() < window_n_) {
    last_ = BiasDecision::warming_up;
    return true;
  }
  const double n = static_cast<double>(window_.size());
  const double mean = sum_ / n;
  // Sample standard deviation (MATLAB's std, n - 1).
  const double var = std::max(0.0, (sum_sq_ - n * mean * mean) / (n - 1));
  if (std::sqrt(var) < p_.std_threshold) {
    if (std::fabs(mean) < p_.mean_threshold) {
      last_ = BiasDecision::zero;
      block.assign(step_n_, 0.0);
    } else {
      last_ = BiasDecision::constant;
      block.assign(step_n_, mean);
    }
  } else {
    last_ = BiasDecision::changing;
  }
  return true;
}

}  // namespace tipcast::signal
