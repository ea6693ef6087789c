// Fitting the free vibration of the tip to a window of measured deflection, and the
// payload it implies (thesis section 5.2.1, Appendix D.12, eq. 3.75-3.80 and 3.102).
//
// The thesis reads the vibration off "the first cycle of the waveform" (section 5.2.1):
// Appendix D.12 takes the last peak of the window as the amplitude, looks the natural
// frequency up in a fixed table of total mass against frequency, fixes the damping ratio
// (D = 0.027 sqrt(k m) makes zeta = 0.0135 whatever the data), assumes zero velocity at the
// peak and projects eq. 3.75 forward. Here every quantity comes from the data: the window
// is fitted by
//
//   w(t) = offset + A exp(-zeta w_n (t - t_end)) sin(w_d (t - t_end) + phi)     (eq. 3.75)
//   w_d = w_n sqrt(1 - zeta^2)                                                   (eq. 3.78)
//
// with t_end the window's last sample, so A and phi describe the current cycle and
// predict(t) continues it. Method: the samples are resampled to a uniform grid, where a
// search over frequency (and a few decay rates) fits offset + damped sine/cosine by linear
// least squares and keeps the best three minima of the residual; each is refined by
// Levenberg-Marquardt (Eigen's MINPACK port) on the original, possibly non-uniform samples
// (at most 1000 evenly spread ones for a long window, whose winner is then polished on all
// of them); the lowest residual wins. Standard errors come from the Jacobian at the solution,
// s^2 (J^T J)^-1 with s^2 = RSS / (n - 5), propagated to w_n, zeta, A and phi; they assume
// independent noise of equal variance.
//
// The reverse dynamics of section 5.2.1 invert eq. 3.102 for the tip payload:
//   m_p = 3 E I / (L^3 w_n^2) - c_e m_b,   sd(m_p) = 2 (3 E I / (L^3 w_n^2)) sd(f) / f
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "tipcast/models/beam.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

/// Why a window could not be fitted (ok when it could).
enum class FitStatus {
  ok,
  mismatched_sizes,     ///< times and values differ in length
  too_few_samples,      ///< fewer than kMinFitSamples samples
  non_finite,           ///< a time or value is NaN or infinite
  non_increasing_time,  ///< times must increase strictly
  constant,             ///< the values do not change
  too_short,            ///< the window holds less than min_cycles of the fitted vibration
  no_oscillation,       ///< the fitted amplitude is not distinguishable from the noise
  poor_fit,             ///< R^2 below min_r2
  out_of_band,          ///< the fitted frequency is outside the allowed band
  not_converged,        ///< the refinement produced no usable solution
};

const char* to_string(FitStatus status);

/// Five parameters (offset, amplitude, phase, frequency, decay) and some degrees of freedom.
inline constexpr std::size_t kMinFitSamples = 8;

struct VibrationFitOptions {
  /// Shortest window accepted, in cycles of the fitted damped frequency.
  double min_cycles = 1.0;
  /// Smallest coefficient of determination accepted (model.vibration_fit's default).
  double min_r2 = 0.9;
  /// Amplitude over its standard error below which there is no oscillation to speak of.
  double min_amplitude_snr = 5.0;
  /// Frequency band searched and accepted, Hz; 0 means no bound of one's own. The search
  /// spans half a cycle per window up to a quarter of the mean sample rate or 127 cycles
  /// per window, whichever is lower (use a shorter window for faster vibration).
  double min_frequency_hz = 0.0;
  double max_frequency_hz = 0.0;
  /// Levenberg-Marquardt budget per starting point.
  int max_function_evaluations = 400;

  /// `min_r2`, the option model.vibration_fit exposes (the others are not parameters).
  static void describe(FieldList<VibrationFitOptions>& f) {
    f.field(&VibrationFitOptions::min_r2, "min_r2", "smallest R^2 of a fit that is published").range(0.0, 1.0);
  }
};

/// The fitted free vibration. Times are in seconds, deflections in metres.
struct VibrationFit {
  double omega_n = 0.0;       ///< undamped natural frequency w_n, rad/s
  double frequency_hz = 0.0;  ///< w_n / (2 pi)
  double omega_d = 0.0;       ///< damped frequency w_d, rad/s
  double zeta = 0.0;          ///< damping ratio; negative when the amplitude grows in the window
  double amplitude = 0.0;     ///< A >= 0, at t_end
  double phase = 0.0;         ///< phi in (-pi, pi], at t_end
  double offset = 0.0;        ///< mean position the vibration is about
  double t_start = 0.0;       ///< first sample time of the window
  double t_end = 0.0;         ///< last sample time: the time origin of A and phi

  // Standard errors (one sigma).
  double omega_n_stderr = 0.0;
  double frequency_stderr_hz = 0.0;
  double zeta_stderr = 0.0;
  double amplitude_stderr = 0.0;
  double phase_stderr = 0.0;
  double offset_stderr = 0.0;

  // Quality.
  double residual_rms = 0.0;  ///< sqrt(RSS / n), m
  double r_squared = 0.0;     ///< 1 - RSS / sum((w - mean)^2)
  double cycles = 0.0;        ///< damped cycles in the window, w_d (t_end - t_start) / (2 pi)
  std::size_t samples = 0;
  int evaluations = 0;  ///< model evaluations spent in the refinement

  /// zeta w_n, 1/s.
  double decay_rate() const { return zeta * omega_n; }
  /// The fitted free response at time t (any t; extrapolates beyond the window).
  double predict(double t) const;
  /// Its time derivative, m/s.
  double predict_rate(double t) const;
};

/// A fit or the reason there is none. `fit` holds the best solution found whenever the
/// refinement ran (too_short, no_oscillation, poor_fit and out_of_band keep it for
/// diagnostics); otherwise it is all zeros. Never NaN.
struct VibrationFitResult {
  FitStatus status = FitStatus::not_converged;
  std::string reason;  ///< empty when ok
  VibrationFit fit;

  bool ok() const { return status == FitStatus::ok; }
  explicit operator bool() const { return ok(); }
};

/// Fits the window (t[i], w[i]). Does not throw for bad data: the status says what is wrong.
VibrationFitResult fit_vibration(std::span<const double> t, std::span<const double> w,
                                 const VibrationFitOptions& options = {});

/// Tip payload by inverting eq. 3.102 (thesis section 5.2.1's "reverse dynamics").
struct PayloadEstimate {
  double payload = 0.0;     ///< kg, clamped to >= 0
  double unclamped = 0.0;   ///< kg, eq. 3.102 inverted (negative above the bare beam's frequency)
  double stderr_kg = 0.0;   ///< one sigma, from the frequency's standard error
  bool clamped = false;     ///< true when the unclamped payload was negative
};

/// From a natural frequency f_hz (> 0, else std::invalid_argument) and its standard
/// error. Uses the beam's E, I, L and mass; beam.payload is ignored.
PayloadEstimate estimate_payload(const BeamParams& beam, double f_hz, double f_stderr_hz = 0.0);
/// From a successful fit's w_n and its standard error.
PayloadEstimate estimate_payload(const BeamParams& beam, const VibrationFit& fit);

}  // namespace tipcast::models
