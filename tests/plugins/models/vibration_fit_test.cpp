// Vibration fitting (eq. 3.75-3.80 fitted to a window) and the payload from the fitted
// frequency (eq. 3.102 inverted), against synthetic damped sines with seeded noise, the
// beam's own eq. 3.102, and the lookup table of the thesis's Appendix D.12; and the
// model.vibration_fit node through the tipcast binary.
#include "tipcast/models/vibration_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "test_support.hpp"

using namespace tipcast::models;

namespace {

constexpr double kPi = std::numbers::pi;

// Recovery tolerances for the synthetic windows (noise 2 % of the amplitude, 1.5 to 5
// cycles, 60 Hz to 2 kHz sampling):
constexpr double kFrequencyTol = 0.01;   // relative, on w_n
constexpr double kZetaRelTol = 0.20;     // relative on zeta ...
constexpr double kZetaAbsTol = 0.005;    // ... or absolute, whichever is larger
constexpr double kAmplitudeTol = 0.05;   // relative, on A at the last sample
constexpr double kPhaseTol = 0.1;        // rad, on phi at the last sample

struct Truth {
  double f_hz, zeta, amplitude, phase, offset;
  double omega_n() const { return 2.0 * kPi * f_hz; }
  double omega_d() const { return omega_n() * std::sqrt(1.0 - zeta * zeta); }
  double at(double t, double t_end) const {
    const double tau = t - t_end;
    return offset + amplitude * std::exp(-zeta * omega_n() * tau) * std::sin(omega_d() * tau + phase);
  }
};

struct Window {
  std::vector<double> t, w;
};

/// `cycles` damped cycles sampled at `rate` Hz from t0, Gaussian noise of `noise` times the
/// amplitude at the end. `jitter` (fraction of a period) perturbs each sample time, and
/// `dropout` drops that fraction of the samples, like a camera missing frames.
Window make_window(const Truth& truth, double rate, double cycles, double noise, std::uint64_t seed, double t0 = 3.7,
                   double jitter = 0.0, double dropout = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double duration = cycles * 2.0 * kPi / truth.omega_d();
  const auto count = static_cast<std::size_t>(std::floor(duration * rate)) + 1;
  std::vector<double> times;
  for (std::size_t i = 0; i < count; ++i) {
    double ti = t0 + static_cast<double>(i) / rate;
    if (jitter > 0.0 && i > 0 && i + 1 < count) ti += (unit(rng) - 0.5) * jitter / rate;
    if (dropout > 0.0 && i > 0 && i + 1 < count && unit(rng) < dropout) continue;
    times.push_back(ti);
  }
  Window win;
  win.t = times;
  const double t_end = times.back();
  for (double ti : times) win.w.push_back(truth.at(ti, t_end) + noise * truth.amplitude * gauss(rng));
  return win;
}

double wrap(double angle) { return std::remainder(angle, 2.0 * kPi); }

struct Errors {
  double frequency = 0, zeta = 0, zeta_excess = 0, amplitude = 0, phase = 0;
  int cases = 0, failures = 0;
  void add(const Truth& truth, const VibrationFit& fit) {
    ++cases;
    frequency = std::max(frequency, std::abs(fit.omega_n / truth.omega_n() - 1.0));
    const double dz = std::abs(fit.zeta - truth.zeta);
    zeta = std::max(zeta, dz / truth.zeta);
    zeta_excess = std::max(zeta_excess, dz / std::max(kZetaRelTol * truth.zeta, kZetaAbsTol));
    amplitude = std::max(amplitude, std::abs(fit.amplitude / truth.amplitude - 1.0));
    phase = std::max(phase, std::abs(wrap(fit.phase - truth.phase)));
  }
  void print(const char* what) const {
    std::printf("%s: %d windows, %d failed; max errors: w_n %.3f %%, zeta %.1f %% (%.2f of its tolerance), "
                "A %.2f %%, phi %.4f rad\n",
                what, cases, failures, 100 * frequency, 100 * zeta, zeta_excess, 100 * amplitude, phase);
  }
};

void expect_recovered(const Truth& truth, const VibrationFitResult& r, const std::string& label) {
  ASSERT_TRUE(r.ok()) << label << ": " << to_string(r.status) << " " << r.reason;
  const VibrationFit& fit = r.fit;
  EXPECT_NEAR(fit.omega_n / truth.omega_n(), 1.0, kFrequencyTol) << label;
  EXPECT_NEAR(fit.zeta, truth.zeta, std::max(kZetaRelTol * truth.zeta, kZetaAbsTol)) << label;
  EXPECT_NEAR(fit.amplitude / truth.amplitude, 1.0, kAmplitudeTol) << label;
  EXPECT_NEAR(wrap(fit.phase - truth.phase), 0.0, kPhaseTol) << label;
}

std::string describe(const Truth& truth, double rate, double cycles) {
  char text[200];
  std::snprintf(text, sizeof text, "f %.3f Hz zeta %.4f A %.1f mm phi %.2f offset %.1f mm, %.0f Hz, %.2f cycles",
                truth.f_hz, truth.zeta, 1e3 * truth.amplitude, truth.phase, 1e3 * truth.offset, rate, cycles);
  return text;
}

/// Random truths over the stated ranges: f 1-5 Hz, zeta 0.005-0.1 (log-uniform), A 1-50 mm
/// (log-uniform), any phase, offsets within +-20 mm; rates 60 Hz-2 kHz (log-uniform);
/// 1.5-5 cycles.
struct Case {
  Truth truth;
  double rate, cycles;
};
Case random_case(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
  Case c;
  c.truth.f_hz = 1.0 + 4.0 * unit(rng);
  c.truth.zeta = log_uniform(0.005, 0.1);
  c.truth.amplitude = log_uniform(0.001, 0.05);
  c.truth.phase = -kPi + 2.0 * kPi * unit(rng);
  c.truth.offset = -0.02 + 0.04 * unit(rng);
  c.rate = log_uniform(60.0, 2000.0);
  c.cycles = 1.5 + 3.5 * unit(rng);
  return c;
}

}  // namespace

