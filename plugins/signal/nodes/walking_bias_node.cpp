// signal.walking_bias: removes the accelerometer's walking bias where the acceleration is
// zero or constant, by the windowed standard-deviation rule of thesis section 3.1.6
// (Fig. 3.5) and Appendix D.9 (tipcast/signal/walking_bias.hpp for the rule and where this
// follows the text rather than D.9's code).
//
//   in (scalar | vector3, m/s^2) --> [signal.walking_bias] --> out (same type)
//
// Parameters: type (scalar | vector3: each axis decided alone), window (samples whose standard
// deviation decides, default 500 as D.9; section 3.1.6 says 300), step (samples per decision,
// default 25), std_threshold (m/s^2, default 0.045 as D.9; 3.1.6 says 0.1), mean_threshold
// (m/s^2, default 1: a quiet window with |mean| below it is zero acceleration and is set to 0,
// above it constant acceleration and is set to the window's mean).
// Samples leave in blocks of `step`, each with its own time stamp (so up to step - 1 samples
// late); the window must be filled once before anything is replaced. Use it after a
// low-pass: on raw 11 kHz samples (noise about 0.5 m/s^2 sd) no window is ever quiet.
// Samples that are not finite or not later than the previous one are dropped and counted.
#include <deque>

#include "kinds.hpp"
#include "tipcast/signal/walking_bias.hpp"

namespace tipcast::signal {

namespace {

/// The stream type; each axis is decided alone.
struct WalkingBiasStream {
  std::string type = "scalar";

  static void describe(FieldList<WalkingBiasStream>& f) {
    f.field(&WalkingBiasStream::type, "type", "stream type (vector3: each axis decided alone)").choices(Channels::names());
  }
};

class WalkingBiasNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.params(stream_, "stream");
    spec.params(params_, "walking-bias remover");
    in_ = spec.input("in", MessageType::scalar).describe("acceleration, m/s^2 (low-pass filtered)");
  }

  void configure(ConfigureContext& ctx) override {
    channels_.type = Channels::parse(stream_.type);
    ctx.set_input_type(in_, channels_.type);
    out_ = ctx.add_output("out", channels_.type);
    for (auto& r : removers_) r = WalkingBiasRemover(params_);  // validate(): step <= window
    times_.clear();
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    std::array<double, 3> v{};
    const int n = channels_.count();
    if (!channels_.read(m, v) || !gate_.accept(ctx, m.t, v, n)) return;
    times_.push_back(m.t);
    bool done = false;
    for (int i = 0; i < n; ++i) done = removers_[i].push(v[i], blocks_[i]);
    if (!done) return;
    for (std::size_t k = 0; k < times_.size(); ++k) {
      std::array<double, 3> out{};
      for (int i = 0; i < n; ++i) out[i] = blocks_[i][k];
      ctx.publish(out_, times_[k], channels_.make(out));
    }
    times_.clear();
  }

 private:
  InputPort in_;
  OutputPort out_;
  WalkingBiasStream stream_;
  WalkingBiasParams params_;
  Channels channels_;
  SampleGate gate_;
  std::array<WalkingBiasRemover, 3> removers_;
  std::array<std::vector<double>, 3> blocks_;
  std::vector<Time> times_;
};

}  // namespace

KindDescriptor walking_bias_kind() {
  return kind<WalkingBiasNode>("signal.walking_bias",
                               "walking-bias remover: windowed standard-deviation rule (section 3.1.6, D.9)");
}

}  // namespace tipcast::signal
