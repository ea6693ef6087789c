// Walking-bias remover: the windowed standard-deviation rule of thesis section 3.1.6
// (Fig. 3.5) and Appendix D.9 (`sortout`), streaming.
//
// D.9 slides a window of `window` samples (500) in steps of `step` (25) over a batch; where
// the window's standard deviation is below `std_threshold` (0.045 m/s^2; the text of 3.1.6
// says 300 samples and 0.1) the acceleration is taken as zero or constant: if the window's
// mean lies within +-`mean_threshold` (1 m/s^2) it is zero acceleration and the samples are
// set to 0, otherwise constant acceleration and they are set to the window's mean. Anything
// else is changing acceleration and passes unchanged.
//
// Streaming form: samples are released in blocks of `step`. When a block completes, the
// window is the last `window` samples (the block being its newest `step`); the rule applied
// to that window decides the block: 0, the window's mean, or unchanged. So each sample
// waits at most step - 1 samples (2.3 ms at 11 kHz for step 25) and keeps its own timestamp.
// Until `window` samples have been seen the blocks pass unchanged.
//
// D.9's code zeroes x(ff:kk) with ff and kk fixed at the first quiet window of a run, so
// only that first window's interior is ever zeroed however long the quiet run lasts (its
// comment and section 4.1.4's results, all errors zero at rest, say the whole run is meant);
// here every quiet block is zeroed. Its `sd > -0.045` test is always true and is dropped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "tipcast/sdk/params.hpp"

namespace tipcast::signal {

struct WalkingBiasParams {
  std::int64_t window = 500;     ///< samples whose std decides (D.9: 500; section 3.1.6: 300)
  std::int64_t step = 25;        ///< samples per decision (D.9: 25)
  double std_threshold = 0.045;  ///< m/s^2, below: zero or constant acceleration
  double mean_threshold = 1.0;   ///< m/s^2, |mean| below: zero acceleration

  static void describe(FieldList<WalkingBiasParams>& f) {
    f.field(&WalkingBiasParams::window, "window", "samples whose standard deviation decides").range(2, 1e7);
    f.field(&WalkingBiasParams::step, "step", "samples per decision (at most window)").range(1, 1e7);
    f.field(&WalkingBiasParams::std_threshold, "std_threshold",
            "standard deviation below which the acceleration is zero or constant")
        .unit("m/s^2")
        .min(0);
    f.field(&WalkingBiasParams::mean_threshold, "mean_threshold", "|mean| below which a quiet window is zero acceleration")
        .unit("m/s^2")
        .min(0);
  }
  /// A decision covers `step` samples of the window: step must not exceed window.
  std::optional<FieldProblem> validate() const {
    if (step > window) return FieldProblem{"step", "must not exceed window"};
    return std::nullopt;
  }
};

enum class BiasDecision : std::uint8_t { warming_up, changing, zero, constant };

class WalkingBiasRemover {
 public:
  explicit WalkingBiasRemover(const WalkingBiasParams& p = {});
  /// Adds a sample; when it completes a block, returns true and `block` holds the block's
  /// output values (oldest first).
  bool push(double x, std::vector<double>& block);
  BiasDecision last_decision() const { return last_; }
  const WalkingBiasParams& params() const { return p_; }

 private:
  WalkingBiasParams p_;
  std::size_t window_n_ = 0, step_n_ = 0;  ///< p_.window, p_.step
  std::deque<double> window_;
  double sum_ = 0, sum_sq_ = 0;
  std::size_t in_block_ = 0, since_resum_ = 0;
  BiasDecision last_ = BiasDecision::warming_up;
};

}  // namespace tipcast::signal