TEST(VibrationFit, RecoversRandomDampedSines) {
  std::mt19937_64 rng(20240531);
  Errors errors;
  for (int k = 0; k < 100; ++k) {
    const Case c = random_case(rng);
    const Window win = make_window(c.truth, c.rate, c.cycles, 0.02, 1000 + k);
    const VibrationFitResult r = fit_vibration(win.t, win.w);
    if (r.ok()) {
      errors.add(c.truth, r.fit);
    } else {
      ++errors.failures;
    }
    expect_recovered(c.truth, r, describe(c.truth, c.rate, c.cycles));
  }
  errors.print("uniform sampling");
}

TEST(VibrationFit, RecoversTheCornersOfTheRange) {
  // The hardest combinations: fewest samples (60 Hz, 5 Hz, 1.5 cycles: 18 samples), least
  // and most damping, most samples (2 kHz, 1 Hz, 5 cycles: 10000 samples).
  Errors errors;
  std::uint64_t seed = 7;
  for (double f : {1.0, 5.0}) {
    for (double zeta : {0.005, 0.1}) {
      for (double rate : {60.0, 2000.0}) {
        for (double cycles : {1.5, 5.0}) {
          for (double phase : {-2.5, 0.3, 1.9}) {
            const Truth truth{f, zeta, 0.02, phase, 0.004};
            const Window win = make_window(truth, rate, cycles, 0.02, ++seed);
            const VibrationFitResult r = fit_vibration(win.t, win.w);
            if (r.ok()) {
              errors.add(truth, r.fit);
            } else {
              ++errors.failures;
            }
            expect_recovered(truth, r, describe(truth, rate, cycles));
          }
        }
      }
    }
  }
  errors.print("range corners");
}

TEST(VibrationFit, RecoversFromNonUniformSamplesWithDroppedFrames) {
  // Sample times jittered by +-20 % of the period and 25 % of the samples missing.
  std::mt19937_64 rng(99);
  Errors errors;
  for (int k = 0; k < 60; ++k) {
    const Case c = random_case(rng);
    const Window win = make_window(c.truth, c.rate, c.cycles, 0.02, 5000 + k, 0.25, 0.4, 0.25);
    const VibrationFitResult r = fit_vibration(win.t, win.w);
    if (r.ok()) {
      errors.add(c.truth, r.fit);
    } else {
      ++errors.failures;
    }
    expect_recovered(c.truth, r, describe(c.truth, c.rate, c.cycles) + ", jittered");
  }
  errors.print("non-uniform sampling");
}

