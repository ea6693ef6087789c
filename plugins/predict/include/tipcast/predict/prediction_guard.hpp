// The prediction guard (issue 19 part 2): a predictor is never worse than predicting zero,
// and its variance says how wrong it is.
//
//   model's prediction (t_target, value, variance) --> [PredictionGuard] --> GuardedPrediction
//   delayed truth (camera deflection at capture time) --> observe()            (value, variance,
//                                                                               fallback, event)
//
// The guard keeps every prediction it is given until the delayed truth at its target time
// has arrived (camera frames arrive a camera lag late; the truth at t_target is the linear
// interpolation between the frames around it). It then scores, with the same truth:
//   - the model: the predictor's value, clamped to the bound below;
//   - zero;
//   - a damped oscillation: an AR(2) model with a constant,
//       w_k = a1 w_(k-1) + a2 w_(k-2) + c,
//     fitted by least squares to the last `guard_fit` s of truths resampled on their mean
//     spacing, its roots pulled inside |z| <= 0.999 (it cannot grow), run from the newest
//     truth to the target and clamped to the largest |w| of the recent truths (it cannot
//     extrapolate beyond what was seen), then shrunk toward zero by its least-squares gain
//     against the truths, sum(truth x oscillation) / sum(oscillation^2) in [0, 1] discounted
//     as the errors are (issue 19: where the drive keeps changing it was often of the wrong
//     sign, and the fallback scored worse than zero).
// Each candidate's squared errors are summed discounted with time constant `guard_window`
// s (by target time); their ratio is the candidates' relative mean squared error.
//
// Choice (hysteresis and a minimum dwell, `guard_dwell` s between changes): the model
// predicts until its discounted MSE exceeds `guard_margin` times the best fallback's plus
// guard_tolerance^2; the best fallback (lower MSE of zero and the oscillation) then
// predicts until the model's MSE is below `guard_return` times the best fallback's plus
// guard_tolerance^2. The tolerance keeps differences at the camera's noise (a platform at
// rest) from throwing the model out just before a start. Each change gives one `event`.
//
// Bound (every extrapolation): the model's |value| is clamped to
//   guard_bound * max |w| over the last guard_window s of truths + guard_floor
// (a parabola, D.14's type 3, cannot run away); without any truth yet, nothing is clamped.
// While the model is trusted (chosen, and its discounted squared error at most the best
// fallback's plus guard_tolerance^2), the floor is guard_trusted_floor (5 cm) instead: a
// model that has been right at rest may foresee the start it is about to see (the truths
// of the last seconds, at rest, say nothing of its size); a model found wrong is cut to
// 3 times what the camera showed plus 5 mm at once.
//
// Variance (95 % interval +-1.96 sqrt(variance) honest): the chosen candidate's discounted
// mean squared error, or the model's own variance if that is larger (model chosen);
// before anything is scored, at least the recent truths' mean square (what zero would
// make).
//
// Bad input: a non-finite truth is refused (counted, rejected()); a non-finite model value
// is replaced by the best fallback's for that prediction (counted), a non-finite or
// negative variance is replaced by the chosen candidate's MSE. Nothing non-finite leaves
// the guard while it is enabled.
//
// `guard: false` (enabled == false): guard() returns value and variance unchanged, never an
// event, keeps nothing: the predictor's own algorithm, exactly.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "tipcast/sdk/params.hpp"

namespace tipcast::predict {

/// The guard's parameters, declared by every guarded predictor (their names start with
/// `guard` so they cannot collide with a predictor's own).
struct GuardParams {
  bool enabled = true;        ///< "guard": false = the predictor's own algorithm, untouched
  double window = 3.0;        ///< s, time constant of the discounted squared errors
  double margin = 1.1;        ///< model MSE / best fallback's above which the fallback predicts
  double return_ratio = 0.8;  ///< model MSE / best fallback's below which the model predicts again
  double dwell = 1.0;         ///< s, least time between two changes
  double fit = 1.5;           ///< s of truths the damped oscillation is fitted to
  double bound = 3.0;         ///< model's |value| at most bound * recent max |w| + floor
  double floor = 0.005;       ///< m, added to the bound
  double tolerance = 1e-4;    ///< m RMS: errors this small are not held against the model (5x the thesis camera's noise)
  double trusted_floor = 0.05;  ///< m, the floor instead of `floor` while the model fits at least as well as the fallbacks

