// What the thesis's predictors share (Appendix D.13-D.15): the input voltage schedule they
// know in advance, the thesis's MFLM model run ahead with it, and the beam's horizon.
// The schedule is the rig's (rig.mflm), one described struct both declare
// (tipcast/models/voltage_schedule.hpp): `drive: step`, the step of `voltage` from
// `step_start` for `step_duration`; `drive: cycle`, the repeating drive cycle of
// tipcast/models/drive_cycle.hpp.
//
// `preset: FILE` (ModelAheadParams::load_preset; empty: the thesis's constants, as before): the
// model run ahead takes the preset's model sections (motor, vehicle, beam, payload: read by
// models::load_preset_file, as model.mflm reads them), the beam's horizon the first mode of its
// `modal:` section (frequency, damping, forcing_gain; each 0 or absent: the thesis's). Parameters
// the pipeline sets (payload) win over the preset's.
#pragma once

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "predictor_params.hpp"
#include "tipcast/models/beam.hpp"
#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/param_preset.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/predict/horizon.hpp"
#include "tipcast/predict/modal_filter.hpp"
#include "tipcast/predict/prediction_guard.hpp"

namespace tipcast::predict {

/// A preset's `modal:` section as predict.modal reads it: the keys are its node's and its
/// filter's parameters (read_preset_section refuses any other), so it is read through both
/// descriptions, whatever part of it a reader uses (predict.modal's fill_from_preset too).
struct ModalSectionFields {
  ModalNodeParams node;
  ModalFilterParams filter;

  static void describe(FieldList<ModalSectionFields>& f) {
    f.fields_of(&ModalSectionFields::node);
    f.fields_of(&ModalSectionFields::filter);
  }
};

/// The beam's first mode a preset gives: w'' + 2 zeta omega w' + omega^2 w = g a. Each 0:
/// the thesis's (D.12's frequency, zeta 0.0135, eq. 3.128's m / M).
struct FirstMode {
  double frequency = 0.0;     ///< omega, rad/s
  double damping = 0.0;       ///< zeta
  double forcing_gain = 0.0;  ///< g
  bool given() const { return frequency > 0 || damping > 0 || forcing_gain > 0; }
};

/// The parameters of the predictors that run the thesis's model ahead (predict.model_based,
/// predict.ekf_model_based): the beam's horizon (`horizon`, runtime; `grid`), the run's
/// voltage schedule, the payload and warn_after. Three described groups, declared together;
/// with a preset (load_preset), the model's constants and the beam's first mode it gives.
struct ModelAheadParams {
  BeamHorizonParams beam;            ///< horizon, grid (omega, zeta, kappa: computed, beam_params())
  models::VoltageSchedule schedule;  ///< voltage, step_start, step_duration, drive
  PredictorParams run;               ///< payload, warn_after
  std::optional<models::MflmParams> model;  ///< the preset's model constants; none: the thesis's
  FirstMode first_mode;                     ///< the preset's `modal:` first mode; 0s: the thesis's

  void declare(NodeSpec& spec) {
    spec.params(beam, "horizon");
    spec.params(schedule, "voltage schedule");
    spec.params(run, "predictor");
  }

  /// Reads the preset file `preset` (a path, relative to the pipeline's folder, or a preset's
  /// name: models::resolve_preset) at configure time; nothing when empty.
  ///  - model: its motor, vehicle, beam and payload sections, by models::load_preset_file (the
  ///    reader model.mflm uses, so both read one preset the same way). `payload` is also this
  ///    node's parameter: the preset's fills it when the pipeline does not set it.
  ///  - first_mode: its `modal:` section's frequency, damping and forcing_gain. Of the
  ///    sections an identified preset holds, that is the one giving the beam's physical first
  ///    mode in the form the horizon integrates (eq. 3.128: w'' + 2 zeta omega w' + omega^2 w =
  ///    g a, BeamHorizonParams' omega, zeta, kappa), each value checked against its reader's
  ///    range (identify clamps a fit outside it: a negative damping would make the horizon's
  ///    free response grow) and 0 meaning the prior, as in predict.modal. `identified:` is
  ///    the fit's report (value, standard error, unit; read by no node, values unchecked),
  ///    `fusion:` has fusion.ekf's beam_frequency and beam_damping but no forcing gain, and
  ///    `beam:` is model.mflm's material and geometry (E, b, h, L, rho, D), not the first
  ///    mode identified on the rig.
  /// Throws ConfigError naming `preset`, its message "FILE:LINE:COL: ..." (the shared readers').
  void load_preset(ConfigureContext& ctx, const std::string& preset) {
    if (preset.empty()) return;
    try {
      const std::string path = models::resolve_preset(preset, ctx.pipeline_dir());
      const models::ModelPreset read = models::load_preset_file(path);
      if (auto problem = read.values.validate()) throw std::runtime_error(path + ": " + problem->field + ": " + problem->message);
      // `payload` is this node's parameter too: read again through its description (its
      // range, FILE:LINE:COL), it fills the parameter when the pipeline does not set it.
      PredictorParams from_preset;
      for (const auto& name : models::read_preset_section(path, "payload", from_preset))
        if (!ctx.is_given(name)) ctx.set_param(name, fields_of<PredictorParams>().find(name)->get(from_preset));
      model = read.values;
      ModalSectionFields modal;
      models::read_preset_section(path, "modal", modal, "predict.modal");
      first_mode = {modal.node.frequency, modal.node.damping, modal.node.forcing_gain};
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw ConfigError(e.what(), "preset");
    }
  }