TEST(VibrationFit, ReportsQualityAndPredictsTheFreeResponse) {
  const Truth truth{2.5, 0.03, 0.01, 0.7, -0.002};
  const Window win = make_window(truth, 500.0, 3.0, 0.02, 42);
  const VibrationFitResult r = fit_vibration(win.t, win.w);
  ASSERT_TRUE(r.ok()) << r.reason;
  const VibrationFit& fit = r.fit;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_EQ(fit.samples, win.t.size());
  EXPECT_DOUBLE_EQ(fit.t_end, win.t.back());
  EXPECT_DOUBLE_EQ(fit.t_start, win.t.front());
  EXPECT_NEAR(fit.cycles, 3.0, 0.03);
  EXPECT_NEAR(fit.omega_d, fit.omega_n * std::sqrt(1.0 - fit.zeta * fit.zeta), 1e-9);
  EXPECT_NEAR(fit.frequency_hz, fit.omega_n / (2 * kPi), 1e-12);
  EXPECT_NEAR(fit.offset, truth.offset, 0.02 * truth.amplitude);
  // Residual = the noise (2 % of A), R^2 near 1.
  EXPECT_NEAR(fit.residual_rms / (0.02 * truth.amplitude), 1.0, 0.1);
  EXPECT_GT(fit.r_squared, 0.99);
  EXPECT_LT(fit.r_squared, 1.0);
  for (double s : {fit.omega_n_stderr, fit.zeta_stderr, fit.amplitude_stderr, fit.phase_stderr, fit.offset_stderr}) {
    EXPECT_GT(s, 0.0);
    EXPECT_TRUE(std::isfinite(s));
  }
  // The fitted curve follows the truth in the window and one cycle beyond it.
  const double period = 2 * kPi / truth.omega_d();
  double worst = 0.0;
  for (double t = win.t.front(); t < win.t.back() + period; t += 0.01) {
    worst = std::max(worst, std::abs(fit.predict(t) - truth.at(t, win.t.back())));
  }
  std::printf("worst prediction error over the window and one cycle ahead: %.3f %% of A\n", 100 * worst / truth.amplitude);
  EXPECT_LT(worst, 0.02 * truth.amplitude);
  // predict_rate is the derivative of predict.
  for (double t : {win.t.front(), win.t.back(), win.t.back() + 0.3}) {
    const double h = 1e-6;
    EXPECT_NEAR(fit.predict_rate(t), (fit.predict(t + h) - fit.predict(t - h)) / (2 * h), 1e-6);
  }
  // At the last sample the curve is offset + A sin(phi).
  EXPECT_NEAR(fit.predict(fit.t_end), fit.offset + fit.amplitude * std::sin(fit.phase), 1e-15);
}

TEST(VibrationFit, StandardErrorsMatchTheScatterOverNoiseSeeds) {
  // The reported standard errors should describe the actual scatter: over 200 noise draws
  // of one window, (estimate - truth) / stderr should have an RMS near 1.
  const Truth truth{3.0, 0.02, 0.01, -1.0, 0.0};
  const int draws = 200;
  double z_f = 0, z_zeta = 0, z_a = 0, z_phi = 0;
  for (int k = 0; k < draws; ++k) {
    const Window win = make_window(truth, 200.0, 2.5, 0.02, 777 + k);
    const VibrationFitResult r = fit_vibration(win.t, win.w);
    ASSERT_TRUE(r.ok()) << r.reason;
    z_f += std::pow((r.fit.omega_n - truth.omega_n()) / r.fit.omega_n_stderr, 2);
    z_zeta += std::pow((r.fit.zeta - truth.zeta) / r.fit.zeta_stderr, 2);
    z_a += std::pow((r.fit.amplitude - truth.amplitude) / r.fit.amplitude_stderr, 2);
    z_phi += std::pow(wrap(r.fit.phase - truth.phase) / r.fit.phase_stderr, 2);
  }
  for (double* z : {&z_f, &z_zeta, &z_a, &z_phi}) *z = std::sqrt(*z / draws);
  std::printf("RMS z-scores over %d draws: w_n %.2f, zeta %.2f, A %.2f, phi %.2f\n", draws, z_f, z_zeta, z_a, z_phi);
  for (double z : {z_f, z_zeta, z_a, z_phi}) {
    EXPECT_GT(z, 0.8);
    EXPECT_LT(z, 1.25);
  }
}