  static void describe(FieldList<GuardParams>& f) {
    f.field(&GuardParams::enabled, "guard",
            "guard the prediction: fall back to zero or the recent damped oscillation when the model explains the camera "
            "worse, bound it, make its variance honest (false: the thesis's algorithm exactly)")
        .runtime();
    f.field(&GuardParams::window, "guard_window", "time constant of the guard's discounted squared errors")
        .unit("s")
        .range(0.1, 60)
        .runtime();
    f.field(&GuardParams::margin, "guard_margin",
            "the fallback predicts when the model's recent mean squared error exceeds this times the best fallback's")
        .range(1, 100)
        .runtime();
    f.field(&GuardParams::return_ratio, "guard_return",
            "the model predicts again when its recent mean squared error is below this times the best fallback's")
        .range(0.01, 1)
        .runtime();
    f.field(&GuardParams::dwell, "guard_dwell", "least time between two changes of the guard's choice").unit("s").range(0, 60).runtime();
    f.field(&GuardParams::fit, "guard_fit", "span of recent camera truths the damped-oscillation fallback is fitted to")
        .unit("s")
        .range(0.2, 10)
        .runtime();
    f.field(&GuardParams::bound, "guard_bound", "the model's |prediction| is clamped to this times the recent largest |truth| plus guard_floor")
        .range(1, 1000)
        .runtime();
    f.field(&GuardParams::floor, "guard_floor", "added to the guard's bound on |prediction|").unit("m").range(0, 10).runtime();
    f.field(&GuardParams::trusted_floor, "guard_trusted_floor",
            "the floor of the bound while the model fits at least as well as the fallbacks (a start it foresees from rest "
            "is not cut to guard_floor)")
        .unit("m")
        .range(0, 10)
        .runtime();
    f.field(&GuardParams::tolerance, "guard_tolerance",
            "RMS error not held against the model (added to both sides of the comparison: at rest, at the camera's noise, the model stays)")
        .unit("m")
        .range(0, 1)
        .runtime();
  }
};

/// One guarded prediction.
struct GuardedPrediction {
  double value = 0.0;
  double variance = 0.0;
  bool fallback = false;             ///< given by a fallback, not the model
  std::optional<std::string> event;  ///< set once when the guard's choice changes
};

class PredictionGuard {
 public:
  explicit PredictionGuard(const GuardParams& p);

  /// New parameters (runtime changes); the scores so far are kept, except when the guard is
  /// turned back on (false -> true): it starts judging afresh (reset()).
  void set_params(const GuardParams& p);
  /// Forgets every truth, pending prediction and score, and predicts with the model: for a
  /// node whose truths change kind (its estimates, then camera frames) or whose model
  /// restarts. The counts (clamped, rejected, the fallback share) are kept.
  void reset();
  const GuardParams& params() const { return p_; }

  /// A delayed truth: the deflection w (m) captured at t_capture (s). Non-finite: refused.
  void observe(double t_capture, double w);
  /// Whether the truths may throw the model out (default true). A node whose truths are its
  /// own filter's estimates, not camera frames, turns it off: scored against the estimates
  /// the fallbacks look better than they are (compare_predictors, EKF type 3: skill 1.06
  /// guarded so against 0.75 unguarded; type 4 0.70 against 0.46). The bound and the
  /// variance stay; a non-finite model value is still replaced by zero.
  void allow_fallback(bool allowed) {
    fallback_allowed_ = allowed;
    if (!allowed) chosen_ = kModel;
  }

  /// Guards the model's prediction of w at t_target (s), made at t_now (s).
  GuardedPrediction guard(double t_now, double t_target, double value, double variance);

  /// Share of the guarded predictions given by a fallback (0 when disabled or none yet).
  double fallback_share() const;
  /// Predictions scored against a truth since the start (or the last reset()).
  std::size_t scored() const { return scored_; }
  /// Non-finite inputs refused (truths) or replaced (model values, variances).
  std::size_t rejected() const { return rejected_; }
  /// The model's value was clamped to the bound (count).
  std::size_t clamped() const { return clamped_; }
  bool using_fallback() const { return chosen_ != kModel; }
  /// Discounted mean squared error of a candidate (0 model, 1 zero, 2 oscillation), m^2.
  double mse(std::size_t candidate) const;

  static constexpr std::size_t kModel = 0, kZero = 1, kOscillation = 2, kCandidates = 3;

 private:
  struct Pending {
    double t_target;
    std::array<double, kCandidates> value;
    double oscillation = 0.0;  // the oscillation's own value, before the shrink
  };
  struct Oscillation {  // w_k = a1 w_(k-1) + a2 w_(k-2) + c on step dt from (t0, w0), (t0 - dt, w1)
    double a1 = 0, a2 = 0, c = 0, dt = 0, t0 = 0, w0 = 0, w1 = 0, amplitude = 0;
  };

  void fit_oscillation();
  double oscillation_at(double t_target) const;
  std::optional<double> truth_at(double t) const;
  void score_ready();
  void refresh_recent();
  std::size_t best_fallback() const;
  std::optional<std::string> decide(double t_now);

  GuardParams p_;
  std::deque<std::pair<double, double>> truths_;  // (t, w), by t
  std::deque<Pending> pending_;                   // by arrival
  std::optional<Oscillation> osc_;
  std::array<double, kCandidates> sum_sq_{};  // discounted
  double weight_ = 0.0;                       // discounted count
  double osc_truth_ = 0.0, osc_sq_ = 0.0;     // discounted sums of truth x oscillation and oscillation^2 (the shrink)
  std::optional<double> last_scored_t_;
  std::optional<double> last_switch_t_;
  std::optional<double> refreshed_t_;
  double max_abs_ = 0, mean_square_ = 0;  // of the truths over the last `window` s (refreshed)
  std::size_t chosen_ = kModel;
  bool fallback_allowed_ = true;
  std::size_t scored_ = 0, rejected_ = 0, clamped_ = 0, guarded_ = 0, fallen_back_ = 0;
};

}  // namespace tipcast::predict
