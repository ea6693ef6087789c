// signal.savitzky_golay: least-squares polynomial smoothing over a sliding window (Savitzky
// and Golay 1964; thesis section 4.1.1, Table 4.1, Appendix C; tipcast/signal/smoothing.hpp).
//
//   in (scalar | vector3) --> [signal.savitzky_golay] --> out (same type)
//
// Parameters: type (scalar | vector3), window (samples, default 51), order (polynomial order,
// default 2, below window), point: causal (the fit's value at the newest sample: no delay,
// stamped with that sample's time, noisier) or centred (the fit's value at the middle sample,
// stamped with the middle sample's time, (window - 1) / 2 samples back: the classic
// symmetric filter, e.g. 5 points, order 2: (-3, 12, 17, 12, -3) / 35). The window's
// polynomial fit is a fixed FIR filter; its coefficients are computed once at configure.
#include "window_filter_node.hpp"

namespace tipcast::signal {

namespace {

struct SgFilter {
  WindowFir fir;
  bool push(double x) { return fir.push(x); }
  double value() const { return fir.value(); }
};

class SavitzkyGolayNode final : public WindowFilterNode<SavitzkyGolayNode, SgFilter> {
 public:
  using Filter = SgFilter;
  static constexpr std::int64_t kDefaultWindow = 51, kMinWindow = 1;
  void declare(NodeSpec& spec) { spec.param(order_, "order", 2, "polynomial order (below window)").range(0, 20); }
  std::unique_ptr<Filter> make(std::size_t window, EvalPoint point) {
    if (static_cast<std::size_t>(order_.get()) >= window)
      throw ConfigError("order must be below window", "order");
    return std::make_unique<Filter>(Filter{WindowFir(savitzky_golay_coefficients(window, static_cast<int>(order_.get()), point))});
  }

 private:
  Param<std::int64_t> order_;
};

}  // namespace

KindDescriptor savitzky_golay_kind() {
  return kind<SavitzkyGolayNode>("signal.savitzky_golay",
                                 "Savitzky-Golay polynomial smoothing (causal, or centred with the delay in the stamps)");
}

}  // namespace tipcast::signal
