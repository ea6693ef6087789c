// fusion.ekf: the thesis's sensor fusion (sections 5.1.2, 5.2; Appendix D.14, D.15): the
// fast, drifting accelerometer fused with the slow, late camera and the MFLM model into
// the tip deflection now.
//
//   accel              (vector3, m/s^2) --+   calibrated accelerometer (x along the vibration), optional
//   camera             (scalar, m)      --+   LED deflection, t = capture time, arrives late
//   velocity           (scalar, m/s)    --+   platform velocity (encoder), optional
//   model              (scalar, m)      --+-> [fusion.ekf] --> estimate (estimate: w, w', var of w)
//   model_acceleration (scalar, m/s^2)  --+   the MFLM model's deflection and platform acceleration, optional
//   delay              (scalar, s)      --+   camera delay from signal.xcorr_delay, optional
//
// The filter (tip_ekf.hpp): state [w, w'], one time update per accelerometer sample with
// the relative acceleration u = a_base - a_x as input, camera frames applied at their
// capture time (t, or t_avail - delay when `delay` is connected: the thesis's
// realignment, section 6.4.2). `type` (1-5, section 5.2.1) decides two things:
//
//   type  while no fresh camera frame has arrived, the fill is    a_base (the input) from
//   1     the previous camera frame                                the model ("modelled input")
//   2     mean of the extrapolated camera data and the model       the model
//   3     camera data extrapolated (parabola through the last 3)   the encoder velocity's slope
//   4     the model's deflection                                   the model
//   5     nothing (accelerometer only)                             the encoder velocity's slope
//
// A fill is one camera-like measurement (sd `fill_noise`) per 1/`fill_rate` s, spread
// over the accelerometer samples of that period. Where the source a type needs is not
// connected (or has sent nothing yet) the step goes without it, counted in the events.
// `type` is runtime-settable: the state and covariance carry over, the new rule applies
// from the next sample, and an event records the switch.
//
// Missing inputs (issue 19; docs/fusion.md measures the loss): with no accelerometer sample
// for `outage` s (none connected, or it fell silent) the beam's own dynamics step the filter
// at each velocity or model_acceleration sample: w'' = kappa a_base - omega^2 w - 2 zeta
// omega w' (eq. 3.128; D.12's omega for `payload` and zeta 0.0135 unless beam_frequency and
// beam_damping), a_base as the type takes it, process noise `model_noise`; the first
// sample back hands over again. Types 3 and 5 with no velocity take model_acceleration
// in its place once velocity has been missing `outage` s (else a_base 0, as before).
//
// Identified values (issue 19): `accel_bias` is taken off each reading; `preset: FILE` fills
// the parameters the pipeline did not give from the file's `fusion:` section (fusion_preset.hpp).
//
// Noise defaults: D.14 sets both sensors' noise to 1.2 without a unit. Read as metres it
// would make the camera worthless; its camera data are LED columns, so the camera's 1.2 is
// taken in pixels (0.46 mm at 26.02 px/cm) and the accelerometer's in m/s^2.
//
// Windowed recalculation (section 6.4.3, `recalculation: true`): the modelled deflection
// types 2 and 4 use is the model input corrected, once per vibration cycle (D.12's frequency
// for `payload`), by an offset and a sinusoid fitted to its error against the camera frames
// of the last cycle (model_recalculation.hpp).
//
// Robustness: a camera frame older than `history`, or a second frame with the same capture
// time, is dropped and counted; an accelerometer sample beyond `accel_limit` (saturated)
// is replaced by the model's relative acceleration, or zero, with the process noise raised
// to the limit for that step; a camera silence longer than `outage` is reported, and the
// variance keeps growing until frames return. Types 2 and 3 extrapolate the camera at
// most `extrapolate` s past the newest frame (0.15 s: the camera's 0.1 s lag and two frame
// periods; D.14 extrapolates without limit, which a large value gives back); beyond, type 2
// fills with the model alone and type 3 with nothing: through a 3 s outage on the rig that
// took type 3's worst error from 1.3 m to the accelerometer-only 0.1 m. Non-finite input
// never reaches the node (the runtime rejects and counts it).
//
// Warnings (Context::warn: an event, a log line and the node's `warnings`, each text once):
// the beam's model stepping for want of accelerometer samples, the model's acceleration
// standing in for the velocity, the first accelerometer sample out of order, the first saturated one, the first camera
// frame dropped for each reason, a camera outage, an input a type needs missing for
// `outage` s from the first accelerometer sample (it goes without it meanwhile), types 1-4
// with no camera frame `outage` s after the first accelerometer sample, camera frames
// with no accelerometer sample all run, and a recalculation payload outside D.12's table.
// Running counts (every 1000th saturated sample, every 100th dropped frame, the camera's
// return) stay plain events.
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <string>

