// predict.modal: tipcast's own estimator-predictor, beyond the thesis (its section 6.5.2 and
// future work): one EKF over the beam's first mode and the platform, with frequency,
// damping, forcing gain, accelerometer bias, extra friction and the camera's time offset
// as states, run ahead `horizon` seconds with the motor voltage (modal_filter.hpp has the
// equations and why each part is there).
//
//   accel    (vector3, m/s^2) --+   calibrated accelerometer (x along the vibration), any rate
//   position (scalar, m)      --+   platform position from the encoder (odometry.encoder)
//   camera   (scalar, m)      --+-> [predict.modal] --> prediction (w at t + horizon)
//   voltage  (scalar, V)      --+                   --> estimate   (w, w', var w now)
//                                                   --> platform   (v, a, var v now)
//                                                   --> frequency  (omega estimate, rad/s, 10 Hz)
//   voltage is optional: without it the schedule (`drive`, `voltage`, `step_start`, `step_duration`,
//   or `voltage_profile`) gives the input now and over the horizon, as the thesis's predictors
//   know it; with it the latest measured voltage is used and held over the horizon (a recording
//   knows no schedule), or with `voltage_lookahead: schedule` the schedule over the horizon (a
//   planned drive followed, the measured voltage still giving the input up to now).
//   Every input is optional (`tipcast plugins predict.modal` says so); what is lost without one:
//   - no `accel` (none connected, or no sample for `accel_timeout` s): the filter steps on the
//     delivery times of the other inputs, without an accelerometer mean; the beam's phase then
//     comes from the camera alone, a camera lag late, and the platform from the encoder and
//     the motor model. Said once as a warning. On pipelines/thesis/compare_predictors.yaml
//     (skill = RMSE / RMS of the truth over 25 s; every input: 0.049 at 2.68 V no payload,
//     0.040 at 3.35 V 70 g) nothing is lost there: 0.046 and 0.036 (the rig's camera, 5 um
//     at 60 fps, carries the beam; the accelerometer's walking bias costs what it gives).
//   - no `position`: the platform's position is unmeasured, its speed comes from the motor
//     model and the accelerometer: 0.093 and 0.078 (twice the error).
//   - the camera alone: 0.095 and 0.075. Without the camera nothing corrects the beam's phase
//     or the frequency but the accelerometer.
//
// The accelerometer is averaged over each `step`; one filter step per `step`, closed when the
// first sample of the next one arrives. Priors: omega from D.12 for beam + payload, zeta 0.0135,
// the forcing gain from the first mode of a cantilever with the tip mass (mode shape with the
// frequency equation's root, models::cantilever_roots); `frequency`, `damping`, `forcing_gain`
// (identified, say by `tipcast identify rig`) replace them when not 0, and `preset: FILE` fills
// any parameter the pipeline does not give from the file's `modal:` section (by parameter
// name, checked as the pipeline's are; errors FILE:LINE:COL; the sections identified, motor,
// vehicle, beam, payload, fusion and rig are other kinds' and skipped, any other is refused).
//
// Starts and stops widen the platform's process noise for `transient` seconds and are
// announced as events ("start", "stop", "reversal: voltage A -> B V"; "platform started
// moving", "platform came to rest" by the estimate's speed, with hysteresis). The schedule's
// steps are clean: each change is one, at the step it begins in. A measured voltage is noisy:
// a start or stop is a change of at least `start_step` V from the level held since the last
// one, lasting `start_hold` s (a return within half the step ends it: hysteresis); the noise
// widens from its first step, the event comes when it has lasted, with the mean level.
// Signed voltages (driving backwards, reversals) run through the same motor model. Backwards
// from rest the rig first crosses its gear play (it starts at one end of it), which the motor
// model does not hold: compare_predictors at -2.68 V gives 0.134 (0.063 with rig.backlash: 0).
// A halt (the encoder still, the drive on) is followed by the filter (modal_filter.hpp): the
// platform is run held, not restarted, until the encoder moves or the drive steps (each step
// of the drive gives a held platform the motor's time constant to move again).
//
// The prediction guard (prediction_guard.hpp, `guard`, on by default as on every predictor;
// a trusted model's bound has the 5 cm guard_trusted_floor, so a foreseen start is not cut) scores every prediction
// against the camera frames the filter applies, falls back to zero or the recent damped
// oscillation when the model explains them worse (one event per change), bounds |w| and
// makes the variance its recent squared error; metrics guard_fallback_share, guard_scored,
// guard_clamped, guard_rejected. It judges from the first camera frame applied: before it the
// filter predicts from its priors (w = 0 +- 1 mm, the accelerometer's bias unknown), errors
// of up to 0.5 mm at rest that are the start's, not the model's (judged, they made the guard
// hold zero across compare_predictors' 1 s start: skill 0.049 -> 0.25). On compare_predictors
// the guarded predictor never falls back. `guard: false`: the filter's prediction untouched.
//
// Robustness: accelerometer samples out of order are dropped and counted; a saturated one
// (beyond `accel_limit`) is left out of its step's mean, counted, with an event; camera
// frames older than `history` or repeated are dropped and counted; frames captured after
// the filter's time wait until it gets there.
// Each of these is also a warning (Context::warn) the first time, saying what to check; so
// are inputs arriving for `warn_after` s with no filter step (no accelerometer sample, and no
// other input for accel_timeout), a whole run without a prediction, and beam + payload outside
// D.12's table (the frequency prior is then extrapolated, unless `frequency` is given).
#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "predictor_support.hpp"
#include "tipcast/sdk/plugin.hpp"
#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/param_preset.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/predict/modal_filter.hpp"
#include "tipcast/predict/prediction_guard.hpp"

