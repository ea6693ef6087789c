// Butterworth low-pass filters as cascades of second-order sections (thesis section 4.1.1,
// Appendix D.8).
//
// design_butterworth_lowpass(order, cutoff, rate) is the digital filter MATLAB's
// butter(order, cutoff / (rate / 2)) designs: the analogue Butterworth prototype, its cut-off
// pre-warped to 2 rate tan(pi cutoff / rate), mapped by the bilinear transform. It is
// returned as floor(order / 2) second-order sections (one per conjugate pole pair, Q_k =
// 1 / (2 sin((2k - 1) pi / (2 order)))) plus one first-order section for an odd order, each
// with unit gain at DC. The magnitude response is exactly
//
//   |H(f)|^2 = 1 / (1 + (tan(pi f / rate) / tan(pi cutoff / rate))^(2 order))
//
// so the gain is 1 at DC, 1/sqrt(2) (-3.01 dB) at the cut-off and falls by 20 order dB per
// decade above it (faster towards rate / 2, where the bilinear map puts the zeros).
//
// Appendix D.8 designs its filter for Fs = 2500 Hz while the data are sampled at 11 kHz, so
// its "5 Hz" filter really cuts at 5 * 11000 / 2500 = 22 Hz. Here the rate is always the
// stream's own (the lowpass node measures it).
//
// SosFilter runs the cascade causally, sample by sample, in transposed direct form II.
#pragma once

#include <complex>
#include <vector>

#include "tipcast/sdk/params.hpp"

namespace tipcast::signal {

/// The low-pass design: order and cut-off. The defaults are Appendix D.8's filter on the
/// rig's 11 kHz data: butter(2, 5 / 1250) at 11 kHz cuts at 5 * 11000 / 2500 = 22 Hz.
struct ButterworthParams {
  int order = 2;        ///< 1 to 20
  double cutoff = 22.0;  ///< Hz, -3 dB

  static void describe(FieldList<ButterworthParams>& f) {
    f.field(&ButterworthParams::order, "order", "Butterworth order (D.8: 2)").range(1, 20);
    f.field(&ButterworthParams::cutoff, "cutoff", "-3 dB cut-off frequency").unit("Hz").range(1e-6, 1e9);
  }
};

/// y = (b0 x + b1 x^-1 + b2 x^-2) / (1 + a1 y^-1 + a2 y^-2); a first-order section has b2 = a2 = 0.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

/// Throws std::invalid_argument unless 1 <= order <= 20 and 0 < cutoff < rate / 2.
std::vector<Biquad> design_butterworth_lowpass(int order, double cutoff_hz, double rate_hz);
inline std::vector<Biquad> design_butterworth_lowpass(const ButterworthParams& p, double rate_hz) {
  return design_butterworth_lowpass(p.order, p.cutoff, rate_hz);
}

/// The cascade's complex response at frequency f (Hz) for sample rate `rate`.
std::complex<double> sos_response(const std::vector<Biquad>& sections, double f_hz, double rate_hz);

/// The analytic magnitude of the bilinear-transformed Butterworth above.
double butterworth_magnitude(int order, double cutoff_hz, double rate_hz, double f_hz);

class SosFilter {
 public:
  SosFilter() = default;
  explicit SosFilter(std::vector<Biquad> sections);
  /// Sets the state to the steady state for a constant input x (the output is then x).
  void settle(double x);
  double step(double x) {
    for (std::size_t i = 0; i < sections_.size(); ++i) {
      const Biquad& s = sections_[i];
      double* z = state_.data() + 2 * i;
      const double y = s.b0 * x + z[0];
      z[0] = s.b1 * x - s.a1 * y + z[1];
      z[1] = s.b2 * x - s.a2 * y;
      x = y;
    }
    return x;
  }
  const std::vector<Biquad>& sections() const { return sections_; }

 private:
  std::vector<Biquad> sections_;
  std::vector<double> state_;
};

}  // namespace tipcast::signal
