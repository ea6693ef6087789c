// model.vibration_fit: the free vibration of the tip fitted to the latest window of
// deflection, and the payload it implies (thesis section 5.2.1's reverse dynamics).
//
//   deflection (scalar, m) --> [model.vibration_fit] --> frequency (Hz), damping (zeta),
//                                                        payload (kg)
//
// Once `window` seconds of input have arrived, and then every `every` seconds, the samples
// of the last `window` seconds (inclusive) are fitted with eq. 3.75 (see
// tipcast/models/vibration_fit.hpp); the payload inverts eq. 3.102 with the beam
// constants (Table 5.1 by default, or a preset), clamped at 0. The three outputs carry the
// time of the window's last sample. A window that cannot be fitted (too short, no
// oscillation, R^2 below min_r2, ...) publishes nothing and counts a drop; so do samples
// that are not finite or older than the previous one (they are not kept). The first drop of
// each kind (each way a fit fails, and the bad samples) is also a warning (Context::warn)
// saying what to check; so is a payload estimate clamped at 0 (the fitted frequency above
// the bare beam's).
#include <set>
#include <string>
#include <cmath>
#include <deque>
#include <vector>

#include "model_params.hpp"
#include "tipcast/models/mflm_model.hpp"
#include "tipcast/models/vibration_fit.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::models {

namespace {

/// When the node fits (VibrationFitOptions holds how).
struct FitWindowParams {
  double window = 1.0;  ///< s
  double every = 0.1;   ///< s

  static void describe(FieldList<FitWindowParams>& f) {
    f.field(&FitWindowParams::window, "window", "length of the window fitted").unit("s").min(1e-6);
    f.field(&FitWindowParams::every, "every", "time between fits").unit("s").min(0.0);
  }
};

class VibrationFitNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("deflection", MessageType::scalar).describe("tip deflection, m");
    frequency_ = spec.output("frequency", MessageType::scalar, "fitted natural frequency w_n / (2 pi), Hz");
    damping_ = spec.output("damping", MessageType::scalar, "fitted damping ratio zeta");
    payload_ = spec.output("payload", MessageType::scalar, "tip payload from the frequency, eq. 3.102 inverted, kg (>= 0)");
    spec.params(window_, "fit window");
    spec.params(options_, "fit");
    spec.params(preset_, "preset");
    spec.params(beam_, "beam (Table 5.1)");  // its payload stays 0: the fit estimates it
  }

  void configure(ConfigureContext& ctx) override {
    if (const auto preset = load_preset(ctx, preset_)) fill_unset<BeamParams>(ctx, *preset);
    window_ns_ = seconds_to_time(window_.window);
    every_ns_ = seconds_to_time(window_.every);
  }

  static const char* status_name(FitStatus s) {
    switch (s) {
      case FitStatus::mismatched_sizes: return "mismatched sizes";
      case FitStatus::too_few_samples: return "too few samples";
      case FitStatus::non_finite: return "values not finite";
      case FitStatus::non_increasing_time: return "times not increasing";
      case FitStatus::constant: return "the deflection is constant";
      case FitStatus::too_short: return "the window holds too few cycles";
      case FitStatus::no_oscillation: return "no oscillation above the noise";
      case FitStatus::poor_fit: return "R^2 below min_r2";
      case FitStatus::out_of_band: return "frequency outside the allowed band";
      case FitStatus::not_converged: return "not converged";
      case FitStatus::ok: break;
    }
    return "ok";
  }
  void warn_once(Context& ctx, const std::string& text) {
    if (warned_.insert(text).second) ctx.warn(text);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const double w = m.as<Scalar>().value;
    if (!std::isfinite(w) || (!times_.empty() && m.t <= times_.back())) {
      ctx.count_drop();
      warn_once(ctx, "deflection samples that are not finite or not later than the previous one are dropped (counted in dropped); "
                     "check the node feeding `deflection`");
      return;
    }
    if (!started_) {
      started_ = true;
      next_fit_ = m.t + window_ns_;
    }
    times_.push_back(m.t);
    values_.push_back(w);
    while (times_.front() < m.t - window_ns_) {
      times_.pop_front();
      values_.pop_front();
    }
    if (m.t < next_fit_) return;
    next_fit_ = m.t + every_ns_;

    t_.assign(times_.size(), 0.0);
    for (std::size_t i = 0; i < times_.size(); ++i) t_[i] = time_to_seconds(times_[i] - times_.back());
    w_.assign(values_.begin(), values_.end());
    const VibrationFitResult r = fit_vibration(t_, w_, options_);
    if (!r.ok()) {
      ctx.count_drop();
      warn_once(ctx, std::string("a window could not be fitted (") + status_name(r.status) +
                         "): nothing published for it, counted in dropped; check that the deflection rings freely over `window` "
                         "s, or adjust window, min_r2 and the frequency band");
      return;
    }
    const PayloadEstimate payload = estimate_payload(beam_, r.fit);
    if (payload.clamped)
      warn_once(ctx, "the fitted frequency is above the bare beam's: the payload estimate is clamped at 0 kg; check the beam constants (or preset)");
    ctx.publish(frequency_, m.t, Scalar{r.fit.frequency_hz});
    ctx.publish(damping_, m.t, Scalar{r.fit.zeta});
    ctx.publish(payload_, m.t, Scalar{payload.payload});
  }

 private:
  InputPort in_;
  OutputPort frequency_, damping_, payload_;
  FitWindowParams window_;
  VibrationFitOptions options_;
  PresetParams preset_;
  BeamParams beam_;
  Time window_ns_ = 0, every_ns_ = 0, next_fit_ = 0;
  bool started_ = false;
  std::deque<Time> times_;
  std::deque<double> values_;
  std::vector<double> t_, w_;  // the window, seconds relative to its last sample
  std::set<std::string> warned_;
};

}  // namespace

KindDescriptor vibration_fit_kind() {
  return kind<VibrationFitNode>("model.vibration_fit",
                                "fits the free vibration (eq. 3.75) to a deflection window: frequency, damping, payload");
}

}  // namespace tipcast::models