namespace tipcast::predict {

namespace {

class Modal final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    accel_in_ = spec.input("accel", MessageType::vector3).optional().describe("calibrated accelerometer, m/s^2; x along the vibration (without: less accurate, see the top of modal_node.cpp)");
    position_in_ = spec.input("position", MessageType::scalar).optional().describe("platform position from the encoder, m (without: the platform from the motor model and the accelerometer)");
    camera_in_ = spec.input("camera", MessageType::scalar).optional().describe("camera deflection, m, t = capture time");
    voltage_in_ = spec.input("voltage", MessageType::scalar).optional().describe("measured motor voltage, V: used now and held over the horizon instead of the schedule (voltage_lookahead: schedule follows the schedule over the horizon)");
    prediction_out_ = spec.output("prediction", MessageType::prediction, "tip deflection at t + horizon, m");
    estimate_out_ = spec.output("estimate", MessageType::estimate, "tip deflection now (m), its rate (m/s), variance of w (m^2)");
    platform_out_ = spec.output("platform", MessageType::estimate, "platform velocity (m/s), acceleration (m/s^2), variance of the velocity");
    frequency_out_ = spec.output("frequency", MessageType::scalar, "estimated first-mode frequency, rad/s (10 Hz)");
    // Parameters: the horizon and the masses (ModalNodeParams, predictor_params.hpp), the
    // voltage schedule (models/voltage_schedule.hpp), payload and warn_after, the filter's
    // own (ModalFilterParams, modal_filter.hpp: step, motor, noises, history, accel_limit).
    spec.params(params_, "modal predictor");
    spec.params(schedule_, "voltage schedule");
    spec.params(run_, "predictor");
    spec.params(filter_params_, "modal filter");
    spec.params(guard_params_, "prediction guard");
  }

  void configure(ConfigureContext& ctx) override {
    if (!params_.preset.empty()) fill_from_preset(ctx);
    configure_filter();
    schedule_fn_ = schedule_.voltage_function();
    follow_schedule_ = run_.follows_schedule();
    ramped_schedule_ = schedule_.profiled() && schedule_.profile_interpolation == "linear";
    guard_.set_params(guard_params_.guard);
  }
  void on_parameter_changed(std::string_view name) override {
    if (name.starts_with("guard")) guard_.set_params(guard_params_.guard);
  }
  /// The guard's figures (none with `guard: false`).
  Metrics metrics() const override {
    if (!guard_params_.guard.enabled) return {};
    return {{"guard_fallback_share", guard_.fallback_share()},
            {"guard_scored", static_cast<std::int64_t>(guard_.scored())},
            {"guard_clamped", static_cast<std::int64_t>(guard_.clamped())},
            {"guard_rejected", static_cast<std::int64_t>(guard_.rejected())}};
  }

