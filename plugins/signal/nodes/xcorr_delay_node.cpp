// signal.xcorr_delay: the camera's capture delay by cross-correlating the accelerometer-derived
// displacement with the camera-derived deflection (thesis section 5.1.3, eq. 5.15-5.22;
// tipcast/signal/delay_estimator.hpp), and the camera measurement re-timed by it.
//
//   reference (scalar) --+                          --> delay   (scalar, s)
//                        +--> [signal.xcorr_delay]
//   delayed   (scalar) --+                          --> aligned (scalar: the camera value, t = s - delay)
//
// reference: the accelerometer-derived displacement (signal.displacement/displacement), taken
// at its t. delayed: the camera-derived deflection (vision.led_tracker/deflection), placed at
// s = its t_avail (time_base: t_avail, default: the time the computer received it, which is
// what the thesis's program knew) or at s = its t (time_base: t).
//
// What the delay means. The rig's camera stamps each frame's t at the true mid-exposure and
// delivers it at t_avail = t + lag (lag ~ N(0.097 s, 3 ms)). With time_base t_avail the
// estimate is the delay between arrival and capture, i.e. the mean of t_avail - t over the
// window (plus whatever time shift the tracker's blur handling leaves): the thesis's capture
// delay, and the quantity to compare with the rig's 0.097 s. With time_base t the stamps are
// already at capture time and the estimate is what is left: about 0 on the rig, or the error
// of a real camera's stamps.
//
// Each camera value is folded into the correlation (eq. 5.22 with P = 1) once the reference
// reaches its s - min_delay; `delay` is published after each fold once min_samples are in (and
// the normalised peak reaches min_correlation); nothing is published before (no made-up delay).
// `aligned` is published for every camera value at once, at t = s - delay with the latest
// estimate, or with `initial_delay` until the first estimate exists (a prior, 0.097 s: section
// 4.2.5). Parameters: time_base, min_delay (0 s), max_delay (0.25 s), resolution (0.5 ms),
// window (4 s: many periods of the beam's ~3 Hz vibration), k (0.5: eq. 5.21),
// normalise (true), min_samples (30), min_correlation (0.5), detrend (0.3 s: drift removal,
// see delay_estimator.hpp; estimates come detrend / 2 later), initial_delay (0.097 s).
// Values that are not finite or not later than the previous one on their input are dropped
// and counted; camera values the reference cannot cover are counted as dropped too.
// Warnings (Context::warn, once each): the first drop of each kind, and no estimate `window`
// s after the first camera value with min_samples folded (the correlation stays below
// min_correlation), or at the end of a run that gave none.
#include <sstream>

#include "kinds.hpp"
#include "tipcast/signal/delay_estimator.hpp"

namespace tipcast::signal {

namespace {

/// Where a camera value is placed in time (before the estimator's parameters).
struct XcorrTimeBase {
  std::string time_base = "t_avail";

  static void describe(FieldList<XcorrTimeBase>& f) {
    f.field(&XcorrTimeBase::time_base, "time_base", "camera value placed at its arrival (t_avail) or its stamp (t)")
        .choices({"t_avail", "t"});
  }
};

/// The prior `aligned` uses until the first estimate (section 4.2.5: the rig's 0.097 s).
struct XcorrPrior {
  double initial_delay = 0.097;  ///< s

  static void describe(FieldList<XcorrPrior>& f) {
    f.field(&XcorrPrior::initial_delay, "initial_delay", "delay used for `aligned` before the first estimate").unit("s").range(-10, 10);
  }
};

class XcorrDelayNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    reference_in_ = spec.input("reference", MessageType::scalar).describe("accelerometer-derived displacement, m");
    delayed_in_ = spec.input("delayed", MessageType::scalar).describe("camera-derived deflection, m (t frame time, t_avail arrival)");
    delay_out_ = spec.output("delay", MessageType::scalar, "estimated capture delay, s");
    aligned_out_ = spec.output("aligned", MessageType::scalar, "camera value re-timed to s - delay");
    spec.params(time_base_, "time base");
    spec.params(params_, "delay estimator");
    spec.params(prior_, "prior");
  }

  void configure(ConfigureContext&) override {
    estimator_.emplace(params_);  // validate() has checked the lag grid
    use_arrival_ = time_base_.time_base == "t_avail";
    delay_ = prior_.initial_delay;
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const double v = m.as<Scalar>().value;
    std::size_t folded = 0;
    if (ctx.is(reference_in_)) {
      if (!reference_gate_.accept(ctx, m.t, v)) return;
      estimator_->add_reference(time_to_seconds(m.t), v);
      folded = estimator_->update();
    } else {
      const Time s = use_arrival_ ? m.t_avail : m.t;
      if (!delayed_gate_.accept(ctx, s, v)) return;
      folded = estimator_->add_measurement(time_to_seconds(s), v);
      ctx.publish(aligned_out_, s - seconds_to_time(delay_), Scalar{v});
    }
    const std::uint64_t uncovered = estimator_->uncovered();
    if (uncovered > uncovered_) {
      ctx.count_drop(uncovered - uncovered_);
      if (uncovered_ == 0)
        ctx.warn("camera values the reference does not cover (it must reach back to their time less max_delay) are dropped "
                 "(counted in dropped); check that `reference` starts before the camera and keeps up with it");
    }
    uncovered_ = uncovered;
    if (!first_delayed_ && !ctx.is(reference_in_)) first_delayed_ = ctx.now();
    if (folded == 0) return;
    folded_ += folded;
    if (const auto e = estimator_->estimate()) {
      delay_ = e->delay;
      estimated_ = true;
      ctx.publish(delay_out_, ctx.now(), Scalar{delay_});
    } else if (!estimated_ && !silence_warned_ && folded_ >= static_cast<std::uint64_t>(params_.min_samples) &&
               time_to_seconds(ctx.now() - *first_delayed_) >= params_.window) {
      silence_warned_ = true;
      ctx.warn(no_estimate_text());
    }
  }

  void finish(Context& ctx) override {
    if (first_delayed_ && !estimated_ && !silence_warned_) ctx.warn(no_estimate_text());
  }

 private:
  InputPort reference_in_, delayed_in_;
  OutputPort delay_out_, aligned_out_;
  XcorrTimeBase time_base_;
  DelayEstimatorParams params_;
  XcorrPrior prior_;
  std::optional<DelayEstimator> estimator_;
  SampleGate reference_gate_{"reference"}, delayed_gate_{"delayed"};
  bool use_arrival_ = true;
  double delay_ = 0.0;
  std::uint64_t uncovered_ = 0, folded_ = 0;
  std::optional<Time> first_delayed_;
  bool estimated_ = false, silence_warned_ = false;

  std::string no_estimate_text() const {
    std::ostringstream s;
    s << "no delay estimate: the correlation of `delayed` with `reference` stays below min_correlation (" << params_.min_correlation
      << ") or fewer than min_samples (" << params_.min_samples << ") camera values were folded; `aligned` uses initial_delay ("
      << prior_.initial_delay << " s); check that both see the same motion, or lower min_correlation";
    return s.str();
  }
};

}  // namespace

KindDescriptor xcorr_delay_kind() {
  return kind<XcorrDelayNode>("signal.xcorr_delay",
                              "camera capture delay by cross-correlation with the accelerometer (eq. 5.15-5.22)");
}

}  // namespace tipcast::signal
