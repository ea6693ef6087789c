// signal.moving_average: mean of the last `window` samples (thesis section 4.1.1, Table 4.1,
// Appendix C; tipcast/signal/smoothing.hpp).
//
//   in (scalar | vector3) --> [signal.moving_average] --> out (same type)
//
// Parameters: type (scalar | vector3), window (samples, default 50: the thesis's "50 data
// points"), point (causal: stamped at the newest sample, the mean then lags by (window - 1) / 2
// samples; centred: stamped at the middle sample, where the mean is the centred average MATLAB's
// smooth(x, window, 'moving') gives). Running sum, re-summed every window samples.
#include "window_filter_node.hpp"

namespace tipcast::signal {

namespace {

struct MovingAverageFilter {
  MovingAverage avg;
  bool push(double x) { return avg.push(x); }
  double value() const { return avg.value(); }
};

using MovingAverageParams = WindowFilterParams<50, 1>;

class MovingAverageNode final : public WindowFilterNode<MovingAverageNode, MovingAverageFilter, MovingAverageParams> {
 public:
  using Filter = MovingAverageFilter;
  static constexpr const char* kParamGroup = "moving average";
  std::unique_ptr<Filter> make(std::size_t window, EvalPoint) { return std::make_unique<Filter>(Filter{MovingAverage(window)}); }
};

}  // namespace

KindDescriptor moving_average_kind() {
  return kind<MovingAverageNode>("signal.moving_average", "mean of the last N samples (causal or centred stamps)");
}

}  // namespace tipcast::signal