#include "fusion_node_params.hpp"
#include "fusion_preset.hpp"
#include "tipcast/fusion/fill_sources.hpp"
#include "tipcast/fusion/model_recalculation.hpp"
#include "tipcast/models/beam.hpp"
#include "tipcast/fusion/tip_ekf.hpp"
#include "tipcast/sdk/plugin.hpp"

#include <sstream>

namespace tipcast::fusion {

namespace {

/// A parameter's value as a user wrote it ("0.5").
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class EkfNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    accel_in_ = spec.input("accel", MessageType::vector3)
                    .optional()
                    .describe("calibrated accelerometer, m/s^2; x along the vibration (without: the beam's model steps the filter)");
    camera_in_ = spec.input("camera", MessageType::scalar).optional().describe("camera deflection, m, t = capture time");
    velocity_in_ = spec.input("velocity", MessageType::scalar).optional().describe("platform velocity from the encoder, m/s");
    model_in_ = spec.input("model", MessageType::scalar).optional().describe("modelled tip deflection, m");
    model_accel_in_ =
        spec.input("model_acceleration", MessageType::scalar).optional().describe("modelled platform acceleration, m/s^2");
    delay_in_ = spec.input("delay", MessageType::scalar).optional().describe("camera capture delay, s (realignment)");
    estimate_out_ = spec.output("estimate", MessageType::estimate, "tip deflection w (m), its rate (m/s), variance of w (m^2)");
    // Parameters: the filter's (TipEkfParams, tip_ekf.hpp: accel_noise, history, initial
    // variance, bias) and the node's (EkfNodeParams, fusion_node_params.hpp: type, fills,
    // robustness limits, recalculation).
    spec.params(ekf_params_, "tip EKF");
    spec.params(params_, "fusion node");
  }

  void configure(ConfigureContext& ctx) override {
    if (!params_.preset.empty()) fill_from_fusion_preset(ctx, params_.preset);
    if (params_.recalculation) recalculated_.emplace(models::d12_natural_frequency(beam_and_payload()));
    ekf_.emplace(ekf_params_);
    beam_ = beam_model();
    base_ = SlopeEstimator(params_.base_window);
    announced_type_ = params_.type;
  }

  void on_parameter_changed(std::string_view name) override {
    if (name == "accel_noise") ekf_->set_accel_noise(ekf_params_.accel_noise);
  }

  void process(Context& ctx) override {
    if (params_.recalculation && !mass_checked_) {
      mass_checked_ = true;
      const double mass = beam_and_payload();
      if (mass > models::kD12HeaviestMass + 1e-12)
        ctx.warn("recalculation: beam + payload " + num(mass) + " kg is outside D.12's frequency table (up to " +
                 num(models::kD12HeaviestMass) + " kg: payloads 0 to 60 g): the vibration cycle is extrapolated; check `payload`");
    }
    const Message& m = ctx.input();
    if (ctx.is(accel_in_)) {
      accel(ctx, m);
    } else if (ctx.is(camera_in_)) {
      camera(ctx, m);
    } else if (ctx.is(velocity_in_)) {
      base_.add(m.t, m.as<Scalar>().value);
      have_velocity_ = true;
      last_velocity_ = m.t;
      step_without_accel(ctx, m.t);
    } else if (ctx.is(model_in_)) {
      model_w_ = m.as<Scalar>().value;
      if (recalculated_) recalculated_->add_model(m.t, *model_w_);
    } else if (ctx.is(model_accel_in_)) {
      model_a_ = m.as<Scalar>().value;
      step_without_accel(ctx, m.t);
    } else if (ctx.is(delay_in_)) {
      delay_ = m.as<Scalar>().value;
    }
  }

 private:
  bool modelled_input() const { return params_.type == 1 || params_.type == 2 || params_.type == 4; }
  /// D.12's beam with the payload, kg (the recalculation's vibration cycle).
  double beam_and_payload() const { return models::kD12BeamMass + params_.payload; }