TEST(VibrationFit, RejectsDegenerateWindows) {
  const auto expect_status = [](const VibrationFitResult& r, FitStatus status, const char* what) {
    EXPECT_FALSE(r.ok()) << what;
    EXPECT_FALSE(static_cast<bool>(r)) << what;
    EXPECT_EQ(r.status, status) << what << ": got " << to_string(r.status) << " (" << r.reason << ")";
    EXPECT_FALSE(r.reason.empty()) << what;
    for (double v : {r.fit.omega_n, r.fit.zeta, r.fit.amplitude, r.fit.phase, r.fit.offset, r.fit.r_squared}) {
      EXPECT_FALSE(std::isnan(v)) << what;
    }
    std::printf("  %-28s -> %s: %s\n", what, to_string(r.status), r.reason.c_str());
  };
  const Truth truth{2.0, 0.02, 0.01, 0.4, 0.0};
  const Window good = make_window(truth, 200.0, 3.0, 0.02, 1);
  ASSERT_TRUE(fit_vibration(good.t, good.w).ok());

  Window w = good;
  w.w.pop_back();
  expect_status(fit_vibration(w.t, w.w), FitStatus::mismatched_sizes, "mismatched sizes");
  expect_status(fit_vibration(std::vector<double>(5, 0.0), std::vector<double>(5, 0.0)), FitStatus::too_few_samples,
                "five samples");
  expect_status(fit_vibration({}, {}), FitStatus::too_few_samples, "empty");

  w = good;
  w.w[10] = std::numeric_limits<double>::quiet_NaN();
  expect_status(fit_vibration(w.t, w.w), FitStatus::non_finite, "NaN value");
  w = good;
  w.w[3] = std::numeric_limits<double>::infinity();
  expect_status(fit_vibration(w.t, w.w), FitStatus::non_finite, "infinite value");
  w = good;
  w.t[20] = std::numeric_limits<double>::quiet_NaN();
  expect_status(fit_vibration(w.t, w.w), FitStatus::non_finite, "NaN time");

  w = good;
  w.t[50] = w.t[49];
  expect_status(fit_vibration(w.t, w.w), FitStatus::non_increasing_time, "repeated time");
  w = good;
  std::swap(w.t[60], w.t[61]);
  expect_status(fit_vibration(w.t, w.w), FitStatus::non_increasing_time, "times out of order");

  w = good;
  std::fill(w.w.begin(), w.w.end(), 0.0123);
  expect_status(fit_vibration(w.t, w.w), FitStatus::constant, "constant");
  std::fill(w.w.begin(), w.w.end(), 0.0);
  expect_status(fit_vibration(w.t, w.w), FitStatus::constant, "all zero");

  // Less than a cycle: half and four fifths of one, with and without noise.
  for (double cycles : {0.5, 0.8}) {
    for (double noise : {0.0, 0.02}) {
      const Window s = make_window(truth, 500.0, cycles, noise, 3);
      char what[64];
      std::snprintf(what, sizeof what, "%.1f cycle, noise %.0f %%", cycles, 100 * noise);
      expect_status(fit_vibration(s.t, s.w), FitStatus::too_short, what);
    }
  }

  // No vibration at all: white noise, and a straight ramp with noise.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1e-3);
  w = good;
  for (double& v : w.w) v = gauss(rng);
  const VibrationFitResult noise = fit_vibration(w.t, w.w);
  EXPECT_FALSE(noise.ok()) << "white noise fitted: " << noise.fit.frequency_hz << " Hz, R^2 " << noise.fit.r_squared;
  std::printf("  %-28s -> %s: %s\n", "white noise", to_string(noise.status), noise.reason.c_str());
  for (std::size_t i = 0; i < w.w.size(); ++i) w.w[i] = 0.01 * (w.t[i] - w.t[0]) + gauss(rng) * 0.01;
  const VibrationFitResult ramp = fit_vibration(w.t, w.w);
  EXPECT_FALSE(ramp.ok()) << "ramp fitted: " << ramp.fit.frequency_hz << " Hz, R^2 " << ramp.fit.r_squared;
  std::printf("  %-28s -> %s: %s\n", "ramp", to_string(ramp.status), ramp.reason.c_str());

  // A band that excludes the vibration.
  VibrationFitOptions band;
  band.max_frequency_hz = 0.2;
  expect_status(fit_vibration(good.t, good.w, band), FitStatus::too_short, "band below one cycle");
  band.max_frequency_hz = 1.0;
  EXPECT_FALSE(fit_vibration(good.t, good.w, band).ok());
  band.max_frequency_hz = 0.0;
  band.min_frequency_hz = 200.0;
  expect_status(fit_vibration(good.t, good.w, band), FitStatus::out_of_band, "band above the sample rate");
}

