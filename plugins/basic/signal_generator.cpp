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

class SignalGenerator final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    out_ = spec.output("out", MessageType::scalar, "the signal");
    spec.param(shape_, "shape", "sine", "constant, step, sine, chirp or noise")
        .choices({"constant", "step", "sine", "chirp", "noise"});
    spec.param(amplitude_, "amplitude", 1.0, "amplitude (noise: standard deviation)").runtime();
    spec.param(offset_, "offset", 0.0, "added to every sample").runtime();
    spec.param(frequency_, "frequency", 1.0, "sine frequency, chirp start frequency").unit("Hz").range(0, 1e6).runtime();
    spec.param(frequency_end_, "frequency_end", 10.0, "chirp end frequency").unit("Hz").range(0, 1e6);
    spec.param(phase_, "phase", 0.0, "sine phase").unit("rad");
    spec.param(step_time_, "step_time", 1.0, "time of the step").unit("s").min(0);
    spec.param(step_duration_, "step_duration", -1.0, "how long the step lasts before returning to the offset (negative: for ever)")
        .unit("s");
    spec.param(rate_, "rate", 1000.0, "sample rate").unit("Hz").range(1e-3, 1e8);
    spec.param(start_, "start", 0.0, "time of the first sample").unit("s").min(0);
    spec.param(stop_, "stop", -1.0, "time after which no samples are made (negative: never)").unit("s");
  }

  void configure(ConfigureContext&) override { noise_.seed(0); }

  void process(Context& ctx) override {
    if (!seeded_) {
      noise_.seed(ctx.seed());
      seeded_ = true;
    }
    const Time start = seconds_to_time(start_);
    const Time t = start + static_cast<Time>(std::llround(static_cast<double>(k_) * 1e9 / rate_));
    if (stop_ >= 0 && t > seconds_to_time(stop_)) return;  // start after stop: no samples at all
    if (t > ctx.now()) {  // first wake-up at 0, first sample later
      ctx.wake_at(t);
      return;
    }
    ctx.publish(out_, t, Scalar{value_at(t, ctx)});
    ++k_;
    const Time next = start + static_cast<Time>(std::llround(static_cast<double>(k_) * 1e9 / rate_));
    if (next <= ctx.end_time() && (stop_ < 0 || next <= seconds_to_time(stop_))) ctx.wake_at(next);
  }

 private:
  double value_at(Time t, const Context& ctx) {
    const double s = time_to_seconds(t);
    const double two_pi = 2.0 * std::numbers::pi;
    const std::string& shape = shape_.get();
    if (shape == "constant") return offset_ + amplitude_;
    if (shape == "step") {
      const bool after_start = t >= seconds_to_time(step_time_);
      const bool before_end = step_duration_ < 0 || t < seconds_to_time(step_time_ + step_duration_);
      return offset_ + (after_start && before_end ? amplitude_.get() : 0.0);
    }
    if (shape == "sine") return offset_ + amplitude_ * std::sin(two_pi * frequency_ * s + phase_);
    if (shape == "chirp") {
      const double total = std::max(time_to_seconds(ctx.end_time()), 1e-9);
      return offset_ + amplitude_ * std::sin(two_pi * (frequency_ * s + (frequency_end_ - frequency_) * s * s / (2 * total)));
    }
    return offset_ + amplitude_ * gauss_(noise_);
  }

  OutputPort out_;
  Param<std::string> shape_;
  Param<double> amplitude_, offset_, frequency_, frequency_end_, phase_, step_time_, step_duration_, rate_, start_, stop_;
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