  /// The beam's dynamics the steps without an accelerometer use: D.12's frequency for the
  /// beam and payload and its 0.0135 damping (unless given), eq. 3.128's forcing m / M.
  BeamModel beam_model() const {
    models::BeamParams b;
    b.payload = params_.payload;
    const auto eq = models::beam_equation(b);
    BeamModel beam;
    beam.omega = params_.beam_frequency > 0 ? params_.beam_frequency : models::d12_natural_frequency(beam_and_payload());
    beam.zeta = params_.beam_damping > 0 ? params_.beam_damping : 0.0135;
    beam.kappa = eq.forcing_mass / eq.modal_mass;
    return beam;
  }

  void announce_type(Context& ctx) {
    if (params_.type != announced_type_) {
      ctx.event(std::string("fusion type ").append(std::to_string(announced_type_)).append(" -> ").append(std::to_string(params_.type)));
      announced_type_ = params_.type;
    }
  }

  /// The platform's acceleration (the filter's input with the reading, or the beam
  /// model's forcing): modelled or from the encoder, as the type says, else the other one
  /// once the first has been missing for `outage` s, else 0.
  double platform_acceleration(Context& ctx) {
    if (modelled_input() && model_a_) return *model_a_;
    // A velocity that stopped coming (the encoder lost mid-run) must not hold its last slope.
    const bool velocity_current = have_velocity_ && time_to_seconds(accel_t_ - last_velocity_) <= params_.outage;
    if (velocity_current) return base_.slope();
    const Time missing_since = have_velocity_ ? last_velocity_ : *first_accel_;
    if (!modelled_input() && model_a_ && time_to_seconds(accel_t_ - missing_since) > params_.outage) {
      warn_once(ctx, "fusion type " + std::to_string(params_.type) +
                         (have_velocity_ ? " lost its velocity input" : " has no velocity input") +
                         ": the model's acceleration (model_acceleration) stands in for the encoder's");
      return *model_a_;
    }
    note_missing(ctx, modelled_input() ? "model_acceleration" : "velocity");
    return 0.0;
  }

  /// A velocity or model_acceleration sample: with no accelerometer sample for `outage` s
  /// (none connected, or it fell silent), the beam's model, forced by the platform's
  /// acceleration, steps the filter at this sample's time.
  void step_without_accel(Context& ctx, Time t) {
    if (!first_other_) first_other_ = t;
    const Time since = last_accel_ >= 0 ? last_accel_ : *first_other_;
    if (time_to_seconds(t - since) <= params_.outage) return;
    if (ekf_->started() && t <= ekf_->time()) return;  // velocity and model_acceleration at the same time: one step
    if (!accel_missing_) {
      accel_missing_ = true;
      ctx.warn("no accelerometer sample for " + num(params_.outage) +
               " s (outage): the beam's model, forced by the platform's acceleration, steps the filter (less accurate, "
               "docs/fusion.md); check the node feeding `accel`");
    }
    announce_type(ctx);
    if (!first_accel_) first_accel_ = t;
    accel_t_ = t;
    const double a_base = platform_acceleration(ctx);
    advance(ctx, t, a_base, params_.model_noise, beam_);
  }

  /// An accelerometer sample at t: the model's stepping, if on, ends (said in an event).
  void accel_back(Context& ctx, Time t) {
    if (accel_missing_) {
      accel_missing_ = false;
      ctx.event("accelerometer back: its readings step the filter again");
    }
    last_accel_ = t;
  }

