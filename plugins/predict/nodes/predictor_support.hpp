// What the thesis's predictors share (Appendix D.13-D.15): the input voltage schedule they
// know in advance, the thesis's MFLM model run ahead with it, and the beam's horizon.
// The schedule is the rig's (rig.mflm), one described struct both declare
// (tipcast/models/voltage_schedule.hpp): `drive: step`, the step of `voltage` from
// `step_start` for `step_duration`; `drive: cycle`, the repeating drive cycle of
// tipcast/models/drive_cycle.hpp.
#pragma once

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "predictor_params.hpp"
#include "tipcast/models/beam.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/predict/horizon.hpp"
#include "tipcast/predict/prediction_guard.hpp"

namespace tipcast::predict {

/// The parameters of the predictors that run the thesis's model ahead (predict.model_based,
/// predict.ekf_model_based): the beam's horizon (`horizon`, runtime; `grid`), the run's
/// voltage schedule, the payload and warn_after. Three described groups, declared together.
struct ModelAheadParams {
  BeamHorizonParams beam;            ///< horizon, grid (omega, zeta, kappa: computed, beam_params())
  models::VoltageSchedule schedule;  ///< voltage, step_start, step_duration, drive
  PredictorParams run;               ///< payload, warn_after

  void declare(NodeSpec& spec) {
    spec.params(beam, "horizon");
    spec.params(schedule, "voltage schedule");
    spec.params(run, "predictor");
  }

  models::MflmParams model_params() const {
    models::MflmParams p;
    p.beam.payload = run.payload;
    return p;
  }

  /// The beam as the thesis models it: D.12's frequency for beam + payload, zeta 0.0135,
  /// eq. 3.128's forcing m / M; the grid and horizon as given.
  BeamHorizonParams beam_params() const {
    models::BeamParams b;
    b.payload = run.payload;
    const auto eq = models::beam_equation(b);
    BeamHorizonParams h = beam;
    h.omega = models::d12_natural_frequency(run.beam_and_payload());
    h.zeta = 0.0135;
    h.kappa = eq.forcing_mass / eq.modal_mass;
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
    rebuild(p);
  }
  /// After a horizon change: the same model, a new horizon.
  void rebuild(const ModelAheadParams& p) {
    horizon_.emplace(p.beam_params());
    grid_ = p.beam.grid;
    k_.reset();
  }
  /// S for the window starting at the grid point at or before t.
  const Vec2& forcing_at(Time t) {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(time_to_seconds(t) / grid_)));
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
  std::optional<ModelLookahead> lookahead_;
  std::optional<BeamHorizon> horizon_;
  std::optional<std::size_t> k_;
  std::optional<double> held_;
  std::size_t held_at_ = 0;
  ModelLookahead::Schedule planned_;
  bool follow_schedule_ = false;
  double grid_ = 1e-3;
};

}  // namespace tipcast::predict
