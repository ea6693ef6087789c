// The modal filter off its own rig (issue 19): started from D.12's frequency prior it finds a
// first mode of 1.5 Hz and of 4 Hz (a rig's beam is not the thesis's), and it predicts a
// platform driven backwards with its own reverse gain and dead band. Synthetic sensors from a
// small simulation of the same kind of rig (platform with a first-order motor and Coulomb
// friction, the beam's first mode forced by the platform's acceleration), fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tipcast/models/beam.hpp"
#include "tipcast/predict/modal_filter.hpp"

namespace {

using tipcast::predict::ModalFilter;
using tipcast::predict::ModalFilterParams;

/// A rig: platform v' = (K(u) u - v) / tau - c(u) sgn v, beam w'' + 2 zeta omega w' + omega^2 w = g a,
/// accelerometer a - w'' + tilt w + bias, camera w at 60 Hz arriving 0.1 s late, encoder p.
struct Rig {
  double omega = 16.0, zeta = 0.0135, g = 1.4, tilt = 27.9, bias = 0.05;
  double gain = 0.0518, dead_band = 0.535, gain_reverse = 0.0518, dead_band_reverse = 0.535, tau = 0.206;
  double held_from = 1e9;  ///< s: from then on the platform is blocked (a halt), the drive still on
  double retuned_from = 1e9, retuned_omega = 0.0;  ///< s, rad/s: the first mode from then on (a payload taken off)
  double w = 0.0, wd = 0.0, p = 0.0, v = 0.0, a = 0.0;