  /// The model run ahead: the thesis's constants (or the preset's) with the payload.
  models::MflmParams model_params() const {
    models::MflmParams p = model.value_or(models::MflmParams{});
    p.beam.payload = run.payload;
    return p;
  }

  /// The beam as the thesis models it: D.12's frequency for beam + payload, zeta 0.0135,
  /// eq. 3.128's forcing m / M (of the preset's beam, when it gives one); the preset's first
  /// mode replaces each where it gives it. The grid and horizon as given.
  BeamHorizonParams beam_params() const {
    models::BeamParams b = model ? model->beam : models::BeamParams{};
    b.payload = run.payload;
    const auto eq = models::beam_equation(b);
    BeamHorizonParams h = beam;
    h.omega = first_mode.frequency > 0 ? first_mode.frequency : models::d12_natural_frequency(run.beam_and_payload());
    h.zeta = first_mode.damping > 0 ? first_mode.damping : 0.0135;
    h.kappa = first_mode.forcing_gain > 0 ? first_mode.forcing_gain : eq.forcing_mass / eq.modal_mass;
    return h;
  }
};

/// A predictor's guard (tipcast/predict/prediction_guard.hpp) as a node uses it: its
/// parameters declared with the node's, its events published once per change, its figures
/// in the node's metrics (none with `guard: false`, so the thesis's runs report as before).
class NodeGuard {
 public:
  void declare(NodeSpec& spec) { spec.params(params_, "prediction guard"); }
  void configure() { guard_.set_params(params_); }
  /// After any parameter change (the guard's are runtime-settable).
  void parameter_changed(std::string_view name) {
    if (name.starts_with("guard")) guard_.set_params(params_);
  }
  void observe(Time t_capture, double w) { guard_.observe(time_to_seconds(t_capture), w); }
  void allow_fallback(bool allowed) { guard_.allow_fallback(allowed); }
  /// Starts judging afresh (PredictionGuard::reset()).
  void reset() { guard_.reset(); }
  /// The prediction to publish for the model's (value, variance) at `target`, made at t.
  Prediction guard(Context& ctx, Time t, Time target, double value, double variance) {
    const GuardedPrediction g = guard_.guard(time_to_seconds(t), time_to_seconds(target), value, variance);
    if (g.event) ctx.event(*g.event);
    return Prediction{target, g.value, g.variance};
  }
  Metrics metrics() const {
    if (!params_.enabled) return {};
    return {{"guard_fallback_share", guard_.fallback_share()},
            {"guard_scored", static_cast<std::int64_t>(guard_.scored())},
            {"guard_clamped", static_cast<std::int64_t>(guard_.clamped())},
            {"guard_rejected", static_cast<std::int64_t>(guard_.rejected())}};
  }

 private:
  GuardParams params_;
  PredictionGuard guard_{GuardParams{}};
};

/// A parameter's value as a user wrote it ("1", "0.5").
inline std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Says, once, why a predictor publishes nothing (Context::warn): when inputs have been
/// arriving for `warn_after` s without a prediction, or at the end of a run without one.
class SilenceWatch {
 public:
  /// On every input (at ctx.now()); `waiting_for` says what is missing.
  void input(Context& ctx, double warn_after, const std::string& waiting_for) {
    if (!first_) first_ = ctx.now();
    if (published_ || warned_ || time_to_seconds(ctx.now() - *first_) < warn_after) return;
    warned_ = true;
    ctx.warn("nothing predicted after " + num(warn_after) + " s of input: " + waiting_for);
  }
  void published() { published_ = true; }
  /// At the end: says so when the whole run gave no prediction and nothing was said yet.
  void finish(Context& ctx, const std::string& waiting_for) {
    if (published_ || warned_) return;
    warned_ = true;
    ctx.warn("no prediction in the whole run: " + waiting_for);
  }