  /// The filter from its parameters, with the priors the masses give: D.12's frequency for
  /// beam + payload, the cantilever's tip participation for the forcing gain.
  /// `frequency`, `damping`, `forcing_gain` (identified, from a preset say) replace those
  /// priors when not 0.
  void configure_filter() {
    ModalFilterParams p = filter_params_;
    p.omega = params_.frequency > 0 ? params_.frequency : models::d12_natural_frequency(params_.beam_mass + run_.payload);
    // Beyond D.12's table the frequency prior is an extrapolation: let the filter learn it
    // (tuning set: a 98 g payload's prior is 8.1 rad/s against 15.8 true).
    const double mass = params_.beam_mass + run_.payload;
    if (params_.frequency <= 0 && (mass < models::kD12LightestMass - 1e-12 || mass > models::kD12HeaviestMass + 1e-12))
      p.omega_sd = std::max(p.omega_sd, 0.3);
    if (params_.damping > 0) p.zeta = params_.damping;
    p.gain = params_.forcing_gain > 0 ? params_.forcing_gain
                                      : cantilever_tip_participation(params_.beam_mass, params_.tip_mass + run_.payload);
    filter_.emplace(p);
  }

  /// The preset file's `modal:` section, read through the node's and the filter's
  /// descriptions (names, types, ranges: a pipeline's), sets the parameters the pipeline
  /// did not give. The other known sections are other kinds'; an unknown one is refused.
  void fill_from_preset(ConfigureContext& ctx) {
    try {
      const std::string path = models::resolve_preset(params_.preset, ctx.pipeline_dir());
      ModalSectionFields values;
      for (const auto& name : models::read_preset_section(path, "modal", values, "predict.modal")) {
        if (!ctx.is_given(name)) ctx.set_param(name, fields_of<ModalSectionFields>().find(name)->get(values));
      }
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw ConfigError(e.what(), "preset");
    }
  }

  void process(Context& ctx) override {
    if (params_.frequency <= 0)
      check_d12_mass(ctx, mass_checked_, params_.beam_mass + run_.payload,
                     "the filter starts from the extrapolated frequency and estimates it (omega_sd); check `payload` and `beam_mass`");
    handle(ctx);
    silence_.input(ctx, run_.warn_after, kWaitingFor);
  }

  void finish(Context& ctx) override { silence_.finish(ctx, kWaitingFor); }

 private:
  static constexpr const char* kWaitingFor =
      "no accelerometer sample has arrived (one filter step per `step` of accelerometer data); check the node feeding `accel`";

  void handle(Context& ctx) {
    const Message& m = ctx.input();
    if (ctx.is(accel_in_)) {
      accel(ctx, m);
      return;
    }
    step_without_accel(ctx);  // first: the message belongs to the step after the ones this closes
    if (ctx.is(position_in_)) {
      position_ = m.as<Scalar>().value;
      position_fresh_ = true;
    } else if (ctx.is(camera_in_)) {
      camera(ctx, time_to_seconds(m.t), m.as<Scalar>().value);
    } else if (ctx.is(voltage_in_)) {
      measured_voltage_ = m.as<Scalar>().value;
    }
  }

  double voltage_at(double t) const { return measured_voltage_ ? *measured_voltage_ : schedule_fn_(t); }
  /// Over the horizon: the measured voltage held, or with `voltage_lookahead: schedule` the
  /// schedule (a planned drive) while the measured one keeps the filter's steps up to now.
  double lookahead_voltage(double t) const {
    return measured_voltage_ && follow_schedule_ ? schedule_fn_(t) : voltage_at(t);
  }

