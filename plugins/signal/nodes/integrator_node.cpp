// signal.integrator: numerical integration of a scalar stream on its own time stamps, by the
// rectangular, trapezoidal or Simpson rule (thesis eq. 3.4-3.6), with an optional leak
// (tipcast/signal/integrator.hpp, which says where eq. 3.6 is wrong and what is done instead).
//
//   in    (scalar) --+
//                    +--> [signal.integrator] --> out (scalar: the integral of in since the
//   reset (scalar) --+     (optional)                   start or the last reset, at in's times)
//
// Parameters: rule (rectangular | trapezoidal | simpson, default trapezoidal as the thesis
// chose), leak (time constant tau, s; 0 = none: the integral decays by exp(-h / tau) per step,
// a high-pass bounding drift), initial (value at the first sample).
// A message on `reset` restarts the integral at its value from the next `in` sample on.
// Simpson publishes its first four outputs together when the fourth sample arrives.
// Samples that are not finite or not later than the previous one are dropped and counted.
#include "kinds.hpp"
#include "tipcast/signal/integrator.hpp"

namespace tipcast::signal {

namespace {

class IntegratorNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::scalar).describe("signal to integrate");
    reset_in_ = spec.input("reset", MessageType::scalar).optional().describe("restart the integral at this value");
    out_ = spec.output("out", MessageType::scalar, "integral of in since the start or the last reset");
    spec.params(params_, "integrator");
  }

  void configure(ConfigureContext&) override { integrator_ = Integrator(params_); }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (ctx.is(reset_in_)) {
      const double y0 = m.as<Scalar>().value;
      if (!std::isfinite(y0)) {
        ctx.count_drop();
        return;
      }
      integrator_.reset(y0);
      return;
    }
    const double x = m.as<Scalar>().value;
    if (!gate_.accept(ctx, m.t, x)) return;
    out_buffer_.clear();
    integrator_.push(time_to_seconds(m.t), x, out_buffer_);
    // Output times are input times, exactly: take them from the recent input stamps.
    recent_.push_back(m.t);
    if (recent_.size() > 4) recent_.erase(recent_.begin());
    const std::size_t k = out_buffer_.size();
    for (std::size_t i = 0; i < k; ++i) ctx.publish(out_, recent_[recent_.size() - k + i], Scalar{out_buffer_[i].y});
  }

 private:
  InputPort in_, reset_in_;
  OutputPort out_;
  IntegratorParams params_;
  Integrator integrator_;
  SampleGate gate_;
  std::vector<Integrator::Output> out_buffer_;
  std::vector<Time> recent_;
};

}  // namespace

KindDescriptor integrator_kind() {
  return kind<IntegratorNode>("signal.integrator", "rectangular, trapezoidal or Simpson integration (eq. 3.4-3.6), leak, reset");
}

}  // namespace tipcast::signal
