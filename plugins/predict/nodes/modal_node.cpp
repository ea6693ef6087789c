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
//   voltage is optional: without it the schedule (`drive`, `voltage`, `step_start`, `step_duration`)
//   gives the input now and over the horizon, as the thesis's predictors know it; with it the
//   latest measured voltage is used and held over the horizon (a recording knows no schedule).
//
// The accelerometer is averaged over each `step`; one filter step per `step`, closed when the
// first sample of the next one arrives. Priors: omega from D.12 for beam + payload, zeta 0.0135,
// the forcing gain from the first mode of a cantilever with the tip mass (mode shape with the
// frequency equation's root, models::cantilever_roots). A start or stop (the voltage changing,
// or the platform starting or coming to rest by the estimate) is announced as an event and
// widens the platform's process noise for `transient` seconds.
//
// Robustness: accelerometer samples out of order are dropped and counted; a saturated one
// (beyond `accel_limit`) is left out of its step's mean, counted, with an event; camera
// frames older than `history` or repeated are dropped and counted; frames captured after
// the filter's time wait until it gets there.
// Each of these is also a warning (Context::warn) the first time, saying what to check; so
// are inputs arriving for `warn_after` s with no accelerometer sample (nothing is estimated
// or predicted before one), a whole run without a prediction, and beam + payload outside
// D.12's table (the frequency prior is then extrapolated).
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "predictor_support.hpp"
#include "tipcast/sdk/plugin.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/predict/modal_filter.hpp"

namespace tipcast::predict {

namespace {

class Modal final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    accel_in_ = spec.input("accel", MessageType::vector3).describe("calibrated accelerometer, m/s^2; x along the vibration");
    position_in_ = spec.input("position", MessageType::scalar).describe("platform position from the encoder, m");
    camera_in_ = spec.input("camera", MessageType::scalar).optional().describe("camera deflection, m, t = capture time");
    voltage_in_ = spec.input("voltage", MessageType::scalar).optional().describe("measured motor voltage, V: used now and held over the horizon instead of the schedule");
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
  }

  void configure(ConfigureContext&) override {
    configure_filter();
    schedule_fn_ = schedule_.voltage_function();
  }

  /// The filter from its parameters, with the priors the masses give: D.12's frequency for
  /// beam + payload, the cantilever's tip participation for the forcing gain.
  void configure_filter() {
    ModalFilterParams p = filter_params_;
    p.omega = models::d12_natural_frequency(params_.beam_mass + run_.payload);
    p.gain = cantilever_tip_participation(params_.beam_mass, params_.tip_mass + run_.payload);
    filter_.emplace(p);
  }

  void process(Context& ctx) override {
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
    } else if (ctx.is(position_in_)) {
      position_ = m.as<Scalar>().value;
      position_fresh_ = true;
    } else if (ctx.is(camera_in_)) {
      camera(ctx, time_to_seconds(m.t), m.as<Scalar>().value);
    } else if (ctx.is(voltage_in_)) {
      measured_voltage_ = m.as<Scalar>().value;
    }
  }

  double voltage_at(double t) const { return measured_voltage_ ? *measured_voltage_ : schedule_fn_(t); }

  void accel(Context& ctx, const Message& m) {
    const double t = time_to_seconds(m.t);
    if (last_accel_t_ && t <= *last_accel_t_) {
      ctx.count_drop();
      warn_once(ctx, "accelerometer samples not later than the previous one are dropped (counted in dropped); check the time stamps of the node feeding `accel`");
      return;
    }
    last_accel_t_ = t;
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
    if (last_u_ && u != *last_u_) {
      filter_->transient_until(t + params_.transient);
      ctx.event(std::string(std::abs(u) > std::abs(*last_u_) ? "start" : "stop")
                    .append(": voltage ")
                    .append(std::to_string(*last_u_))
                    .append(" -> ")
                    .append(std::to_string(u))
                    .append(" V"));
    }
    last_u_ = u;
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
    if (r != FrameResult::applied) drop_frame(ctx, r == FrameResult::duplicate ? "duplicate capture time" : "older than the history");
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
    const double w = filter_->predict(horizon, [this](double s) { return voltage_at(s); }, &variance);
    ctx.publish(prediction_out_, tt, Prediction{tt + seconds_to_time(horizon), w, variance});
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

  std::optional<ModalFilter> filter_;
  ModelLookahead::Schedule schedule_fn_;
  std::optional<double> measured_voltage_, last_accel_t_, last_u_;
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