// --- Reverse dynamics (eq. 3.102 inverted).

TEST(PayloadEstimate, InvertsEquation3_102ForPayloadsUpTo60Grams) {
  BeamParams beam;
  for (int grams = 0; grams <= 60; ++grams) {
    BeamParams loaded = beam;
    loaded.payload = grams * 1e-3;
    const double f = natural_frequency_hz(loaded);
    const PayloadEstimate e = estimate_payload(beam, f, 0.0);
    EXPECT_NEAR(e.payload, loaded.payload, 1e-3) << grams << " g";   // the stated 1 g ...
    EXPECT_NEAR(e.payload, loaded.payload, 1e-12) << grams << " g";  // ... is met exactly
    EXPECT_FALSE(e.clamped);
    EXPECT_EQ(e.stderr_kg, 0.0);
  }
}

TEST(PayloadEstimate, PropagatesTheFrequencyErrorAndClampsNegativePayloads) {
  BeamParams beam;
  BeamParams loaded = beam;
  loaded.payload = 0.03;
  const double f = natural_frequency_hz(loaded);
  const double sf = 0.004;
  const PayloadEstimate e = estimate_payload(beam, f, sf);
  const double slope = (payload_from_frequency(beam, f + 1e-6) - payload_from_frequency(beam, f - 1e-6)) / 2e-6;
  EXPECT_NEAR(e.stderr_kg, std::abs(slope) * sf, 1e-9);

  // Above the bare beam's frequency the inversion goes negative: clamped, flagged.
  const double bare = natural_frequency_hz(beam);
  const PayloadEstimate above = estimate_payload(beam, 1.05 * bare, 0.01);
  EXPECT_TRUE(above.clamped);
  EXPECT_EQ(above.payload, 0.0);
  EXPECT_LT(above.unclamped, 0.0);
  EXPECT_GT(above.stderr_kg, 0.0);

  EXPECT_THROW(estimate_payload(beam, 0.0), std::invalid_argument);
  EXPECT_THROW(estimate_payload(beam, -1.0), std::invalid_argument);
  EXPECT_THROW(estimate_payload(beam, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(estimate_payload(beam, 2.0, -0.1), std::invalid_argument);
}

TEST(PayloadEstimate, RecoversThePayloadFromAFittedVibration) {
  // End to end: a free vibration at the eq. 3.102 frequency for each payload, sampled at
  // 1 kHz for 3 cycles with 2 % noise, fitted, inverted: within 1 g and within 4 sigma.
  BeamParams beam;
  double worst = 0.0;
  for (int grams = 0; grams <= 60; grams += 10) {
    BeamParams loaded = beam;
    loaded.payload = grams * 1e-3;
    const Truth truth{natural_frequency_hz(loaded), damping_ratio(loaded), 0.01, 0.5, 0.001};
    const Window win = make_window(truth, 1000.0, 3.0, 0.02, 300 + grams);
    const VibrationFitResult r = fit_vibration(win.t, win.w);
    ASSERT_TRUE(r.ok()) << r.reason;
    const PayloadEstimate e = estimate_payload(beam, r.fit);
    std::printf("  payload %2d g: f %.4f Hz, zeta %.4f -> fitted %.4f Hz, zeta %.4f -> %.2f +- %.2f g%s\n", grams,
                truth.f_hz, truth.zeta, r.fit.frequency_hz, r.fit.zeta, 1e3 * e.payload, 1e3 * e.stderr_kg,
                e.clamped ? " (clamped)" : "");
    worst = std::max(worst, std::abs(e.unclamped - loaded.payload));
    EXPECT_NEAR(e.unclamped, loaded.payload, 1e-3) << grams << " g";
    EXPECT_NEAR(e.unclamped, loaded.payload, 4 * e.stderr_kg) << grams << " g";
    EXPECT_GT(e.stderr_kg, 0.0);
    if (grams > 0) {
      EXPECT_FALSE(e.clamped);
    }
  }
  std::printf("worst payload error: %.3f g\n", 1e3 * worst);
}

TEST(PayloadEstimate, Appendix_D12_LookupTableAgainstEquation3_102) {
  // Appendix D.12 interpolates the natural frequency from a table measured ("determined by
  // arbitrary test") at total masses 0.107 + payload kg. The function uses the value as w_n
  // in rad/s (exp(-S w t), wd = w sqrt(1 - S^2)), so the table is in rad/s: 16.07 rad/s is
  // 2.56 Hz. Read as Hz it would be far above the bare beam's 2.93 Hz and every payload
  // would come out negative.
  const double mass[] = {0.107, 0.117, 0.127, 0.137, 0.147, 0.157, 0.167};
  const double omega[] = {16.0719862410149994, 14.16, 12.8715, 11.789484150148837,
                          10.98, 10.26975310155627, 9.6843890106713};
  const BeamParams beam;
  const double k = beam.stiffness();
  std::printf("bare beam: m_b %.4f kg, k = 3EI/L^3 %.3f N/m, c_e m_b %.2f g, eq. 3.102 w_n %.3f rad/s (%.3f Hz)\n",
              beam.mass(), k, 1e3 * effective_mass_coefficient() * beam.mass(), 2 * kPi * natural_frequency_hz(beam),
              natural_frequency_hz(beam));
  std::printf("  table payload | table w_n rad/s | eq. 3.102 w_n | payload from table w_n | difference\n");
  double worst = 0.0, smallest = 1.0;
  Eigen::MatrixXd design(7, 2);
  Eigen::VectorXd inverse_square(7);
  for (int i = 0; i < 7; ++i) {
    const double payload = mass[i] - kD12BeamMass;
    BeamParams loaded = beam;
    loaded.payload = payload;
    const PayloadEstimate e = estimate_payload(beam, omega[i] / (2 * kPi), 0.0);
    const double diff = e.unclamped - payload;
    std::printf("  %10.1f g   | %15.3f | %13.3f | %19.2f g   | %+6.2f g\n", 1e3 * payload, omega[i],
                2 * kPi * natural_frequency_hz(loaded), 1e3 * e.unclamped, 1e3 * diff);
    worst = std::max(worst, std::abs(diff));
    smallest = std::min(smallest, diff);
    EXPECT_TRUE(estimate_payload(beam, omega[i], 0.0).clamped) << "read as Hz";
    design(i, 0) = payload;
    design(i, 1) = 1.0;
    inverse_square[i] = 1.0 / (omega[i] * omega[i]);
  }
  // The finding: the table's frequencies are 11-13 % below eq. 3.102's (16.07 vs 18.43
  // rad/s bare), so inverting eq. 3.102 with Table 5.1's beam puts every payload 2.7 to
  // 7.5 g heavier than the table's, the most for the bare beam. The bias is systematic
  // (all positive), not scatter. The table itself is close to a single spring-mass,
  // 1/w^2 = (m_e + m_p) / k: the fit below gives k ~ 8.86 N/m and m_e ~ 33.9 g (0.317 m_b)
  // against eq. 3.81/3.100's 8.13 N/m and 23.9 g (0.2235 m_b) -- i.e. about 10 g more
  // moving mass at the tip than the model has (a sensor or clamp at the tip would do it;
  // the thesis does not say). So payloads from the eq. 3.102 inversion with the Table 5.1
  // beam are good to about 10 g against the thesis's own measurements; calibrating k and
  // m_e from such a table (as below) removes the bias.
  EXPECT_LT(worst, 0.010);
  EXPECT_GT(smallest, 0.002);
  const Eigen::Vector2d line = design.colPivHouseholderQr().solve(inverse_square);
  const double k_table = 1.0 / line[0], me_table = line[1] * k_table;
  double table_residual = 0.0;
  for (int i = 0; i < 7; ++i) {
    const double payload = mass[i] - kD12BeamMass;
    table_residual = std::max(table_residual, std::abs(std::sqrt(k_table / (me_table + payload)) - omega[i]));
  }
  std::printf("table as a spring-mass: k %.3f N/m, m_e %.2f g (%.3f m_b), worst w_n misfit %.3f rad/s\n", k_table,
              1e3 * me_table, me_table / beam.mass(), table_residual);
  EXPECT_NEAR(k_table, 8.86, 0.05);
  EXPECT_NEAR(me_table, 0.0339, 0.001);
  EXPECT_LT(table_residual, 0.1);
}

// --- The node, through the binary: the thesis model's deflection, fitted as it runs.

namespace {

std::vector<std::pair<double, double>> read_csv(const std::filesystem::path& file) {
  std::istringstream in(tipcast_test::read_file(file));
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<double, double>> rows;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    rows.emplace_back(std::stod(line.substr(0, comma)), std::stod(line.substr(comma + 1)));
  }
  return rows;
}

}  // namespace

TEST(VibrationFitNode, RecoversThePayloadOfTheMflmModel) {
  // A voltage step at 0.5 s drives model.mflm (eq. 3.48 and the beam of eq. 3.128)
  // carrying 30 g; the node fits its deflection over 1.5 s windows every 0.5 s. Eq.
  // 3.128's beam (M = 0.2268 m_b + m_p, K = EI pi^4 / (32 L^3)) is not quite eq. 3.102's
  // (0.2235 m_b, 3 EI / L^3): at 30 g its frequency inverts by eq. 3.102 to 29.5 g, which
  // is what the node should report. The deflection is not a pure free vibration either:
  // it rides on the quasi-static deflection of the decaying platform acceleration, so R^2
  // is about 0.98 (hence min_r2 0.95 here); the first window, half of it before the step,
  // does not fit and counts as a drop.
  tipcast_test::TempDir dir;
  tipcast_test::write_file(dir / "fit.yaml", R"(name: vibration_fit
clock: fast
duration: 10
seed: 1
nodes:
  voltage:
    kind: basic.signal
    params: {shape: step, amplitude: 2.68, step_time: 0.5, step_duration: 20, rate: 500}
  model:
    kind: model.mflm
    params: {preset: thesis, payload: 0.03}
    inputs: {voltage: voltage/out}
  fit:
    kind: model.vibration_fit
    params: {window: 1.5, every: 0.5, min_r2: 0.95}
    inputs: {deflection: model/deflection}
)");
  const auto r = tipcast_test::run_tipcast({"run", (dir / "fit.yaml").string(), "--record", (dir / "rec").string(),
                                            "--summary-json", (dir / "summary.json").string(), "--quiet",
                                            "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto frequency = read_csv(dir / "rec/fit.frequency.csv");
  const auto damping = read_csv(dir / "rec/fit.damping.csv");
  const auto payload = read_csv(dir / "rec/fit.payload.csv");
  ASSERT_EQ(frequency.size(), payload.size());
  ASSERT_EQ(damping.size(), payload.size());
  BeamParams loaded;
  loaded.payload = 0.03;
  const BeamEquation eq = beam_equation(loaded);
  const double f_expected = std::sqrt(eq.stiffness / eq.modal_mass) / (2 * kPi);
  const double zeta_expected = eq.damping / (2 * std::sqrt(eq.stiffness * eq.modal_mass));
  const double expected = payload_from_frequency(BeamParams{}, f_expected);
  std::printf("eq. 3.128 with 30 g: %.4f Hz, zeta %.4f; inverted by eq. 3.102: %.2f g\n", f_expected, zeta_expected,
              1e3 * expected);
  for (std::size_t i = 0; i < payload.size(); ++i) {
    std::printf("  t %5.2f s: %.4f Hz, zeta %.4f, payload %.2f g\n", payload[i].first, frequency[i].second,
                damping[i].second, 1e3 * payload[i].second);
    EXPECT_NEAR(frequency[i].second, f_expected, 0.005 * f_expected) << payload[i].first;
    EXPECT_NEAR(damping[i].second, zeta_expected, 0.1 * zeta_expected) << payload[i].first;
    EXPECT_NEAR(payload[i].second, expected, 0.001) << payload[i].first;
    EXPECT_DOUBLE_EQ(frequency[i].first, payload[i].first);
  }
  // Fits at 1.5, 2.0, ..., 10.0 s: all but the first published.
  ASSERT_EQ(payload.size(), 17u);
  EXPECT_NEAR(payload.front().first, 2.0, 1e-9);
  EXPECT_NEAR(payload.back().first, 10.0, 1e-9);
  const std::string summary = tipcast_test::read_file(dir / "summary.json");
  const auto fit_node = summary.find("\"fit\"");
  ASSERT_NE(fit_node, std::string::npos) << summary;
  const auto dropped = summary.find("\"dropped\": ", fit_node);
  ASSERT_NE(dropped, std::string::npos) << summary;
  EXPECT_EQ(std::stoi(summary.substr(dropped + 11)), 1) << summary;
}
