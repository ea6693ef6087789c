// Capture-delay estimation by cross-correlation (thesis section 5.1.3, eq. 5.15-5.22).
//
// x_a is the fast reference (the accelerometer-derived displacement, available at once),
// x_b the slow, late measurement (the camera-derived deflection) placed at the time the
// computer knows for it (its arrival, or whatever stamp the caller chooses). If x_b(s) =
// z(s - n_o) and x_a(s) = z(s) + noise, the correlation over lags m
//
//   C(m) = 1/M sum_n x_b(s_n) x_a(s_n - m)                                  (eq. 5.18)
//
// peaks at m = n_o (eq. 5.19-5.20). The lags are a grid from min_delay to max_delay in steps
// of `resolution`; the reference is interpolated linearly at s_n - m, so x_b needs no fixed
// rate (the camera runs at 57-60 fps and drops frames). The window M is the number of
// measurements within the last `window` seconds (it should cover at least one vibration
// period). When P new measurements arrive the correlation is updated recursively with the
// recency weight k (eq. 5.21 for k = 1/2, eq. 5.22 in general):
//
//   C(m) <- C_old(m) + kP / ((1 - k)(M - P) + kP) (C_new(m) - C_old(m)),   0 < k <= 1
//
// (here P = 1: each measurement is folded in as it arrives; while fewer than M have
// arrived, M is the number so far, so with k = 1/2 the start is an exact running mean).
// The delay is the arg-max of C over the grid (eq. after 5.22), refined between grid points
// by the parabola through the peak and its two neighbours.
//
// `normalise` (default on) applies the same recursion to the means and mean squares of x_a
// at each lag and of x_b, and maximises the correlation coefficient
// (E[ab] - E[a] E[b]) / sqrt(var a var b) instead of the raw E[ab]: the accelerometer-only
// displacement carries a slowly drifting offset that the raw product would follow, which
// shifts the peak of eq. 5.18 (the thesis removes the mean before correlating, Appendix D.7).
//
// `detrend` (s, default 0.3, about one period of the beam's first mode; 0 = off) removes drift and slow motion before correlating: each
// signal is replaced by its difference from its own centred mean over `detrend` seconds,
// x(t) - mean(x over [t - D/2, t + D/2]) (for the camera the mean of its samples in that
// span). The same zero-phase high-pass on both signals leaves the cross-spectrum's phase
// alone, so it moves no peak; a drift linear in t vanishes, a quadratic one becomes a
// constant (which the normalisation removes), and what is left is the vibration. It needs
// D/2 of both signals past a measurement before that measurement is folded in, so estimates
// come D/2 later (the node's `aligned` output does not wait).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "tipcast/sdk/params.hpp"

namespace tipcast::signal {

struct DelayEstimatorParams {
  double min_delay = 0.0;      ///< s, smallest lag searched
  double max_delay = 0.25;     ///< s, largest lag searched
  double resolution = 0.0005;  ///< s, lag grid step
  double window = 4.0;         ///< s, M = measurements within this span
  double k = 0.5;              ///< recency weight of eq. 5.22 (1/2: eq. 5.21)
  bool normalise = true;       ///< maximise the correlation coefficient, not the raw product
  std::int64_t min_samples = 30;  ///< measurements folded in before an estimate is given
  double min_correlation = 0.5;  ///< normalised peak below this: no estimate (when normalise)
  double detrend = 0.3;          ///< s, centred-mean removal from both signals (0: none)

  /// The most lags the grid may have (memory and time per measurement grow with it).
  static constexpr std::size_t kMaxLags = 100000;

  static void describe(FieldList<DelayEstimatorParams>& f) {
    using P = DelayEstimatorParams;
    f.field(&P::min_delay, "min_delay", "smallest delay searched").unit("s").range(-10, 10);
    f.field(&P::max_delay, "max_delay", "largest delay searched").unit("s").range(-10, 10);
    f.field(&P::resolution, "resolution", "lag grid step").unit("s").range(1e-6, 1);
    f.field(&P::window, "window", "correlation window (M: camera values within it)").unit("s").range(1e-3, 1e4);
    f.field(&P::k, "k", "recency weight of eq. 5.22 (0.5: eq. 5.21)").range(1e-6, 1);
    f.field(&P::normalise, "normalise", "maximise the correlation coefficient instead of the raw product");
    f.field(&P::min_samples, "min_samples", "camera values before a delay is given").range(3, 1e9);
    f.field(&P::min_correlation, "min_correlation", "normalised peak needed for an estimate").range(-1, 1);
    f.field(&P::detrend, "detrend", "centred-mean removal span applied to both signals (0: none)").unit("s").range(0, 100);
  }

  /// Lags of the grid min_delay, min_delay + resolution, ... up to max_delay.
  std::size_t lag_count() const {
    return static_cast<std::size_t>(std::floor((max_delay - min_delay) / resolution + 1e-9)) + 1;
  }

  /// The lag grid must be an interval (max_delay above min_delay) of at most kMaxLags steps.
  std::optional<FieldProblem> validate() const {
    if (!(max_delay > min_delay)) return FieldProblem{"max_delay", "must exceed min_delay"};
    if (!(resolution > 0)) return FieldProblem{"resolution", "must be positive"};
    if (lag_count() > kMaxLags) {
      return FieldProblem{"resolution", "gives more than 100000 lags from min_delay to max_delay; make it coarser"};
    }
    return std::nullopt;
  }
};

struct DelayEstimate {
  double delay = 0.0;   ///< s
  double peak = 0.0;    ///< C at the peak (correlation coefficient when normalised)
  std::size_t samples = 0;
};

class DelayEstimator {
 public:
  explicit DelayEstimator(const DelayEstimatorParams& p = {});

  /// Adds a reference sample; times must increase (the caller checks).
  void add_reference(double t, double value);
  /// Queues a measurement at time s; it is folded in once the reference reaches
  /// s - min_delay. Returns the number of measurements folded in by this call and the
  /// ones still queued that the reference now covers.
  std::size_t add_measurement(double s, double value);
  /// Folds in queued measurements the reference now covers (call after add_reference).
  std::size_t update();

  /// The current estimate, once min_samples measurements are in (and, normalised, the peak
  /// reaches min_correlation).
  std::optional<DelayEstimate> estimate() const;
  /// Measurements skipped because the reference did not reach back to s - max_delay.
  std::uint64_t uncovered() const { return uncovered_; }
  std::size_t lag_count() const { return lags_.size(); }
  const DelayEstimatorParams& params() const { return p_; }
  /// The reference interpolated at t (nothing outside its span).
  std::optional<double> reference_at(double t) const;
  /// The reference as correlated: minus its centred mean over `detrend` when that is on.
  std::optional<double> detrended_at(double t) const;

 private:
  void fold(double s, double b);
  std::optional<double> integral_at(double t) const;
  DelayEstimatorParams p_;
  std::vector<double> lags_;
  std::deque<std::pair<double, double>> reference_;  ///< (t, value)
  std::deque<double> integral_;                      ///< trapezoidal integral of the reference up to each sample
  std::deque<std::pair<double, double>> pending_;    ///< (s, value)
  std::deque<std::pair<double, double>> camera_;     ///< (s, value) kept for the camera's centred means
  std::deque<double> recent_;                        ///< times of folded measurements in the window
  std::vector<double> ab_, a_, aa_;                  ///< per lag
  mutable std::vector<double> scratch_;
  double b_ = 0, bb_ = 0;
  std::size_t folded_ = 0;
  std::uint64_t uncovered_ = 0;
};

}  // namespace tipcast::signal
