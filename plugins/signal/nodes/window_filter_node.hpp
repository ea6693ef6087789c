// What signal.moving_average, signal.savitzky_golay and signal.lowess share: a windowed
// filter per channel (one for scalar, three for vector3), the `type`, `window` and `point`
// parameters (WindowFilterParams), and the time stamps of a centred output.
//
//   in (scalar | vector3) --> [filter] --> out (same type)
//
// point: causal   the output at each input is the filter's value at the newest sample,
//                 stamped with that sample's t;
//        centred  its value at the window's middle sample, stamped with the middle sample's
//                 own t, (window - 1) / 2 samples back: the filter's delay is in the stamps.
// Nothing is published until the window is full (window - 1 samples of start-up). Samples
// that are not finite or not later than the previous one are dropped and counted.
#pragma once

#include <deque>
#include <memory>

#include "kinds.hpp"
#include "tipcast/signal/smoothing.hpp"

namespace tipcast::signal {

/// The parameters every window filter has: `type`, `window` and `point`. The filter picks
/// its default window and the shortest window it can work with.
template <std::int64_t DefaultWindow, std::int64_t MinWindow>
struct WindowFilterParams {
  StreamTypeParams stream;
  std::int64_t window = DefaultWindow;
  std::string point = "causal";

  static void describe(FieldList<WindowFilterParams>& f) {
    f.fields_of(&WindowFilterParams::stream);
    f.field(&WindowFilterParams::window, "window", "samples in the window").range(MinWindow, 100000);
    f.field(&WindowFilterParams::point, "point",
            "where in the window the output is taken: causal (newest sample) or centred (middle sample, stamped with its time)")
        .choices({"causal", "centred"});
  }
};

/// Derived::make(window, point) builds a Filter, which has push(x) -> bool (window full)
/// and value() -> double. Params is the node's described struct: a WindowFilterParams, or a
/// struct holding one as `common` next to the filter's own fields (declared after them).
template <class Derived, class Filter, class Params>
class WindowFilterNode : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.params(params_, Derived::kParamGroup);
    in_ = spec.input("in", MessageType::scalar).describe("signal to smooth");
  }

  void configure(ConfigureContext& ctx) override {
    const auto& common = common_params();
    channels_.type = Channels::parse(common.stream.type);
    ctx.set_input_type(in_, channels_.type);
    out_ = ctx.add_output("out", channels_.type);
    point_enum_ = common.point == "centred" ? EvalPoint::centred : EvalPoint::causal;
    const auto w = static_cast<std::size_t>(common.window);
    delay_ = eval_delay(w, point_enum_);
    try {
      for (int i = 0; i < channels_.count(); ++i) filters_[i] = static_cast<Derived*>(this)->make(w, point_enum_);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what(), "window");
    }
    times_.clear();
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    std::array<double, 3> v{};
    const int n = channels_.count();
    if (!channels_.read(m, v) || !gate_.accept(ctx, m.t, v, n)) return;
    times_.push_back(m.t);
    if (times_.size() > delay_ + 1) times_.pop_front();
    bool ready = true;
    std::array<double, 3> out{};
    for (int i = 0; i < n; ++i) {
      ready = filters_[i]->push(v[i]) && ready;
      if (ready) out[i] = filters_[i]->value();
    }
    if (ready) ctx.publish(out_, times_.front(), channels_.make(out));
  }

 protected:
  EvalPoint point() const { return point_enum_; }
  const Params& params() const { return params_; }

 private:
  const auto& common_params() const {
    if constexpr (requires { params_.common; }) {
      return params_.common;
    } else {
      return params_;
    }
  }

  InputPort in_;
  OutputPort out_;
  Params params_;
  Channels channels_;
  SampleGate gate_;
  EvalPoint point_enum_ = EvalPoint::causal;
  std::size_t delay_ = 0;
  std::deque<Time> times_;  ///< the last delay + 1 input times
  std::array<std::unique_ptr<Filter>, 3> filters_;
};

}  // namespace tipcast::signal
