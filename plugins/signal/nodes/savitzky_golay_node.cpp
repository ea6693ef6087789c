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

struct SavitzkyGolayParams {
  WindowFilterParams<51, 1> common;
  std::int64_t order = 2;

  static void describe(FieldList<SavitzkyGolayParams>& f) {
    f.fields_of(&SavitzkyGolayParams::common);
    f.field(&SavitzkyGolayParams::order, "order", "polynomial order (below window)").range(0, 20);
  }
  /// A polynomial of order p needs more than p samples to be fitted by least squares.
  std::optional<FieldProblem> validate() const {
    if (order >= common.window) return FieldProblem{"order", "must be below window"};
    return std::nullopt;
  }
};

class SavitzkyGolayNode final : public WindowFilterNode<SavitzkyGolayNode, SgFilter, SavitzkyGolayParams> {
 public:
  using Filter = SgFilter;
  static constexpr const char* kParamGroup = "Savitzky-Golay filter";
  std::unique_ptr<Filter> make(std::size_t window, EvalPoint point) {
    return std::make_unique<Filter>(Filter{WindowFir(savitzky_golay_coefficients(window, static_cast<int>(params().order), point))});
  }
};

}  // namespace

KindDescriptor savitzky_golay_kind() {
  return kind<SavitzkyGolayNode>("signal.savitzky_golay",
                                 "Savitzky-Golay polynomial smoothing (causal, or centred with the delay in the stamps)");
}

}  // namespace tipcast::signal
