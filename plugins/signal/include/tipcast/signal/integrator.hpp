// Numerical integration of a sampled signal (thesis section 3.1.1, eq. 3.4-3.6), streaming,
// on the samples' own times (h_n = t_n - t_(n-1); with uniform sampling h = 1 / f_s as in
// the thesis).
//
//   rectangular  y_n = y_(n-1) + h_n x_n                                     (eq. 3.4)
//                exact for constant x
//   trapezoidal  y_n = y_(n-1) + h_n (x_(n-1) + x_n) / 2                     (eq. 3.5)
//                exact for x linear in t
//   simpson      y_n = y_(n-2) + Simpson's rule over [t_(n-2), t_n]
//                     = y_(n-2) + (h1 + h2)/6 [(2 - h2/h1) x_(n-2) + (h1 + h2)^2/(h1 h2) x_(n-1)
//                                              + (2 - h1/h2) x_n]
//                (h1 = h_(n-1), h2 = h_n; with h1 = h2 = h: y_(n-2) + h/3 (x_(n-2) + 4 x_(n-1) + x_n))
//                exact for cubic x when the sampling is uniform (quadratic x otherwise).
//
// Equation 3.6 as printed, y_n = y_(n-1) + (x_(n-1) + 4 x_n + x_(n+1)) / (6 f_s), adds half of
// Simpson's two-interval area at every step: it is exact only for linear x (and then the
// integral over [t_0 - h/2, t_n + h/2], not [t_0, t_n]), and it needs a future sample. What
// the text means is Simpson's rule, so this is the classic Simpson integrator above: causal,
// two interleaved chains (even and odd n). The odd chain is started with the exact integral
// over [t_0, t_1] of the cubic through the first four samples, so y_1, y_2 and y_3 are
// published when x_3 arrives (a start-up delay of three samples, none after that).
//
// Leak (optional): with time constant tau > 0 the accumulated value decays by exp(-h / tau)
// per step before the increment is added (a first-order high-pass on the output: it bounds
// the drift a bias would cause, at the price of attenuating motions slower than 1 / (2 pi tau)).
// reset(y0) restarts the integral at y0 from the next sample on.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tipcast/sdk/params.hpp"

namespace tipcast::signal {

enum class IntegrationRule { rectangular, trapezoidal, simpson };

std::optional<IntegrationRule> integration_rule_from_name(std::string_view name);

/// An integrator's rule, leak and start value, as the signal.integrator node takes them.
struct IntegratorParams {
  std::string rule = "trapezoidal";  ///< rectangular, trapezoidal or simpson (the thesis's choice: trapezoidal)
  double leak = 0.0;                 ///< s, leak time constant tau (0: no leak)
  double initial = 0.0;              ///< the integral at the first sample

  static void describe(FieldList<IntegratorParams>& f) {
    f.field(&IntegratorParams::rule, "rule", "eq. 3.4 rectangular, eq. 3.5 trapezoidal, Simpson's rule (eq. 3.6)")
        .choices({"rectangular", "trapezoidal", "simpson"});
    f.field(&IntegratorParams::leak, "leak", "leak time constant (0: no leak)").unit("s").min(0);
    f.field(&IntegratorParams::initial, "initial", "value of the integral at the first sample");
  }
};

class Integrator {
 public:
  struct Output {
    double t;  ///< the sample's time, s
    double y;  ///< the integral from the first sample (or the reset) to t
  };

  explicit Integrator(IntegrationRule rule = IntegrationRule::trapezoidal, double leak_tau = 0.0)
      : rule_(rule), leak_tau_(leak_tau) {}
  /// Checks `p` (std::invalid_argument "field: why") and starts the integral at p.initial.
  explicit Integrator(const IntegratorParams& p);

  /// Adds sample (t, x), t strictly increasing (the caller checks); appends the outputs
  /// that became known (one, except during Simpson's start-up: zero, then four at once).
  void push(double t, double x, std::vector<Output>& out);
  /// The integral restarts at y0 with the next sample (which becomes its first point).
  void reset(double y0 = 0.0);
  IntegrationRule rule() const { return rule_; }
  /// The latest integral (0 before the first sample).
  double value() const { return last_y_; }

 private:
  double decay(double h) const;
  IntegrationRule rule_;
  double leak_tau_;
  double y0_ = 0.0;
  std::int64_t n_ = 0;  ///< samples since the start or reset
  std::array<double, 4> t_{}, x_{};  ///< start-up samples, then the last three
  double y_prev_ = 0, y_prev2_ = 0;  ///< y_(n-1), y_(n-2)
  double last_y_ = 0.0;
};

}  // namespace tipcast::signal
