// signal.lowess: locally weighted linear regression (Cleveland's Lowess) over a sliding
// window, optionally robust (thesis section 4.1.1, Table 4.1, Appendix C;
// tipcast/signal/smoothing.hpp).
//
//   in (scalar | vector3) --> [signal.lowess] --> out (same type)
//
// Parameters: type (scalar | vector3), window (span in samples, default 50), point (causal:
// the local line's value at the newest sample; centred: at the middle sample, stamped with its
// time), robust_iterations (0: plain Lowess, a fixed FIR filter computed once; n > 0: n
// bisquare re-weightings by the residuals from the window's local line, MATLAB's 'rlowess'
// uses 5, costing O(window) per iteration and sample). Windowed for streaming: each output
// uses the last `window` samples only.
#include "window_filter_node.hpp"

namespace tipcast::signal {

namespace {

struct LowessFilter {
  WindowFir fir;                        // plain Lowess
  SampleWindow ring{1};                 // robust Lowess: the window's samples
  std::vector<double> samples, scratch;
  int iterations = 0;
  EvalPoint point = EvalPoint::causal;

  bool push(double x) {
    if (iterations == 0) return fir.push(x);
    ring.push(x);
    return ring.full();
  }
  double value() {
    if (iterations == 0) return fir.value();
    samples.resize(ring.size());
    for (std::size_t i = 0; i < ring.size(); ++i) samples[i] = ring[i];
    return robust_lowess(samples, point, iterations, scratch);
  }
};

struct LowessParams {
  WindowFilterParams<50, 2> common;
  std::int64_t robust_iterations = 0;

  static void describe(FieldList<LowessParams>& f) {
    f.fields_of(&LowessParams::common);
    f.field(&LowessParams::robust_iterations, "robust_iterations", "bisquare re-weightings (0: plain Lowess; MATLAB rlowess: 5)")
        .range(0, 20);
  }
};

class LowessNode final : public WindowFilterNode<LowessNode, LowessFilter, LowessParams> {
 public:
  using Filter = LowessFilter;
  static constexpr const char* kParamGroup = "Lowess filter";
  std::unique_ptr<Filter> make(std::size_t window, EvalPoint point) {
    auto f = std::make_unique<Filter>();
    f->iterations = static_cast<int>(params().robust_iterations);
    f->point = point;
    if (f->iterations == 0) {
      f->fir = WindowFir(lowess_coefficients(window, point));
    } else {
      f->ring = SampleWindow(window);
    }
    return f;
  }
};

}  // namespace

KindDescriptor lowess_kind() {
  return kind<LowessNode>("signal.lowess", "windowed Lowess smoothing (local linear regression, optional robust)");
}

}  // namespace tipcast::signal