  /// With no accelerometer sample delivered for `accel_timeout` (none connected, or it
  /// stalled), the other inputs' delivery times close the filter's steps, each without an
  /// accelerometer mean: the steps ending before now.
  void step_without_accel(Context& ctx) {
    const double now = time_to_seconds(ctx.now());
    if (!first_input_) first_input_ = now;
    if (now - (last_accel_delivery_ ? *last_accel_delivery_ : *first_input_) < params_.accel_timeout) return;
    if (!without_accel_) {
      without_accel_ = true;
      ctx.warn("no accelerometer sample for accel_timeout (" + num(params_.accel_timeout) +
               " s): the filter steps on the other inputs' clock without one, less accurately (the beam's phase from the "
               "camera alone); check the node feeding `accel` if one is connected");
    }
    const auto bin = static_cast<std::int64_t>(std::ceil(now / filter_params_.step - 1e-9));
    if (!bin_) bin_ = bin;
    if (bin > *bin_) {
      close_steps(ctx, bin);
      bin_ = bin;
    }
  }

  void accel(Context& ctx, const Message& m) {
    const double t = time_to_seconds(m.t);
    if (last_accel_t_ && t <= *last_accel_t_) {
      ctx.count_drop();
      warn_once(ctx, "accelerometer samples not later than the previous one are dropped (counted in dropped); check the time stamps of the node feeding `accel`");
      return;
    }
    last_accel_t_ = t;
    last_accel_delivery_ = time_to_seconds(ctx.now());
    if (without_accel_) {
      without_accel_ = false;
      ctx.event("accelerometer samples again: the filter steps on them");
    }
    const double h = filter_params_.step;
    const auto bin = static_cast<std::int64_t>(std::ceil(t / h - 1e-9));  // step (bin-1) h .. bin h
    if (!bin_) bin_ = bin;
    if (bin > *bin_) {
      close_steps(ctx, bin);
      bin_ = bin;
    }
    const double x = m.as<Vector3>().x;
    if (std::abs(x) > filter_params_.saturation.accel_limit) {
      if (++saturated_ == 1)
        ctx.warn("accelerometer saturated (beyond accel_limit " + num(filter_params_.saturation.accel_limit) +
                 " m/s^2): such samples are left out of their step's mean; check the sensor's range or accel_limit");
      else if (saturated_ % 1000 == 0)
        ctx.event(std::string("accelerometer saturated (").append(std::to_string(saturated_)).append(" samples so far)"));
      return;
    }
    sum_ += x;
    ++n_;
  }

  /// Closes the step ending at bin_ h (and empty steps up to the one before `next`).
  void close_steps(Context& ctx, std::int64_t next) {
    const double h = filter_params_.step;
    if (next - *bin_ > 10000) {  // 10^4 empty steps: nothing to carry over such a gap
      ctx.event(std::string("accelerometer gap of ").append(std::to_string((next - *bin_) * h)).append(" s: filter restarted"));
      configure_filter();
      bin_ = next - 1;
      sum_ = 0.0;
      n_ = 0;
      // The new filter predicts from its priors again: the guard judges afresh from its
      // first frame, and no start, stop or motion carries over the gap.
      framed_ = false;
      frames_applied_ = 0;
      guard_.reset();
      moving_ = false;
      candidate_since_.reset();
      pending_.clear();
    }
    for (std::int64_t k = *bin_; k < next; ++k) {
      const double t_end = static_cast<double>(k) * h;
      const double u = voltage_at(t_end);
      note_transients(ctx, t_end, u);
      const double mean = n_ > 0 ? sum_ / n_ : 0.0;
      filter_->step(t_end, u, n_ > 0 ? &mean : nullptr, position_fresh_ ? &position_ : nullptr);
      sum_ = 0.0;
      n_ = 0;
      position_fresh_ = false;
      apply_pending(ctx);
      publish(ctx, t_end);
    }
  }

  void note_transients(Context& ctx, double t, double u) {
    // A linear profile's ramps change the voltage every step: no clean steps, so its changes
    // are found as a measured voltage's are (a minimum step, held).
    const bool stepwise = !measured_voltage_ && !ramped_schedule_;
    if (!stepwise) {
      note_measured_step(ctx, t, u);
    } else if (last_u_ && u != *last_u_) {  // the schedule's steps are clean: every change is one
      filter_->transient_until(t + params_.transient);
      filter_->drive_changed(t);
      announce(ctx, *last_u_, u);
    }
    if (stepwise || !last_u_) last_u_ = u;
    if (!filter_->started()) return;
    // Hysteresis: the estimate's own jitter at rest must not read as starts and stops.
    const double speed = std::abs(filter_->state()(ModalFilter::V));
    const bool moving = moving_ ? speed > 1e-3 : speed > 5e-3;
    if (moving != moving_) {
      filter_->transient_until(t + params_.transient);
      ctx.event(moving ? "platform started moving" : "platform came to rest");
      moving_ = moving;
    }
  }

