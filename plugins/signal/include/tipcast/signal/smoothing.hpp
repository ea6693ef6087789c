// The three windowed smoothing filters the thesis compares with the low-pass filter
// (section 4.1.1, Table 4.1; Appendix C): moving average, Savitzky-Golay and Lowess, as
// streaming filters over the last `window` samples.
//
// Each filter keeps the last `window` samples and, once it has them all, gives one output
// per input sample: the smoothed value at a chosen point of the window,
//   causal   the newest sample (no delay; the fit is extrapolated to the window's end), or
//   centred  the middle sample (window odd: delay (window - 1) / 2 samples; the node stamps
//            the output with that sample's own time, so the delay shows in the timestamps).
// A centred moving average, Savitzky-Golay and Lowess are what MATLAB's smooth() computes
// away from the ends of a batch.
//
//   moving average   mean of the window (the evaluation point only changes the stamp)
//   Savitzky-Golay   least-squares polynomial of order p through the window, evaluated at
//                    the point: a fixed FIR filter, coefficients savitzky_golay_coefficients()
//   Lowess           locally weighted linear regression (Cleveland 1979), tricube weights
//                    w_i = (1 - (|i - i0| / d)^3)^3 with d the distance from the point to the
//                    window's farthest sample (which so gets weight 0, as in MATLAB's
//                    smooth(..., 'lowess')); optional robust iterations re-weight
//                    each sample by the bisquare of its residual over 6 median |residual|
//                    (MATLAB's 'rlowess'). Non-robust Lowess is also a fixed FIR filter.
#pragma once

#include <cstddef>
#include <vector>

namespace tipcast::signal {

enum class EvalPoint { causal, centred };

/// Samples of delay of the value a filter over `window` samples gives at `point`.
inline std::size_t eval_delay(std::size_t window, EvalPoint point) {
  return point == EvalPoint::causal ? 0 : (window - 1) / 2;
}

/// Weights h (oldest sample first) with sum h_i x_i the value at `point` of the
/// least-squares polynomial of `order` through `window` samples. Throws
/// std::invalid_argument unless order < window and window >= 1.
std::vector<double> savitzky_golay_coefficients(std::size_t window, int order, EvalPoint point);

/// Weights (oldest first) of non-robust Lowess over `window` samples at `point`.
std::vector<double> lowess_coefficients(std::size_t window, EvalPoint point);

/// Robust Lowess at `point` of the samples y (oldest first), `iterations` re-weightings.
double robust_lowess(const std::vector<double>& y, EvalPoint point, int iterations, std::vector<double>& scratch);

/// A ring of the last `n` samples.
class SampleWindow {
 public:
  explicit SampleWindow(std::size_t n = 1) : data_(n, 0.0) {}
  void push(double x) {
    data_[head_] = x;
    head_ = head_ + 1 == data_.size() ? 0 : head_ + 1;
    if (count_ < data_.size()) ++count_;
  }
  bool full() const { return count_ == data_.size(); }
  std::size_t size() const { return data_.size(); }
  /// Sample i of the window, 0 the oldest (valid once full()).
  double operator[](std::size_t i) const {
    const std::size_t k = head_ + i;
    return data_[k >= data_.size() ? k - data_.size() : k];
  }
  /// sum h_i x_i, oldest first.
  double dot(const std::vector<double>& h) const;
  void clear() {
    head_ = count_ = 0;
  }

 private:
  std::vector<double> data_;
  std::size_t head_ = 0, count_ = 0;
};

/// Running mean of the last `window` samples (re-summed every `window` samples so rounding
/// cannot accumulate).
class MovingAverage {
 public:
  explicit MovingAverage(std::size_t window = 1) : ring_(window) {}
  /// Pushes x; true once the window is full (then value() is the mean).
  bool push(double x);
  double value() const { return sum_ / static_cast<double>(ring_.size()); }

 private:
  SampleWindow ring_;
  double sum_ = 0.0, oldest_ = 0.0;
  std::size_t since_resum_ = 0;
};

/// An FIR filter over the window (Savitzky-Golay, non-robust Lowess).
class WindowFir {
 public:
  WindowFir() = default;
  explicit WindowFir(std::vector<double> h) : h_(std::move(h)), ring_(h_.size()) {}
  bool push(double x) {
    ring_.push(x);
    return ring_.full();
  }
  double value() const { return ring_.dot(h_); }

 private:
  std::vector<double> h_;
  SampleWindow ring_;
};

}  // namespace tipcast::signal