  /// Advances from t by dt with voltage u; returns the accelerometer's x (noise-free).
  double advance(double t, double dt, double u) {
    const double k = u < 0 ? gain_reverse : gain, db = u < 0 ? dead_band_reverse : dead_band;
    const double friction = k * db / tau;
    const double drive = k * u / tau;
    if (t >= retuned_from) omega = retuned_omega;
    if (t >= held_from) {
      a = -v / dt;  // stopped within the step
      v = 0.0;
    } else if (std::abs(v) < 1e-9 && std::abs(drive) <= friction) {
      a = 0.0;
      v = 0.0;
    } else {
      const double s = std::abs(v) < 1e-9 ? (drive > 0 ? 1.0 : -1.0) : (v > 0 ? 1.0 : -1.0);
      a = drive - v / tau - friction * s;
      const double v1 = v + dt * a;
      v = (v != 0.0 && (v1 > 0) != (v > 0)) ? 0.0 : v1;  // friction stops it, never reverses it
    }
    p += dt * v;
    const double wdd = g * a - omega * omega * w - 2 * zeta * omega * wd;
    wd += dt * wdd;
    w += dt * wd;
    return a - wdd + tilt * w + bias;
  }
};

/// Runs `rig` under `voltage` for `duration` s through filter `f` (its step 2 ms); returns the
/// RMS error of the filter's 0.15 s prediction over [score_from, duration - 0.15] and the RMS
/// of the truth there in *rms_truth.
template <class Voltage>
double run(Rig& rig, ModalFilter& f, const Voltage& voltage, double duration, double score_from, double* rms_truth,
           unsigned seed = 3, double encoder_sd = 0.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> accel_noise(0.0, 0.3), camera_noise(0.0, 5e-6), encoder_noise(0.0, 1.0);
  const double dt = 1e-4, h = 2e-3, horizon = 0.15;
  const int sub = static_cast<int>(std::lround(h / dt));
  std::vector<std::pair<double, double>> frames;  // (capture time, deflection) in flight
  std::vector<std::pair<double, double>> predictions;  // (target time, predicted w)
  std::vector<double> truth;                           // w at every step
  double next_capture = 1.0 / 60, err2 = 0.0, truth2 = 0.0;
  int n = 0;
  const int steps = static_cast<int>(std::lround(duration / h));
  for (int k = 1; k <= steps; ++k) {
    const double t = k * h, u = voltage(t - h);
    double sum = 0.0;
    for (int i = 0; i < sub; ++i) {
      const double ti = t - h + (i + 1) * dt;
      sum += rig.advance(ti - dt, dt, u);
      if (ti >= next_capture) {
        frames.emplace_back(next_capture, rig.w + camera_noise(rng));
        next_capture += 1.0 / 60;
      }
    }
    const double mean = sum / sub + accel_noise(rng);
    const double enc = encoder_sd > 0 ? rig.p + encoder_sd * encoder_noise(rng) : rig.p;
    f.step(t, u, &mean, &enc);
    while (!frames.empty() && frames.front().first + 0.1 <= t) {
      f.camera(frames.front().first, frames.front().second);
      frames.erase(frames.begin());
    }
    truth.push_back(rig.w);
    double variance = 0.0;
    predictions.emplace_back(t + horizon, f.predict(horizon, voltage, &variance));
    // Score the prediction made horizon ago, now that its target is here.
    const int back = static_cast<int>(std::lround(horizon / h));
    if (k > back && t - horizon >= score_from) {
      const double e = predictions[k - 1 - back].second - rig.w;
      err2 += e * e;
      truth2 += rig.w * rig.w;
      ++n;
    }
  }
  *rms_truth = std::sqrt(truth2 / n);
  return std::sqrt(err2 / n);
}

/// A step of `u` volts from 0.5 s to 3 s, then rest: a start and a stop that ring the beam.
auto step_of(double u) {
  return [u](double t) { return t >= 0.5 && t < 3.0 ? u : 0.0; };
}

/// predict.modal's defaults with the test rig's own first mode and forcing gain as priors.
ModalFilterParams priors_of_the_rig() {
  ModalFilterParams p;
  p.omega = Rig{}.omega;
  p.gain = Rig{}.g;
  return p;
}

void expect_finds_first_mode(double hz) {
  SCOPED_TRACE(hz);
  Rig rig;
  rig.omega = 2 * std::numbers::pi * hz;
  ModalFilterParams p;  // predict.modal's defaults
  p.omega = tipcast::models::d12_natural_frequency(tipcast::models::kD12BeamMass);  // D.12's, 2.56 Hz
  p.gain = 1.4;
  ModalFilter f(p);
  double rms_truth = 0.0;
  const double rmse = run(rig, f, step_of(2.68), 8.0, 4.0, &rms_truth);
  EXPECT_NEAR(std::sqrt(f.state()(ModalFilter::S)), rig.omega, 0.02 * rig.omega);
  // Learned, the free ring-down is predicted 0.15 s ahead within a tenth of its RMS.
  EXPECT_LT(rmse, 0.1 * rms_truth) << "rmse " << rmse << " rms " << rms_truth;
}

TEST(ModalGeneralise, FindsA1_5HzFirstModeFromD12sPrior) { expect_finds_first_mode(1.5); }

TEST(ModalGeneralise, FindsA4HzFirstModeFromD12sPrior) { expect_finds_first_mode(4.0); }

TEST(ModalGeneralise, ADriveBackwardsIsPredictedWithItsOwnGainAndDeadBand) {
  // Driving backwards the platform is slower and holds more voltage: told so, the filter
  // predicts the starts and stops backwards as well as forwards.
  auto make_rig = [] {
    Rig rig;
    rig.gain_reverse = 0.036;
    rig.dead_band_reverse = 0.9;
    return rig;
  };
  ModalFilterParams told;
  told.omega = 16.0;
  told.gain = 1.4;
  told.motor.gain_reverse = 0.036;
  told.motor.dead_band_reverse = 0.9;
  ModalFilterParams symmetric = told;
  symmetric.motor.gain_reverse = 0.0;  // 0: the forward's
  symmetric.motor.dead_band_reverse = 0.0;
  const auto backwards = step_of(-2.68);

  Rig rig_told = make_rig(), rig_symmetric = make_rig();
  ModalFilter f_told(told), f_symmetric(symmetric);
  double rms_truth = 0.0, rms_truth_symmetric = 0.0;
  const double rmse_told = run(rig_told, f_told, backwards, 6.0, 0.3, &rms_truth);
  const double rmse_symmetric = run(rig_symmetric, f_symmetric, backwards, 6.0, 0.3, &rms_truth_symmetric);
  EXPECT_LT(rig_told.p, -0.05);  // it did drive backwards
  EXPECT_NEAR(f_told.state()(ModalFilter::PX), rig_told.p, 1e-3);
  EXPECT_LT(rmse_told, 0.15 * rms_truth) << "rmse " << rmse_told << " rms " << rms_truth;
  EXPECT_LT(rmse_told, 0.8 * rmse_symmetric) << "told " << rmse_told << " symmetric " << rmse_symmetric;
}

TEST(ModalGeneralise, AHaltIsFollowedWithinAFewStepsNotFoughtForATenthOfASecond) {
  // A platform stopped dead (an obstacle, a halt; the drive still on) misses the encoder by
  // more than its gate: the platform's state is let go and the encoder places it again.
  const auto voltage = [](double t) { return t >= 0.5 ? 2.68 : 0.0; };
  auto speed_after_halt = [&](double gate) {
    Rig rig;
    rig.held_from = 2.0;
    ModalFilterParams p = priors_of_the_rig();
    p.encoder_gate = gate;
    ModalFilter f(p);
    double rms_truth = 0.0;
    (void)run(rig, f, voltage, 2.03, 0.3, &rms_truth);
    return std::abs(f.state()(ModalFilter::V));
  };
  const double gated = speed_after_halt(10.0), ungated = speed_after_halt(0.0);
  EXPECT_LT(gated, 0.01) << "m/s, 30 ms after the halt (it drove at about 0.1 m/s)";
  EXPECT_LT(gated, 0.3 * ungated) << "gated " << gated << " ungated " << ungated;
}

TEST(ModalGeneralise, AHeldPlatformIsPredictedHeldNotStartingAgainAndTheBeamTakesTheImpulse) {
  // A halt with the drive still on: the beam keeps its momentum (w' jumps by g times the
  // platform's speed) and the platform stays still. The filter lets w' go with v at the
  // encoder's miss, and once the encoder has stood still for a few of its intervals runs the
  // platform held over the horizon instead of restarting it with the motor model.
  const auto voltage = [](double t) { return t >= 0.5 ? 2.68 : 0.0; };
  Rig rig;
  rig.held_from = 2.0;
  ModalFilter f(priors_of_the_rig());
  double rms_truth = 0.0;
  const double rmse = run(rig, f, voltage, 3.0, 2.15, &rms_truth);
  EXPECT_GT(rms_truth, 2e-3) << "the halt made a vibration of mm";
  EXPECT_LT(rmse, 0.1 * rms_truth) << "rmse " << rmse << " rms " << rms_truth;
}

TEST(ModalGeneralise, AFirstModeThatChangesMidRunIsFollowedOnceFoundAgain) {
  // The payload taken off while the beam rings at rest: its first mode goes from 16 to 24
  // rad/s. The frequency acquisition re-centres omega, and the camera's offset, which had
  // taken up part of the phase the old frequency lost, is let go with it: a second after the
  // change the ring-down is predicted as well as before it.
  Rig rig;
  rig.retuned_from = 4.0;
  rig.retuned_omega = 24.0;
  ModalFilter f(priors_of_the_rig());
  double rms_truth = 0.0;
  const double rmse = run(rig, f, step_of(2.68), 8.0, 5.0, &rms_truth);
  EXPECT_NEAR(std::sqrt(f.state()(ModalFilter::S)), 24.0, 0.02 * 24.0);
  EXPECT_LT(rmse, 0.1 * rms_truth) << "rmse " << rmse << " rms " << rms_truth;
}

TEST(ModalGeneralise, AnEncodersChanceMissesDoNotLetTheBeamGo) {
  // An encoder with Gaussian noise of encoder_noise's sd misses its 3-sd gate by chance a few
  // times a second. A let-go also loosens w', so it takes two misses in a row (a halt or a
  // push gives many): with the gate on, the step's ring-down is predicted as well as with it
  // off.
  auto rmse_with_gate = [](double gate, double* rms_truth) {
    Rig rig;
    ModalFilterParams p = priors_of_the_rig();
    p.encoder_gate = gate;
    ModalFilter f(p);
    return run(rig, f, step_of(2.68), 6.0, 0.3, rms_truth, 3, p.encoder_noise);
  };
  double rms_truth = 0.0;
  const double gated = rmse_with_gate(3.0, &rms_truth), ungated = rmse_with_gate(0.0, &rms_truth);
  EXPECT_LT(gated, 1.1 * ungated) << "gated " << gated << " ungated " << ungated << " rms " << rms_truth;
}

}  // namespace
