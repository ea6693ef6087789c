// The windowed recalculation of the modelled vibration (thesis section 6.4.3): "every
// windowed frame for the period of previous one cycle of vibration is then used to
// recalculate and update the modelled vibration". Here: once per cycle, the model's error
// against the camera frames captured over the last cycle is fitted by an offset and a
// sinusoid at the beam's frequency, and the modelled deflection is corrected by that fit
// carried on in time. Only camera frames and the model enter the fit (not the filter's
// estimate), so the correction cannot feed back on itself.
#pragma once

#include <deque>
#include <optional>

#include "tipcast/time.hpp"

namespace tipcast::fusion {

class ModelRecalculation {
 public:
  /// `omega`: the beam's frequency (rad/s); the window is one cycle, 2 pi / omega.
  explicit ModelRecalculation(double omega);
  /// The model's deflection at t (kept for one window and a bit, to meet late frames).
  void add_model(Time t, double w);
  /// A camera frame captured at t; refits when a window has passed since the last fit.
  void add_camera(Time t, double z);
  /// The modelled deflection at t, corrected (the model's newest value, plus the fit).
  std::optional<double> at(Time t) const;
  double window() const { return window_; }

 private:
  std::optional<double> model_at(Time t) const;
  void refit(Time now);

  double omega_, window_;
  std::deque<std::pair<Time, double>> model_, frames_;  // frames_: (t, camera - model)
  std::optional<double> last_model_;
  Time last_fit_ = 0, fit_origin_ = 0;
  double offset_ = 0.0, cos_ = 0.0, sin_ = 0.0;
  bool fitted_ = false;
};

}  // namespace tipcast::fusion
