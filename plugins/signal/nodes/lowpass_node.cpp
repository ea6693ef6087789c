// signal.lowpass: causal Butterworth low-pass filter as a cascade of second-order sections,
// designed for the stream's measured sample rate (thesis section 4.1.1, Appendix D.8;
// tipcast/signal/butterworth.hpp).
//
//   in (scalar | vector3) --> [signal.lowpass] --> out (same type; each axis filtered alone)
//
// Parameters: type (scalar | vector3), order (1-20, default 2 as D.8), cutoff (Hz, default
// 22: D.8's butter(2, 5 / 1250) run on 11 kHz data cuts at 5 * 11000 / 2500 = 22 Hz),
// rate_tolerance (relative, default 0.02).
//
// Sample rate: the first `rate_samples` (16) intervals are measured and the filter designed
// for their mean rate; those first samples are held and then filtered, the filter started
// at rest at the first sample's value (settled, so a constant input such as the z axis's
// +g gives no start-up transient). From then on the mean interval of each block of
// `rate_samples` samples is compared with the design: a change by more than rate_tolerance
// re-designs the filter for the new rate (state settled at the last output), counts it in
// `rate_changes`, and publishes an event on runtime/events. Samples that are not finite or
// not later than the previous one are dropped and counted. Output t is the input's t.
#include <numeric>

#include "kinds.hpp"
#include "tipcast/signal/butterworth.hpp"

namespace tipcast::signal {

namespace {

/// How the node measures its input's sample rate (the filter is designed for it).
struct LowpassRateParams {
  std::int64_t rate_samples = 16;
  double rate_tolerance = 0.02;

  static void describe(FieldList<LowpassRateParams>& f) {
    f.field(&LowpassRateParams::rate_samples, "rate_samples", "intervals averaged to measure the sample rate").range(1, 1e6);
    f.field(&LowpassRateParams::rate_tolerance, "rate_tolerance", "relative rate change that re-designs the filter")
        .range(1e-6, 10);
  }
};

class LowpassNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.params(stream_, "stream");
    spec.params(design_, "Butterworth low-pass");
    spec.params(rate_, "sample-rate measurement");
    in_ = spec.input("in", MessageType::scalar).describe("signal to filter");
  }

  void configure(ConfigureContext& ctx) override {
    channels_.type = Channels::parse(stream_.type);
    ctx.set_input_type(in_, channels_.type);
    out_ = ctx.add_output("out", channels_.type);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    std::array<double, 3> v{};
    const int n = channels_.count();
    if (!channels_.read(m, v) || !gate_.accept(ctx, m.t, v, n)) return;
    const auto block = static_cast<std::size_t>(rate_.rate_samples);
    if (!designed_) {
      held_.push_back({m.t, v});
      if (held_.size() <= block) return;
      design(ctx, time_to_seconds(held_.back().t - held_.front().t) / static_cast<double>(block), held_.front().v);
      for (const auto& h : held_) emit(ctx, h.t, h.v);
      held_.clear();
      block_start_ = m.t;
      block_count_ = 0;
      return;
    }
    if (++block_count_ == block) {
      const double dt = time_to_seconds(m.t - block_start_) / static_cast<double>(block);
      const double rate = 1.0 / dt;
      if (std::fabs(rate - design_rate_) > rate_.rate_tolerance * design_rate_) {
        const double old = design_rate_;
        design(ctx, dt, last_out_);
        ++rate_changes_;
        ctx.event(std::string("sample rate changed from ")
                      .append(std::to_string(old))
                      .append(" Hz to ")
                      .append(std::to_string(design_rate_))
                      .append(" Hz: low-pass re-designed"));
      }
      block_start_ = m.t;
      block_count_ = 0;
    }
    emit(ctx, m.t, v);
  }

  /// Rate re-designs so far (for tests and the docs).
  std::uint64_t rate_changes() const { return rate_changes_; }

 private:
  struct Held {
    Time t;
    std::array<double, 3> v;
  };

  void design(Context& ctx, double dt, const std::array<double, 3>& settle_at) {
    design_rate_ = 1.0 / dt;
    std::vector<Biquad> sos;
    try {
      sos = design_butterworth_lowpass(design_, design_rate_);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string(e.what()).append(" (measured from the input's time stamps)"));
    }
    for (int i = 0; i < channels_.count(); ++i) {
      filters_[i] = SosFilter(sos);
      filters_[i].settle(settle_at[i]);
    }
    designed_ = true;
    (void)ctx;
  }

  void emit(Context& ctx, Time t, const std::array<double, 3>& v) {
    for (int i = 0; i < channels_.count(); ++i) last_out_[i] = filters_[i].step(v[i]);
    ctx.publish(out_, t, channels_.make(last_out_));
  }

  InputPort in_;
  OutputPort out_;
  StreamTypeParams stream_;
  ButterworthParams design_;
  LowpassRateParams rate_;
  Channels channels_;
  SampleGate gate_;
  std::array<SosFilter, 3> filters_;
  std::array<double, 3> last_out_{};
  std::vector<Held> held_;
  bool designed_ = false;
  double design_rate_ = 0.0;  ///< Hz, the rate the filter is designed for
  Time block_start_ = 0;
  std::size_t block_count_ = 0;
  std::uint64_t rate_changes_ = 0;
};

}  // namespace

KindDescriptor lowpass_kind() {
  return kind<LowpassNode>("signal.lowpass",
                           "Butterworth low-pass (second-order sections) designed for the measured sample rate");
}

}  // namespace tipcast::signal
