// What signal.moving_average, signal.savitzky_golay and signal.lowess share: a windowed
// filter per channel (one for scalar, three for vector3), the `type`, `window` and `point`
// parameters, and the time stamps of a centred output.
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

/// Derived::make(window, point) builds a Filter, which has push(x) -> bool (window full)
/// and value() -> double; Derived::declare(spec) adds its own parameters.
template <class Derived, class Filter>
class WindowFilterNode : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.param(type_, "type", "scalar", "stream type (vector3: each axis filtered)").choices(Channels::names());
    spec.param(window_, "window", Derived::kDefaultWindow, "samples in the window").range(Derived::kMinWindow, 100000);
    spec.param(point_, "point", "causal", "where in the window the output is taken: causal (newest sample) or "
                                          "centred (middle sample, stamped with its time)")
        .choices({"causal", "centred"});
    in_ = spec.input("in", MessageType::scalar).describe("signal to smooth");
    static_cast<Derived*>(this)->declare(spec);
  }

  void configure(ConfigureContext& ctx) override {
    channels_.type = Channels::parse(type_.get());
    ctx.set_input_type(in_, channels_.type);
    out_ = ctx.add_output("out", channels_.type);
    point_enum_ = point_.get() == "centred" ? EvalPoint::centred : EvalPoint::causal;
    const auto w = static_cast<std::size_t>(window_.get());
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

 private:
  InputPort in_;
  OutputPort out_;
  Param<std::string> type_, point_;
  Param<std::int64_t> window_;
  Channels channels_;
  SampleGate gate_;
  EvalPoint point_enum_ = EvalPoint::causal;
  std::size_t delay_ = 0;
  std::deque<Time> times_;  ///< the last delay + 1 input times
  std::array<std::unique_ptr<Filter>, 3> filters_;
};

}  // namespace tipcast::signal
