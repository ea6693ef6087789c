// predict.ekf_model_based: the EKF model-based predictors of Appendix D.14 (type 3) and
// D.15 (type 4): the fused estimate carried `horizon` seconds ahead by the beam model,
// with the thesis's modelled platform acceleration as input (eq. 5.23-5.29).
//
//   estimate (estimate)      --> [predict.ekf_model_based] --> prediction (prediction: w at t + horizon)
//   voltage  (scalar, V)     -->   optional: the measured input, held over the horizon
//   camera   (scalar, m)     -->   optional: camera deflection, t = capture time (the guard's truth)
//
// For an estimate x = [w, w'] at t (from fusion.ekf of the same type):
//   x(t + h) = Phi(h) x + S(t)                                                   (eq. 5.28)
// Phi the beam's transition over h (D.12's frequency and damping), S the forced response
// over [t, t + h] to the platform acceleration of the thesis's platform model (eq. 3.48,
// 5.29) run ahead with the known input (`drive`: the voltage step or the drive cycle) (or, with `voltage` connected, with the
// latest measured voltage held: a recording knows no schedule) (horizon.hpp: O(1) per sample, equal to the
// naive sum). `type` 4 adds S ("modelled input"); type 3 has no modelled input (section
// 5.2.1), so its horizon is the beam's free response alone. (D.14's listing adds the
// modelled increments in type 3 as well; the text's definition is followed.)
// The variance is Phi00^2 var(w): the estimate carries no covariance of w'.
// `preset: FILE` (an identified preset, `tipcast identify rig --out FILE`; empty: the thesis's
// constants): the platform model run ahead takes its motor, vehicle, beam and payload
// sections (read as model.mflm reads them), Phi and S the first mode of its `modal:` section
// (frequency, damping, forcing_gain; each absent or 0: D.12's frequency, 0.0135, eq. 3.128's
// m / M). The pipeline's own `payload` wins over the preset's. A bad preset is refused
// naming FILE:LINE:COL.
// The prediction guard (prediction_guard.hpp, `guard`, default true) scores the predictions
// against the delayed truth (the `camera` frames) and falls back to zero or the recent damped
// oscillation when the model explains it worse, bounds |w| (D.14's free response cannot run
// away) and widens the variance to the recent squared error. Without `camera` it scores
// against the estimates' values, which bound |w| and set the variance but never throw the
// model out (they are the model's own). `guard: false` is D.14 / D.15 exactly.
//
// An estimate older than the previous one is dropped, counted and warned about once;
// voltage arriving for `warn_after` s without an estimate, or a whole run without a
// prediction, gives a warning; so does a payload outside D.12's table (over 60 g).
#include <optional>

#include "predictor_support.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::predict {

namespace {

class EkfModelBased final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    estimate_in_ = spec.input("estimate", MessageType::estimate).describe("fused tip estimate (fusion.ekf)");
    voltage_in_ = spec.input("voltage", MessageType::scalar).optional().describe("measured motor voltage, V: held over the horizon instead of the schedule (voltage_lookahead: schedule follows the schedule after it)");
    camera_in_ = spec.input("camera", MessageType::scalar)
                     .optional()
                     .describe("camera deflection, m, t = capture time: the guard's delayed truth (without it, the estimates' values)");
    prediction_out_ = spec.output("prediction", MessageType::prediction, "tip deflection at t + horizon, m");
    spec.params(params_, "EKF model-based predictor");
    schedule_.declare(spec);
    guard_.declare(spec);
  }

  void configure(ConfigureContext& ctx) override {
    schedule_.load_preset(ctx, params_.preset);
    forcing_.configure(schedule_);
    phi_ = forcing_.horizon().transition(forcing_.horizon().horizon());
    guard_.configure();
    guard_.allow_fallback(false);  // until a camera frame comes: the estimates cannot judge the model (prediction_guard.hpp)
  }

  Metrics metrics() const override { return guard_.metrics(); }

  void on_parameter_changed(std::string_view name) override {
    if (name == "horizon") {
      forcing_.rebuild(schedule_);
      phi_ = forcing_.horizon().transition(forcing_.horizon().horizon());
    }
    guard_.parameter_changed(name);
  }

  void process(Context& ctx) override {
    if (schedule_.first_mode.frequency <= 0)  // D.12 gives the frequency
      check_d12_mass(ctx, mass_checked_, schedule_.run.beam_and_payload(), "check `payload`");
    handle(ctx);
    silence_.input(ctx, schedule_.run.warn_after, kWaitingFor);
  }

  void finish(Context& ctx) override { silence_.finish(ctx, kWaitingFor); }

 private:
  static constexpr const char* kWaitingFor = "no estimate has arrived; check the fusion node feeding `estimate`";

  void handle(Context& ctx) {
    const Message& m = ctx.input();
    if (ctx.is(voltage_in_)) {
      forcing_.hold_voltage(m.t, m.as<Scalar>().value);
      return;
    }
    if (ctx.is(camera_in_)) {
      if (!has_camera_) {
        // From now on the camera judges: the scores made against the estimates are dropped.
        guard_.reset();
        guard_.allow_fallback(true);
      }
      has_camera_ = true;
      guard_.observe(m.t, m.as<Scalar>().value);
      return;
    }
    const Estimate& e = m.as<Estimate>();
    if (last_t_ && m.t < *last_t_) {  // the horizon slides forward only
      ctx.count_drop();
      if (!disorder_warned_) {
        disorder_warned_ = true;
        ctx.warn("estimates older than the previous one are dropped (counted in dropped): the horizon only slides forward; check the node feeding `estimate`");
      }
      return;
    }
    last_t_ = m.t;
    if (!has_camera_) guard_.observe(m.t, e.value);
    Vec2 x = phi_ * Vec2(e.value, e.rate);
    if (params_.type == 4) x += forcing_.forcing_at(m.t);
    else forcing_.forget_before(m.t);
    const double h = forcing_.horizon().horizon();
    const Time target = m.t + seconds_to_time(h);
    ctx.publish(prediction_out_, m.t, guard_.guard(ctx, m.t, target, x(0), phi_(0, 0) * phi_(0, 0) * e.variance), m.t_avail);
    silence_.published();
  }

  InputPort estimate_in_, voltage_in_, camera_in_;
  OutputPort prediction_out_;
  EkfModelBasedParams params_;
  ModelAheadParams schedule_;
  ForcingTracker forcing_;
  Mat2 phi_ = Mat2::Identity();
  std::optional<Time> last_t_;
  SilenceWatch silence_;
  NodeGuard guard_;
  bool mass_checked_ = false, disorder_warned_ = false, has_camera_ = false;
};

}  // namespace

KindDescriptor ekf_model_based_kind() {
  return kind<EkfModelBased>("predict.ekf_model_based",
                             "EKF model-based prediction (D.14 type 3, D.15 type 4): estimate carried ahead by the beam model");
}

}  // namespace tipcast::predict