  void accel(Context& ctx, const Message& m) {
    announce_type(ctx);
    const Time t = m.t;
    if (accel_missing_ && ekf_->started() && t <= ekf_->time() && t > last_accel_) {
      // The first sample back is at or before the model's last step (the accelerometer's path
      // may run a little behind the velocity's): it ends the model's stepping, not counted as
      // out of order; the next sample steps the filter.
      accel_back(ctx, t);
      return;
    }
    if (ekf_->started() && t <= ekf_->time()) {  // out of order or repeated: the filter cannot go back
      ctx.count_drop();
      warn_once(ctx, "accelerometer samples not later than the previous one are dropped (counted in dropped): the filter cannot go back; "
                     "check the time stamps of the node feeding `accel`");
      return;
    }
    accel_back(ctx, t);
    if (!first_accel_) first_accel_ = t;
    accel_t_ = t;
    // The input: the platform's acceleration (modelled or from the encoder) less the reading.
    const double a_base = platform_acceleration(ctx);
    double a_x = m.as<Vector3>().x - params_.accel_bias;
    double noise = ekf_params_.accel_noise;
    if (std::abs(a_x) > params_.saturation.accel_limit) {
      ++saturated_;
      if (saturated_ == 1)
        ctx.warn("accelerometer saturated (beyond accel_limit " + num(params_.saturation.accel_limit) +
                 " m/s^2): such samples are replaced by the model's relative acceleration (or 0), the process noise raised; "
                 "check the sensor's range or accel_limit");
      else if (saturated_ % 1000 == 0)
        ctx.event(std::string("accelerometer saturated (").append(std::to_string(saturated_)).append(" samples so far)"));
      a_x = a_base;  // no information about the tip: relative acceleration 0
      noise = params_.saturation.accel_limit;
    }
    advance(ctx, t, a_base - a_x, noise, {});
  }

  /// One step of the filter to t (input u, process noise sd `noise`, the beam's model when
  /// active), its fill, the outage checks, the estimate published.
  void advance(Context& ctx, Time t, double u, double noise, const BeamModel& beam) {
    // The fill, when no camera frame arrived since the last accelerometer sample.
    double fill_z = 0.0, fill_r = 0.0;
    if (ekf_->started() && !fresh_camera_) {
      if (const auto z = fill_value(ctx, t)) {
        const double dt = time_to_seconds(t - ekf_->time());
        fill_z = *z;
        fill_r = params_.fill_noise * params_.fill_noise / std::max(dt * params_.fill_rate, 1e-9);  // one fill's weight per 1/fill_rate
      }
    }
    fresh_camera_ = false;
    ekf_->set_accel_noise(noise);
    ekf_->step(t, u, fill_z, fill_r, beam);
    if (noise != ekf_params_.accel_noise) ekf_->set_accel_noise(ekf_params_.accel_noise);

    if (last_camera_arrival_ >= 0 && !outage_reported_ && time_to_seconds(t - last_camera_arrival_) > params_.outage) {
      outage_reported_ = true;
      ctx.warn(std::string("camera outage: no frame for ").append(std::to_string(params_.outage)).append(" s, variance growing"));
    }
    if (!no_camera_warned_ && last_camera_arrival_ < 0 && params_.type != 5 && time_to_seconds(t - *first_accel_) > params_.outage) {
      no_camera_warned_ = true;
      ctx.warn("no camera frame in the first " + num(params_.outage) + " s of accelerometer data: the estimate drifts with the variance growing "
                     "until one arrives; check the node feeding `camera` (a vision.led_tracker with learn_rest publishes no deflection until "
                     "the LED stands still: set its x_rest), or use type 5 for the accelerometer alone");
    }
    const Vec2 x = ekf_->state();
    ctx.publish(estimate_out_, t, Estimate{x(0), x(1), ekf_->covariance()(0, 0)});
  }

  /// The modelled deflection types 2 and 4 use: the model input, or its recalculation.
  std::optional<double> modelled_deflection(Time t) const { return recalculated_ ? recalculated_->at(t) : model_w_; }

  std::optional<double> fill_value(Context& ctx, Time t) {
    switch (params_.type) {
      case 1:
        return camera_history_.last();
      case 2: {
        const auto c = extrapolated_camera(t);
        const auto model = modelled_deflection(t);
        if (!model) {
          note_missing(ctx, "model");
          return c;
        }
        return c ? std::optional<double>(0.5 * (*c + *model)) : model;
      }
      case 3:
        return extrapolated_camera(t);
      case 4: {
        const auto model = modelled_deflection(t);
        if (!model) note_missing(ctx, "model");
        return model;
      }
      default:
        return std::nullopt;
    }
  }

  /// The camera extrapolated to t (types 2 and 3), but no further than `extrapolate` past
  /// the newest frame: a parabola run on through a camera outage diverges.
  std::optional<double> extrapolated_camera(Time t) const {
    if (newest_capture_ < 0 || time_to_seconds(t - newest_capture_) > params_.extrapolate) return std::nullopt;
    return camera_history_.at(t);
  }