  /// A measured voltage is noisy: a start or stop is a change of at least `start_step` from
  /// the level held since the last one (last_u_) that lasts `start_hold`; going back within
  /// half the step ends a candidate (hysteresis). The platform's uncertainty widens from
  /// the candidate's first step; the event comes once it has lasted, with the new level the
  /// mean of the voltage over the candidate's steps.
  void note_measured_step(Context& ctx, double t, double u) {
    if (!last_u_) return;
    const double change = std::abs(u - *last_u_);
    if (!candidate_since_) {
      if (change == 0.0 || change < params_.start_step) return;
      candidate_since_ = t;
      candidate_sum_ = 0.0;
      candidate_n_ = 0;
      filter_->transient_until(t + params_.transient);
      filter_->drive_changed(t);
    } else if (change < 0.5 * params_.start_step) {
      candidate_since_.reset();
      return;
    }
    candidate_sum_ += u;
    ++candidate_n_;
    if (t - *candidate_since_ < params_.start_hold - 1e-9) return;
    const double level = candidate_sum_ / static_cast<double>(candidate_n_);
    announce(ctx, *last_u_, level, 0.5 * params_.start_step);
    last_u_ = level;
    candidate_since_.reset();
  }

  /// "start", "stop" or "reversal: voltage FROM -> TO V"; a level within `zero` of 0 V
  /// (a measured one's noise) has no direction.
  static void announce(Context& ctx, double from, double to, double zero = 0.0) {
    const bool reversal = from * to < 0 && std::abs(from) > zero && std::abs(to) > zero;
    const char* what = reversal ? "reversal" : std::abs(to) > std::abs(from) ? "start" : "stop";
    ctx.event(std::string(what).append(": voltage ").append(std::to_string(from)).append(" -> ").append(std::to_string(to)).append(" V"));
  }

  void camera(Context& ctx, double t_capture, double z) {
    if (!filter_->started() || t_capture > filter_->time()) {
      if (pending_.size() >= 64) {  // the accelerometer stalled: keep the newest frames only
        pending_.erase(pending_.begin());
        drop_frame(ctx, "no accelerometer to place it");
      }
      pending_.push_back({t_capture, z});
      return;
    }
    const FrameResult r = filter_->camera(t_capture, z);
    if (r == FrameResult::applied) {
      guard_.observe(t_capture, z);  // the delayed truth the guard scores the predictions with
      framed_ = ++frames_applied_ >= settle_frames();
    } else {
      drop_frame(ctx, r == FrameResult::duplicate ? "duplicate capture time" : "older than the history");
    }
  }

