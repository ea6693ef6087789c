// Identification of a rig from recorded time series (`tipcast identify rig`, docs/cli.md):
// the beam's first mode and forcing gain (eq. 3.128), the platform's response to voltage
// in each direction, the camera's delay and the accelerometer's bias. Pure functions on
// time series; reading a recording is the caller's job (cli/cmd_identify.cpp).
//
// Platform (first-order motor model with Coulomb friction, as predict.modal's):
//   v' = (K_d u - v) / tau_d - c_d sgn v,   c_d = K_d db_d / tau_d          (moving)
//   v  = 0 while |u| <= db_d (d the direction u pushes)                     (stuck)
// d = forward while v > 0 (or, at rest, u > 0), backward while v < 0; the steady speed is
// K_d (|u| - db_d) sgn u. Fitted by Levenberg-Marquardt: the model is advanced exactly over
// each voltage sample (u held) from the measured voltage and compared with the measured
// speed, decimated to `residual_step`. A direction the data never drives is reported as not
// determined. c_d, the deceleration Coulomb friction gives while moving, is derived.
//
// Beam (eq. 3.128, first mode):  w'' + 2 zeta omega w' + omega^2 w = g a,  a = platform
// acceleration. It is simulated from the platform's velocity (never differentiated twice):
// with p = w' - g v,  w' = p + g v,  p' = -omega^2 w - 2 zeta omega (p + g v), from rest,
// and fitted with an offset to the camera's deflections at their capture times: a grid over
// omega and zeta (g and the offset by linear least squares, the response being linear in
// g), then Levenberg-Marquardt on all four. The payload D.12's table gives for omega
// (payload_from_d12) is the payload the fit implies.
//
// Standard errors: s^2 (J^T J)^-1 at the solution, s^2 = RSS / (n - p), times
// (1 + rho) / (1 - rho) for the residuals' lag-one autocorrelation rho (model error is smooth
// in time: an AR(1) correction of the effective sample count). Residuals of equal variance are
// still assumed, and a systematic model error (a missing mode) is not a random one: they are
// the data's precision, not the model's accuracy.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace tipcast::models {

/// A fitted quantity with its one-sigma standard error; `ok` false with `error` saying why
/// when the data could not determine it.
struct Estimate {
  double value = 0.0;
  double std_error = 0.0;
  bool ok = false;
  std::string error;
};

/// Speed of a position series by a central difference over +-half_window samples (a
/// one-sided one at the ends): positions p on times t (strictly increasing).
std::vector<double> central_difference(std::span<const double> t, std::span<const double> p, std::size_t half_window);

struct PlatformDirection {
  Estimate gain;           ///< K, m/s per V above the dead band
  Estimate time_constant;  ///< tau, s
  Estimate dead_band;      ///< db, V
  Estimate coulomb;        ///< c = K db / tau, m/s^2 (opposes motion)
  std::size_t moving_samples = 0;  ///< residual samples moving this way
};

struct PlatformFitOptions {
  double residual_step = 0.01;   ///< s between compared speed samples
  double moving_speed = 0.005;   ///< m/s above which the platform counts as moving
  std::size_t min_moving = 50;   ///< residual samples moving a way for that way to be fitted
  int max_evaluations = 2000;
};

struct PlatformFit {
  PlatformDirection forward, backward;
  double residual_rms = 0.0;  ///< m/s
  std::size_t samples = 0;
  bool ok = false;
  std::string error;
};

/// Platform model above from voltage u (held between samples) and measured speed v, both
/// on the times t (strictly increasing, at least 2 s of data).
PlatformFit fit_platform(std::span<const double> t, std::span<const double> u, std::span<const double> v,
                         const PlatformFitOptions& options = {});

/// The platform model's speed for voltage u on times t from rest (for tests and checks):
/// gain, time constant and dead band forward, then backward.
std::vector<double> simulate_platform(std::span<const double> t, std::span<const double> u, const double (&forward)[3],
                                      const double (&backward)[3]);

struct BeamFitOptions {
  double min_frequency_hz = 0.5, max_frequency_hz = 8.0;  ///< band searched
  int max_evaluations = 400;
};

struct BeamFit {
  Estimate omega;         ///< rad/s, undamped
  Estimate zeta;          ///< damping ratio
  Estimate forcing_gain;  ///< g
  Estimate offset;        ///< m, camera deflection at rest
  double residual_rms = 0.0;  ///< m
  double r_squared = 0.0;
  std::size_t samples = 0;
  bool ok = false;
  std::string error;
};

/// Beam model above: platform velocity v on the uniform-enough times t (the input, held
/// linearly between samples) and the camera deflections w_cam at their capture times t_cam
/// (inside [t.front(), t.back()]).
BeamFit fit_beam(std::span<const double> t, std::span<const double> v, std::span<const double> t_cam,
                 std::span<const double> w_cam, const BeamFitOptions& options = {});

/// The beam model's deflection, and its rate, on times t from the platform velocity v.
void simulate_beam(std::span<const double> t, std::span<const double> v, double omega, double zeta, double gain,
                   std::vector<double>& w, std::vector<double>* w_rate = nullptr);

/// Payload (kg) D.12's table gives for a first-mode frequency omega (rad/s, inverse of
/// d12_natural_frequency, extrapolated like it), minus the beam's kD12BeamMass; the standard
/// error from omega's. May be negative above the bare beam's frequency.
Estimate payload_from_d12(const Estimate& omega);

/// Camera delay: the mean of t_avail - t over the frames, its standard error and spread.
struct DelayEstimate {
  Estimate delay;     ///< s
  double spread = 0;  ///< s, sd of t_avail - t
  std::size_t frames = 0;
};
DelayEstimate camera_delay(std::span<const double> t, std::span<const double> t_avail);

/// Accelerometer x bias at rest: over the samples where the platform is at rest (`rest`
/// true), x = (omega^2 + k) w + 2 zeta omega w' + bias (the beam's leftover vibration seen
/// by the accelerometer, with w, w' the beam model's), fitted by linear least squares on
/// [w, w', 1]; the standard error from the means of `block` s blocks of the residual (the
/// bias walks). Needs at least 0.5 s at rest.
Estimate accel_bias_at_rest(std::span<const double> t, std::span<const double> ax, std::span<const double> w,
                            std::span<const double> w_rate, const std::vector<bool>& rest, double block = 1.0);

}  // namespace tipcast::models