  void camera(Context& ctx, const Message& m) {
    const Time t_capture = delay_ ? m.t_avail - seconds_to_time(*delay_) : m.t;
    const double z = m.as<Scalar>().value;
    const auto result = ekf_->camera(t_capture, z, params_.camera_noise * params_.camera_noise);
    if (result != CameraResult::applied) {
      ctx.count_drop();
      ++rejected_camera_;
      if (result == CameraResult::duplicate)
        warn_once(ctx, "camera frame dropped (duplicate capture time): counted in dropped; check the camera source's time stamps");
      else if (result == CameraResult::before_start)
        warn_once(ctx, "camera frame dropped (before the filter's first step): counted in dropped; the filter starts at the first "
                       "accelerometer sample (with none, `outage` s after the first velocity or model_acceleration sample); check "
                       "the node feeding `accel`");
      else
        warn_once(ctx, "camera frame dropped (older than the history): counted in dropped; frames later than history (" + num(ekf_params_.frames.history) +
                       " s) cannot be applied; raise history or check the camera's lag" + (delay_ ? " and the `delay` input" : ""));
      if (rejected_camera_ % 100 == 0)
        ctx.event(std::string("camera frame dropped (")
                      .append(result == CameraResult::duplicate ? "duplicate capture time" : "older than the history")
                      .append("; ")
                      .append(std::to_string(rejected_camera_))
                      .append(" so far)"));
      return;
    }
    camera_history_.add(t_capture, z);
    if (recalculated_) recalculated_->add_camera(t_capture, z);
    newest_capture_ = std::max(newest_capture_, t_capture);
    fresh_camera_ = true;
    if (outage_reported_) {
      ctx.event(std::string("camera back after ").append(std::to_string(time_to_seconds(ctx.now() - last_camera_arrival_))).append(" s"));
      outage_reported_ = false;
    }
    last_camera_arrival_ = ctx.now();
  }

  /// An input the type needs and has not had: said once it has been missing for `outage` s
  /// of accelerometer data (the first samples may come before the first of that input).
  void note_missing(Context& ctx, const char* what) {
    if (time_to_seconds(accel_t_ - *first_accel_) <= params_.outage) return;
    if (missing_noted_.insert(what).second)
      ctx.warn(std::string("fusion type ").append(std::to_string(params_.type)).append(" has no ").append(what).append(" input: going without it"));
  }

  void warn_once(Context& ctx, const std::string& text) {
    if (missing_noted_.insert(text).second) ctx.warn(text);
  }

  InputPort accel_in_, camera_in_, velocity_in_, model_in_, model_accel_in_, delay_in_;
  OutputPort estimate_out_;
  TipEkfParams ekf_params_;  // accel_noise (runtime), history, initial_variance, bias_walk, initial_bias
  EkfNodeParams params_;     // type (runtime), camera_noise and fill_noise (runtime), the rest

  std::optional<TipEkf> ekf_;
  std::optional<ModelRecalculation> recalculated_;
  SlopeEstimator base_;
  CameraExtrapolator camera_history_;
  std::optional<double> model_w_, model_a_, delay_;
  bool have_velocity_ = false, fresh_camera_ = false, outage_reported_ = false;
  Time last_velocity_ = 0;  // the latest velocity sample's time
  Time last_camera_arrival_ = -1, newest_capture_ = -1;
  std::int64_t announced_type_ = 4;
  std::uint64_t saturated_ = 0, rejected_camera_ = 0;
  std::set<std::string> missing_noted_;  ///< the texts warned (and the missing inputs noted)
  std::optional<Time> first_accel_;  ///< the filter's first step (an accelerometer sample's, or the model's)
  Time accel_t_ = 0;                 ///< the filter's latest step
  BeamModel beam_;                   ///< the beam's dynamics for steps with no accelerometer
  std::optional<Time> first_other_;  ///< the first velocity or model_acceleration sample
  Time last_accel_ = -1;             ///< the latest accelerometer sample (-1: none yet)
  bool accel_missing_ = false;       ///< the beam's model steps the filter
  bool mass_checked_ = false, no_camera_warned_ = false;
};

}  // namespace

KindDescriptor ekf_kind() {
  return kind<EkfNode>("fusion.ekf",
                       "EKF fusing accelerometer, late camera frames (at capture time) and the MFLM model; type 1-5 of section 5.2.1");
}

}  // namespace tipcast::fusion
