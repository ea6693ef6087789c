// What the thesis's EKF types put in place of missing camera data (section 5.2.1), and the
// platform acceleration the filter subtracts from the accelerometer.
#pragma once

#include <array>
#include <cstddef>
#include <deque>
#include <optional>

#include "tipcast/time.hpp"

namespace tipcast::fusion {

/// The last three camera deflections by capture time, extrapolated as Appendix D.14 does
/// (interp1 'spline' through three points is the parabola through them).
class CameraExtrapolator {
 public:
  /// Adds a frame; frames older than the newest are placed in order (late frames happen).
  void add(Time t, double z);
  std::size_t size() const { return n_; }
  /// The newest deflection (EKF type 1's "previous camera data").
  std::optional<double> last() const;
  /// The parabola through the last three frames at time t (a line through two, the value
  /// of one); nothing without frames.
  std::optional<double> at(Time t) const;

 private:
  std::array<Time, 3> t_{};
  std::array<double, 3> z_{};
  std::size_t n_ = 0;  // frames held, newest last
};

/// The platform's acceleration from its velocity: the least-squares slope of the velocity
/// samples over the last `window` seconds (an encoder's velocity is too coarse to
/// difference sample by sample). Lags by about half the window.
class SlopeEstimator {
 public:
  explicit SlopeEstimator(double window = 0.1) : window_(window) {}
  void add(Time t, double v);
  /// The slope (units of v per second); 0 until two samples are in.
  double slope() const { return slope_; }

 private:
  void refit();
  double window_;
  std::deque<std::pair<Time, double>> samples_;
  double slope_ = 0.0;
};

}  // namespace tipcast::fusion
