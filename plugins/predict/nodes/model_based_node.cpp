// predict.model_based: the model-based predictor of Appendix D.13: the latest measured
// deflection plus the change the thesis's MFLM model expects over the horizon, no filter.
//
//   camera       (scalar, m) --+
//                              +--> [predict.model_based] --> prediction (prediction: w at t + horizon)
//   displacement (scalar, m) --+   optional (its drift over the camera lag hurts: compare_predictors leaves it out)
//   voltage      (scalar, V) --+   optional: the measured input, held over the horizon
//
// The latest deflection (D.13's dlate): the newest camera frame (by capture time) carried
// to now by the accelerometer-derived displacement's change since that capture
// ("A dlate + pos_diff"); without `displacement`, the last three frames' parabola
// extrapolated to now (D.13's interp1 'spline'). Then
//   w(t + h) = dlate + [w_model(t + h) - w_model(t)]
// with w_model the thesis's model (eq. 3.48 and 3.128) run ahead with the known input
// (`drive`: the voltage step or the drive cycle). Predictions are made at each displacement sample (or each camera frame without it).
//
// `preset: FILE` (an identified preset, `tipcast identify rig --out FILE`; empty: the thesis's
// constants): the model run ahead takes its motor, vehicle, beam and payload sections (read
// as model.mflm reads them); where its `modal:` section gives the beam's first mode
// (frequency, damping, forcing_gain), w_model is that mode driven by the model's platform
// acceleration instead of the thesis's beam (ForcingTracker::model_change). The pipeline's
// own `payload` wins over the preset's. A bad preset is refused naming FILE:LINE:COL.
//
// The prediction guard (prediction_guard.hpp, `guard`, default true) scores these
// predictions against the camera frames that arrive later and falls back to zero or the
// recent damped oscillation when the model explains them worse, bounds |w| and makes the
// variance its recent squared error; `guard: false` is D.13 exactly (variance 0).
//
// Nothing is predicted before the first camera deflection: inputs arriving for `warn_after`
// s without one give a warning (Context::warn) saying so, as does a whole run without a
// prediction. A displacement sample not later than the previous one is dropped, counted and
// warned about once; a payload outside D.12's table (over 60 g) is warned about once.
#include <deque>
#include <optional>
#include <utility>

#include "predictor_support.hpp"
#include "tipcast/fusion/fill_sources.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::predict {

namespace {

class ModelBased final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    camera_in_ = spec.input("camera", MessageType::scalar).describe("camera deflection, m, t = capture time");
    displacement_in_ =
        spec.input("displacement", MessageType::scalar).optional().describe("accelerometer-derived displacement, m");
    voltage_in_ = spec.input("voltage", MessageType::scalar).optional().describe("measured motor voltage, V: held over the horizon instead of the schedule (voltage_lookahead: schedule follows the schedule after it)");
    prediction_out_ = spec.output("prediction", MessageType::prediction, "tip deflection at t + horizon, m");
    schedule_.declare(spec);
    spec.params(params_, "model-based predictor");
    guard_.declare(spec);
  }

  void configure(ConfigureContext& ctx) override {
    schedule_.load_preset(ctx, params_.preset);
    forcing_.configure(schedule_);
    guard_.configure();
  }
  void on_parameter_changed(std::string_view name) override {
    if (name == "horizon") forcing_.rebuild(schedule_);
    guard_.parameter_changed(name);
  }
  Metrics metrics() const override { return guard_.metrics(); }

  void process(Context& ctx) override {
    if (schedule_.first_mode.frequency <= 0)  // D.12 gives the frequency
      check_d12_mass(ctx, mass_checked_, schedule_.run.beam_and_payload(), "check `payload`");
    handle(ctx);
    silence_.input(ctx, schedule_.run.warn_after, kWaitingFor);
  }

  void finish(Context& ctx) override { silence_.finish(ctx, kWaitingFor); }

 private:
  static constexpr const char* kWaitingFor =
      "no camera deflection has arrived (each prediction starts from the latest one); check the node feeding `camera` "
      "(a vision.led_tracker with learn_rest publishes no deflection until the LED stands still: set its x_rest)";

  void handle(Context& ctx) {
    const Message& m = ctx.input();
    if (ctx.is(voltage_in_)) {
      forcing_.hold_voltage(m.t, m.as<Scalar>().value);
      return;
    }
    const double v = m.as<Scalar>().value;
    if (ctx.is(camera_in_)) {
      frames_.add(m.t, v);
      guard_.observe(m.t, v);
      if (!latest_ || m.t > latest_->first) latest_ = {m.t, v};
      if (displacement_.empty()) predict(ctx, ctx.now(), frames_.at(ctx.now()).value_or(v));
      return;
    }
    if (!displacement_.empty() && m.t <= displacement_.back().first) {
      ctx.count_drop();
      if (!disorder_warned_) {
        disorder_warned_ = true;
        ctx.warn("displacement samples not later than the previous one are dropped (counted in dropped); check the time stamps of the node feeding `displacement`");
      }
      return;
    }
    displacement_.emplace_back(m.t, v);
    while (displacement_.size() > 2 && m.t - displacement_.front().first > seconds_to_time(params_.history)) displacement_.pop_front();
    if (!latest_) return;
    predict(ctx, m.t, latest_->second + v - displacement_at(latest_->first));
  }

  double displacement_at(Time t) const {
    auto it = std::lower_bound(displacement_.begin(), displacement_.end(), t, [](const auto& s, Time v) { return s.first < v; });
    if (it == displacement_.end()) return displacement_.back().second;
    if (it == displacement_.begin()) return it->second;
    const auto& [t1, d1] = *it;
    const auto& [t0, d0] = *std::prev(it);
    return d0 + (d1 - d0) * static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
  }

  void predict(Context& ctx, Time t, double dlate) {
    const Time target = t + seconds_to_time(forcing_.horizon().horizon());
    const double change = forcing_.model_change(t, target);
    ctx.publish(prediction_out_, t, guard_.guard(ctx, t, target, dlate + change, 0.0));
    silence_.published();
  }

  InputPort camera_in_, displacement_in_, voltage_in_;
  OutputPort prediction_out_;
  ModelAheadParams schedule_;
  ModelBasedParams params_;
  ForcingTracker forcing_;
  fusion::CameraExtrapolator frames_;
  std::optional<std::pair<Time, double>> latest_;
  std::deque<std::pair<Time, double>> displacement_;
  SilenceWatch silence_;
  NodeGuard guard_;
  bool mass_checked_ = false, disorder_warned_ = false;
};

}  // namespace

KindDescriptor model_based_kind() {
  return kind<ModelBased>("predict.model_based",
                          "model-based prediction (D.13): latest measured deflection plus the modelled change over the horizon");
}

}  // namespace tipcast::predict