 private:
  std::optional<Time> first_;
  bool published_ = false, warned_ = false;
};

/// Says once when beam + payload lies outside D.12's frequency table (the frequency a
/// predictor uses is then extrapolated).
inline void check_d12_mass(Context& ctx, bool& checked, double mass, const char* what_to_do) {
  if (checked) return;
  checked = true;
  if (mass >= models::kD12LightestMass - 1e-12 && mass <= models::kD12HeaviestMass + 1e-12) return;
  ctx.warn("beam + payload " + num(mass) + " kg is outside D.12's frequency table (" + num(models::kD12LightestMass) + " to " +
           num(models::kD12HeaviestMass) + " kg: payloads 0 to 60 g): the beam's natural frequency is extrapolated; " + what_to_do);
}

/// The forced response over the horizon, kept sliding with the run's time.
class ForcingTracker {
 public:
  void configure(const ModelAheadParams& p) {
    planned_ = p.schedule.voltage_function();
    follow_schedule_ = p.run.follows_schedule();
    lookahead_.emplace(p.model_params(), planned_, p.beam.grid);
    first_mode_ = p.first_mode.given();
    mode_x_ = Vec2::Zero();
    mode_k_ = 0;
    rebuild(p);
  }
  /// After a horizon change: the same model, a new horizon.
  void rebuild(const ModelAheadParams& p) {
    horizon_.emplace(p.beam_params());
    phi_h_ = horizon_->transition(horizon_->horizon());
    grid_ = p.beam.grid;
    k_.reset();
  }
  /// S for the window starting at the grid point at or before t.
  const Vec2& forcing_at(Time t) { return forcing_at_step(step_of(t)); }
  /// S for the window starting at grid point k.
  const Vec2& forcing_at_step(std::size_t k) {
    if (!k_ || k < *k_ || k > *k_ + horizon_->steps()) {
      std::deque<double> window;
      for (std::size_t i = 0; i < horizon_->steps(); ++i) window.push_back(lookahead_->acceleration(k + i));
      horizon_->reset(std::move(window));
      k_ = k;
    }
    while (*k_ < k) {
      horizon_->advance(lookahead_->acceleration(*k_ + horizon_->steps()));
      ++*k_;
    }
    lookahead_->forget_before(*k_);
    return horizon_->forcing();
  }
  /// The change of the modelled deflection over the horizon from t (predict.model_based's
  /// D.13 increment): the thesis's model's, w_model(t + h) - w_model(t) (model_deflection);
  /// with a preset's first mode (ModelAheadParams::first_mode), that mode's instead, driven
  /// by the model's platform acceleration: [Phi(h) x(k) + S(k)](0) - x(k)(0), x(k) the mode's
  /// state at t's grid point k (the modelled run from rest), S(k) the forced response over
  /// the horizon (forcing_at). Drops the model's points before t.
  double model_change(Time t, Time target) {
    if (!first_mode_) {
      const double change = model_deflection(target) - model_deflection(t);
      forget_before(t);
      return change;
    }
    // The mode's state moves forward only (a time before the last one's step takes that step).
    for (const std::size_t k = step_of(t); mode_k_ < k; ++mode_k_)
      mode_x_ = horizon_->phi() * mode_x_ + horizon_->gamma() * lookahead_->acceleration(mode_k_);
    const Vec2 ahead = phi_h_ * mode_x_ + forcing_at_step(mode_k_);
    return ahead(0) - mode_x_(0);
  }
  /// The modelled deflection at time t (grid point at or before).
  double model_deflection(Time t) {
    return lookahead_->deflection(static_cast<std::size_t>(std::max(0.0, std::floor(time_to_seconds(t) / grid_))));
  }
  /// The measured voltage `v` at time t (used when the predictor's `voltage` input is
  /// connected): held over the horizon from then on, or with `voltage_lookahead: schedule`
  /// for the grid step it falls in, the schedule after it.
  void hold_voltage(Time t, double v) {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(time_to_seconds(t) / grid_)));
    if (follow_schedule_) {
      if (held_ && *held_ == v && held_at_ == k) return;
      lookahead_->hold_voltage_then(k, v, planned_);
    } else {
      if (held_ && *held_ == v) return;
      lookahead_->hold_voltage(k, v);
    }
    held_ = v;
    held_at_ = k;
    k_.reset();  // the future accelerations changed: the next window is summed afresh
  }
  /// Drops the model's grid points before time t (the predictor will not look back).
  void forget_before(Time t) {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(time_to_seconds(t) / grid_)));
    if (!k_ || k <= *k_) lookahead_->forget_before(k);
  }
  BeamHorizon& horizon() { return *horizon_; }

 private:
  /// The grid point at or before t.
  std::size_t step_of(Time t) const { return static_cast<std::size_t>(std::max(0.0, std::floor(time_to_seconds(t) / grid_))); }

  std::optional<ModelLookahead> lookahead_;
  std::optional<BeamHorizon> horizon_;
  std::optional<std::size_t> k_;
  std::optional<double> held_;
  std::size_t held_at_ = 0;
  ModelLookahead::Schedule planned_;
  bool follow_schedule_ = false;
  double grid_ = 1e-3;
  Mat2 phi_h_ = Mat2::Identity();  // Phi over the horizon
  // predict.model_based with a preset's first mode: that mode's modelled state at grid point mode_k_.
  bool first_mode_ = false;
  Vec2 mode_x_ = Vec2::Zero();
  std::size_t mode_k_ = 0;
};

}  // namespace tipcast::predict
