// basic.signal: a sampled test signal.
//
//   (source) --> [basic.signal] --> out (scalar)
//
// Shapes, with A = amplitude, c = offset, f = frequency:
//   constant  y = c + A
//   step      y = c + A for step_time <= t < step_time + step_duration, else c
//   sine      y = c + A sin(2 pi f t + phase)
//   chirp     y = c + A sin(2 pi (f t + (f_end - f) t^2 / (2 T)))   (linear sweep f -> f_end over T = duration)
//   noise     y = c + A n, n ~ N(0, 1) from the node's seed
// Sample k is at t_k = round(k / rate) ns, computed from k so that no rounding accumulates.
#include <cmath>
#include <numbers>
#include <random>

#include "kinds.hpp"

namespace tipcast::basic {

namespace {

struct SignalParams {
  std::string shape = "sine";
  double amplitude = 1.0;
  double offset = 0.0;
  double frequency = 1.0;       ///< Hz
  double frequency_end = 10.0;  ///< Hz
  double phase = 0.0;           ///< rad
  double step_time = 1.0;       ///< s
  double step_duration = -1.0;  ///< s, negative: for ever
  double rate = 1000.0;         ///< Hz
  double start = 0.0;           ///< s
  double stop = -1.0;           ///< s, negative: never

  static void describe(FieldList<SignalParams>& f) {
    using P = SignalParams;
    f.field(&P::shape, "shape", "constant, step, sine, chirp or noise").choices({"constant", "step", "sine", "chirp", "noise"});
    f.field(&P::amplitude, "amplitude", "amplitude (noise: standard deviation)").runtime();
    f.field(&P::offset, "offset", "added to every sample").runtime();
    f.field(&P::frequency, "frequency", "sine frequency, chirp start frequency").unit("Hz").range(0, 1e6).runtime();
    f.field(&P::frequency_end, "frequency_end", "chirp end frequency").unit("Hz").range(0, 1e6);
    f.field(&P::phase, "phase", "sine phase").unit("rad");
    f.field(&P::step_time, "step_time", "time of the step").unit("s").min(0);
    f.field(&P::step_duration, "step_duration", "how long the step lasts before returning to the offset (negative: for ever)")
        .unit("s");
    f.field(&P::rate, "rate", "sample rate").unit("Hz").range(1e-3, 1e8);
    f.field(&P::start, "start", "time of the first sample").unit("s").min(0);
    f.field(&P::stop, "stop", "time after which no samples are made (negative: never)").unit("s");
  }
};

class SignalGenerator final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    out_ = spec.output("out", MessageType::scalar, "the signal");
    spec.params(p_, "test signal");
  }

  void configure(ConfigureContext&) override { noise_.seed(0); }

  void process(Context& ctx) override {
    if (!seeded_) {
      noise_.seed(ctx.seed());
      seeded_ = true;
    }
    const Time start = seconds_to_time(p_.start);
    const Time t = start + static_cast<Time>(std::llround(static_cast<double>(k_) * 1e9 / p_.rate));
    if (p_.stop >= 0 && t > seconds_to_time(p_.stop)) return;  // start after stop: no samples at all
    if (t > ctx.now()) {  // first wake-up at 0, first sample later
      ctx.wake_at(t);
      return;
    }
    ctx.publish(out_, t, Scalar{value_at(t, ctx)});
    ++k_;
    const Time next = start + static_cast<Time>(std::llround(static_cast<double>(k_) * 1e9 / p_.rate));
    if (next <= ctx.end_time() && (p_.stop < 0 || next <= seconds_to_time(p_.stop))) ctx.wake_at(next);
  }

 private:
  double value_at(Time t, const Context& ctx) {
    const double s = time_to_seconds(t);
    const double two_pi = 2.0 * std::numbers::pi;
    const std::string& shape = p_.shape;
    if (shape == "constant") return p_.offset + p_.amplitude;
    if (shape == "step") {
      const bool after_start = t >= seconds_to_time(p_.step_time);
      const bool before_end = p_.step_duration < 0 || t < seconds_to_time(p_.step_time + p_.step_duration);
      return p_.offset + (after_start && before_end ? p_.amplitude : 0.0);
    }
    if (shape == "sine") return p_.offset + p_.amplitude * std::sin(two_pi * p_.frequency * s + p_.phase);
    if (shape == "chirp") {
      const double total = std::max(time_to_seconds(ctx.end_time()), 1e-9);
      return p_.offset + p_.amplitude * std::sin(two_pi * (p_.frequency * s + (p_.frequency_end - p_.frequency) * s * s / (2 * total)));
    }
    return p_.offset + p_.amplitude * gauss_(noise_);
  }

  OutputPort out_;
  SignalParams p_;
  std::uint64_t k_ = 0;
  bool seeded_ = false;
  std::mt19937_64 noise_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

}  // namespace

KindDescriptor signal_generator_kind() {
  return kind<SignalGenerator>("basic.signal", "test signal: constant, step, sine, chirp or seeded white noise");
}

}  // namespace tipcast::basic
