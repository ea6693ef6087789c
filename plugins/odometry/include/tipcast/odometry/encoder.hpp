// Wheel odometry from the driving wheel's rotary encoder (thesis sections 3.3.1-3.3.5,
// 4.3, Appendix D.10).
//
// Displacement (eq. 3.12): d = 2 pi r p / n = pi D p / n, with p the counted pulses and n the
// pulses per wheel revolution (2248.8 on the thesis's motor, section 3.3.3; D.10 rounds it to
// 2249) and D the wheel diameter (65 mm; D.10's 0.2042 m per revolution).
//
// Velocity (D.10's rule, as its text describes it): when the count changes, the velocity is
// the displacement since an earlier change divided by the time between the two changes; when
// it has not changed for `zero_after` seconds (D.10: 1 s), the velocity is 0; in between, the
// last velocity is held. The earlier change is the newest one at least `window` seconds
// before the latest (0: the previous change, as D.10 does), which averages the count's
// quantisation (one count is 91 um: at 1 kHz a single count per sample would read as
// 0.09 m/s steps). D.10 itself is broken here: it compares the displacement, not its change,
// with 0, and divides by a dt it never computes when the count changes; the code follows the
// text.
//
// Counter wrap: a hardware counter of `counter_bits` bits wraps; each new count is unwrapped
// by taking its difference from the previous one modulo 2^bits as a signed number (so the
// count may change by less than half the range between two samples). 0 bits: no wrap.
//
// Quadrature decoding (D.10 uses the NI counter's X2 mode): QuadratureDecoder turns raw
// samples of the A and B channels into counts, X1 (one count per cycle: A's edges while B is
// low), X2 (both edges of A) or X4 (every edge of A and B). A leads B when turning forward.
// A sample where both channels changed is an illegal transition (the channels were sampled
// too slowly to tell the direction): it is counted and ignored.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include "tipcast/sdk/params.hpp"

namespace tipcast::odometry {

struct EncoderParams {
  double counts_per_rev = 2248.8;  ///< counts per wheel revolution (section 3.3.3)
  double wheel_diameter = 0.065;   ///< m (section 3.3.3)
  int counter_bits = 0;            ///< width of the wrapping hardware counter (0: none)
  double zero_after = 1.0;         ///< s without a change before the velocity is 0 (D.10)
  double window = 0.02;            ///< s, shortest span of a velocity estimate (0: D.10's)
  bool reverse = false;            ///< counts decrease when the platform moves forward

  static void describe(FieldList<EncoderParams>& f) {
    using P = EncoderParams;
    f.field(&P::counts_per_rev, "counts_per_rev", "counts per wheel revolution (section 3.3.3: 2248.8)").range(1e-6, 1e9);
    f.field(&P::wheel_diameter, "wheel_diameter", "driving wheel diameter (section 3.3.3: 65 mm)").unit("m").range(1e-6, 100);
    f.field(&P::counter_bits, "counter_bits", "width of a wrapping hardware counter (0: the count does not wrap)").range(0, 62);
    f.field(&P::zero_after, "zero_after", "time without a count change after which the velocity is 0 (D.10: 1 s)")
        .unit("s")
        .range(1e-6, 1e6)
        .runtime();
    f.field(&P::window, "velocity_window",
            "shortest span a velocity is measured over (0: between consecutive changes, as D.10)")
        .unit("s")
        .range(0, 1e3)
        .runtime();
    f.field(&P::reverse, "reverse", "the count decreases when the platform moves forward");
  }
  /// A one-bit counter cannot be unwrapped: it wraps at every change, so a difference
  /// modulo 2 has no sign.
  std::optional<FieldProblem> validate() const {
    if (counter_bits == 1) return FieldProblem{"counter_bits", "must be 0 or at least 2"};
    return std::nullopt;
  }
};

struct EncoderReading {
  double position = 0;  ///< m since the first count
  double velocity = 0;  ///< m/s
  std::int64_t counts = 0;  ///< unwrapped counts since the first
};

enum class EncoderError : std::uint8_t { none, out_of_order, out_of_range };

class EncoderOdometry {
 public:
  /// Checks `p` first: std::invalid_argument "field: why" (tipcast::require_valid_fields).
  explicit EncoderOdometry(const EncoderParams& p = {});
  /// One counter sample at t seconds. Returns nothing (and leaves the state) for a sample
  /// not later than the last one or outside the counter's range; `last_error()` says which.
  std::optional<EncoderReading> add(double t, std::int64_t count);
  EncoderError last_error() const { return error_; }
  /// Changes zero_after and window while running (throws std::invalid_argument as the constructor does).
  void set_velocity_timing(double zero_after, double window);
  double metres_per_count() const { return metres_per_count_; }

 private:
  EncoderParams p_;
  double metres_per_count_;
  bool started_ = false;
  double last_t_ = 0;
  std::int64_t last_raw_ = 0, unwrapped_ = 0;
  struct Change {
    double t;
    std::int64_t counts;
  };
  std::deque<Change> changes_;  ///< count changes within the window, oldest first
  double velocity_ = 0;
  EncoderError error_ = EncoderError::none;
};

enum class Decoding : std::uint8_t { x1, x2, x4 };

class QuadratureDecoder {
 public:
  explicit QuadratureDecoder(Decoding d = Decoding::x4) : decoding_(d) {}
  /// One sample of the channels (a, b: 0 or 1). Returns the count after it.
  std::int64_t add(bool a, bool b);
  std::int64_t count() const { return count_; }
  /// Samples where both channels changed at once.
  std::uint64_t illegal_transitions() const { return illegal_; }

 private:
  Decoding decoding_;
  int phase_ = -1;  ///< 0: A0 B0, 1: A1 B0, 2: A1 B1, 3: A0 B1 (forward: increasing)
  std::int64_t count_ = 0;
  std::uint64_t illegal_ = 0;
};

}  // namespace tipcast::odometry