  void apply_pending(Context& ctx) {
    for (std::size_t i = 0; i < pending_.size();) {
      if (pending_[i].first <= filter_->time()) {
        const auto f = pending_[i];
        pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(i));
        camera(ctx, f.first, f.second);
      } else {
        ++i;
      }
    }
  }

  void drop_frame(Context& ctx, const char* why) {
    ctx.count_drop();
    const std::string reason(why);
    if (warned_.insert(reason).second)
      ctx.warn("camera frame dropped (" + reason + "): counted in dropped; " +
               (reason == "no accelerometer to place it" ? std::string("check the node feeding `accel`")
                : reason == "duplicate capture time"     ? std::string("check the camera source's time stamps")
                                                         : "frames later than history (" + num(filter_params_.frames.history) + " s) cannot be applied; raise history or check the camera's lag"));
    if (++dropped_frames_ % 100 == 0)
      ctx.event(std::string("camera frame dropped (").append(why).append("; ").append(std::to_string(dropped_frames_)).append(" so far)"));
  }

  void publish(Context& ctx, double t) {
    const Time tt = seconds_to_time(t);
    const auto& x = filter_->state();
    ctx.publish(estimate_out_, tt, Estimate{x(ModalFilter::W), x(ModalFilter::WD), filter_->covariance()(0, 0)});
    ctx.publish(platform_out_, tt, Estimate{x(ModalFilter::V), x(ModalFilter::A), filter_->covariance()(ModalFilter::V, ModalFilter::V)});
    const double horizon = params_.horizon;
    double variance = 0.0;
    const double w = filter_->predict(horizon, [this](double s) { return lookahead_voltage(s); }, &variance);
    const Time target = tt + seconds_to_time(horizon);
    if (framed_) {
      const GuardedPrediction g = guard_.guard(t, time_to_seconds(target), w, variance);
      if (g.event) ctx.event(*g.event);
      ctx.publish(prediction_out_, tt, Prediction{target, g.value, g.variance});
    } else {  // the priors' prediction (w = 0 +- 1 mm, the bias unknown): nothing to judge yet
      ctx.publish(prediction_out_, tt, Prediction{target, w, variance});
    }
    silence_.published();
    if (t >= next_frequency_) {
      ctx.publish(frequency_out_, tt, Scalar{std::sqrt(x(ModalFilter::S))});
      next_frequency_ = t + 0.1;
    }
  }

  InputPort accel_in_, position_in_, camera_in_, voltage_in_;
  OutputPort prediction_out_, estimate_out_, platform_out_, frequency_out_;
  ModalNodeParams params_;             // horizon (runtime), beam_mass, tip_mass, transient
  models::VoltageSchedule schedule_;   // the input without the `voltage` input connected
  PredictorParams run_;                // payload, warn_after
  ModalFilterParams filter_params_;    // the filter's own (the priors omega and gain computed)
  ModalGuardParams guard_params_;      // guard (off here by default), guard_window, ...
  PredictionGuard guard_{GuardParams{}};
  // The filter settles on its first frames (its priors' w and bias give way to the camera's).
  // With the beam identified (`frequency` given: a preset, say) the guard judges from the
  // kSettleFrames-th applied frame on, not that settling, so the model predicts the first
  // start it foresees. With D.12's priors only, it judges from the first frame, settling
  // included: a model that has not settled within the camera's noise at rest is not trusted
  // with the first start, which on a rig off D.12's table it foresees worse than zero (tuning
  // set, planned drive: excusing the settling there takes modal's median skill from 0.276 to
  // 0.314, its p90 from 0.469 to 0.664; with identified presets it takes 0.188 to 0.077).
  static constexpr int kSettleFrames = 4;
  int settle_frames() const { return params_.frequency > 0 ? kSettleFrames : 1; }
  int frames_applied_ = 0;
  bool framed_ = false;                // settled on the camera: the guard judges from then on

  std::optional<ModalFilter> filter_;
  ModelLookahead::Schedule schedule_fn_;
  bool follow_schedule_ = false;  // voltage_lookahead: schedule (configure)
  bool ramped_schedule_ = false;  // a linear voltage_profile: no clean steps (configure)
  std::optional<double> measured_voltage_, last_accel_t_, last_u_;  // last_u_: the voltage level now
  std::optional<double> last_accel_delivery_, first_input_;            // s, for accel_timeout
  bool without_accel_ = false;                                         // the other inputs' clock steps
  std::optional<double> candidate_since_;                              // a measured change not yet held
  double candidate_sum_ = 0.0;
  std::int64_t candidate_n_ = 0;
  std::optional<std::int64_t> bin_;
  double sum_ = 0.0, position_ = 0.0, next_frequency_ = 0.0;
  std::int64_t n_ = 0;
  bool position_fresh_ = false, moving_ = false;
  std::vector<std::pair<double, double>> pending_;
  std::uint64_t saturated_ = 0, dropped_frames_ = 0;
  SilenceWatch silence_;
  bool mass_checked_ = false;
  std::set<std::string> warned_;

  void warn_once(Context& ctx, const std::string& text) {
    if (warned_.insert(text).second) ctx.warn(text);
  }
};

}  // namespace

KindDescriptor modal_kind() {
  return kind<Modal>("predict.modal",
                     "modal EKF over beam and platform (frequency, damping, gain, bias, camera offset online), run ahead with the motor model");
}

}  // namespace tipcast::predict
