// Rig identification (models/rig_identification.hpp) on synthetic series with seeded noise:
// the platform's response per direction, the beam's first mode and forcing gain, D.12's
// payload, the camera delay and the accelerometer bias are recovered; a direction the data
// never drives is "not determined"; and a preset file with the other kinds' sections
// (identified, modal, fusion, rig) loads while an unknown section is refused at its line.
#include "tipcast/models/rig_identification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "test_support.hpp"
#include "tipcast/models/beam.hpp"
#include "tipcast/models/model_preset.hpp"

using namespace tipcast::models;

namespace {

/// 1 kHz times over [0, seconds].
std::vector<double> times(double seconds, double rate = 1000.0) {
  std::vector<double> t;
  for (int i = 0; i <= static_cast<int>(seconds * rate); ++i) t.push_back(i / rate);
  return t;
}

/// Held voltage steps {t0, V0, t1, V1, ...} on t.
std::vector<double> steps(const std::vector<double>& t, const std::vector<double>& profile) {
  std::vector<double> u(t.size(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (std::size_t k = 0; k + 1 < profile.size(); k += 2) {
      if (t[i] >= profile[k]) u[i] = profile[k + 1];
    }
  }
  return u;
}

const std::vector<double> kBothWays = {1.0, 2.0, 3.5, 0.0, 5.0, -2.5, 7.5, 0.0, 9.0, 3.2, 11.5, 0.0, 13.0, -1.6, 16.0, 0.0};

TEST(RigIdentification, PlatformRecoversGainTimeConstantAndDeadBandEachWay) {
  const auto t = times(20.0);
  const auto u = steps(t, kBothWays);
  const double fwd[3] = {0.055, 0.21, 0.53}, bwd[3] = {0.048, 0.25, 0.70};
  auto v = simulate_platform(t, u, fwd, bwd);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.002);  // m/s, an encoder difference's
  for (double& x : v) x += noise(rng);
  const PlatformFit fit = fit_platform(t, u, v);
  ASSERT_TRUE(fit.ok) << fit.error;
  EXPECT_NEAR(fit.forward.gain.value, fwd[0], 0.005 * fwd[0]);
  EXPECT_NEAR(fit.forward.time_constant.value, fwd[1], 0.02 * fwd[1]);
  EXPECT_NEAR(fit.forward.dead_band.value, fwd[2], 0.02);
  EXPECT_NEAR(fit.backward.gain.value, bwd[0], 0.005 * bwd[0]);
  EXPECT_NEAR(fit.backward.time_constant.value, bwd[1], 0.02 * bwd[1]);
  EXPECT_NEAR(fit.backward.dead_band.value, bwd[2], 0.02);
  EXPECT_NEAR(fit.backward.coulomb.value, bwd[0] * bwd[2] / bwd[1], 0.02 * bwd[0] * bwd[2] / bwd[1]);
  // The standard errors say how far off the values are (within 4 sigma) and are not zero.
  for (const auto* e : {&fit.forward.gain, &fit.forward.time_constant, &fit.backward.dead_band}) EXPECT_GT(e->std_error, 0.0);
  EXPECT_LT(std::abs(fit.forward.gain.value - fwd[0]), 4 * fit.forward.gain.std_error);
  EXPECT_NEAR(fit.residual_rms, 0.002, 0.0005);
}

TEST(RigIdentification, StandardErrorsWidenForCorrelatedResiduals) {
  // The same noise level, white or AR(1) with rho = 0.9 between the compared samples: the
  // correlated residuals carry about (1 + rho) / (1 - rho) = 19 times less information.
  const auto t = times(20.0);
  const auto u = steps(t, kBothWays);
  const double fwd[3] = {0.055, 0.21, 0.53};
  const auto clean = simulate_platform(t, u, fwd, fwd);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> white = clean, correlated = clean;
  double ar = 0.0;
  const double rho = std::pow(0.9, 1.0 / 10.0);  // per 1 ms sample: 0.9 per 10 ms residual step
  for (std::size_t i = 0; i < clean.size(); ++i) {
    ar = rho * ar + std::sqrt(1.0 - rho * rho) * n01(rng);
    white[i] += 0.002 * n01(rng);
    correlated[i] += 0.002 * ar;
  }
  const PlatformFit w = fit_platform(t, u, white), c = fit_platform(t, u, correlated);
  ASSERT_TRUE(w.ok && c.ok);
  EXPECT_GT(c.forward.gain.std_error, 3.0 * w.forward.gain.std_error);
  EXPECT_LT(std::abs(c.forward.gain.value - fwd[0]), 4 * c.forward.gain.std_error);
  EXPECT_LT(std::abs(c.forward.time_constant.value - fwd[1]), 4 * c.forward.time_constant.std_error);
}

TEST(RigIdentification, ADirectionNeverDrivenIsNotDetermined) {
  const auto t = times(10.0);
  const auto u = steps(t, {1.0, 2.0, 4.0, 0.0, 5.0, 3.0, 8.0, 0.0});
  const double fwd[3] = {0.055, 0.21, 0.53};
  const auto v = simulate_platform(t, u, fwd, fwd);
  const PlatformFit fit = fit_platform(t, u, v);
  ASSERT_TRUE(fit.ok) << fit.error;
  EXPECT_TRUE(fit.forward.gain.ok);
  EXPECT_NEAR(fit.forward.gain.value, fwd[0], 1e-3 * fwd[0]);
  EXPECT_FALSE(fit.backward.gain.ok);
  EXPECT_FALSE(fit.backward.dead_band.ok);
  EXPECT_NE(fit.backward.gain.error.find("does not drive the platform backward"), std::string::npos) << fit.backward.gain.error;
}

TEST(RigIdentification, APlatformAtRestIsAnError) {
  const auto t = times(5.0);
  const std::vector<double> u(t.size(), 0.3), v(t.size(), 0.0);
  const PlatformFit fit = fit_platform(t, u, v);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("hardly moves"), std::string::npos) << fit.error;
}

TEST(RigIdentification, BeamRecoversFrequencyDampingAndForcingGain) {
  const auto t = times(20.0);
  const auto u = steps(t, kBothWays);
  const double fwd[3] = {0.055, 0.21, 0.53};
  const auto v = simulate_platform(t, u, fwd, fwd);
  const double omega = 14.2, zeta = 0.02, gain = 1.45, offset = 3e-4;
  std::vector<double> w;
  simulate_beam(t, v, omega, zeta, gain, w);
  // Camera: 60 fps, 50 um noise, at times between the platform's samples.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 5e-5);
  std::vector<double> tc, wc;
  for (double tf = 0.0071; tf < 19.99; tf += 1.0 / 60.0) {
    const std::size_t k = static_cast<std::size_t>(tf * 1000.0);
    const double a = tf * 1000.0 - static_cast<double>(k);
    tc.push_back(tf);
    wc.push_back(w[k] + (w[k + 1] - w[k]) * a + offset + noise(rng));
  }
  const BeamFit fit = fit_beam(t, v, tc, wc);
  ASSERT_TRUE(fit.ok) << fit.error;
  EXPECT_NEAR(fit.omega.value, omega, 0.002 * omega);
  EXPECT_NEAR(fit.zeta.value, zeta, 0.05 * zeta);
  EXPECT_NEAR(fit.forcing_gain.value, gain, 0.01 * gain);
  EXPECT_NEAR(fit.offset.value, offset, 1e-5);
  EXPECT_LT(std::abs(fit.omega.value - omega), 4 * fit.omega.std_error);
  EXPECT_GT(fit.r_squared, 0.99);
}

TEST(RigIdentification, PayloadFromD12InvertsTheTable) {
  for (double payload : {0.004, 0.013, 0.034, 0.055, 0.08}) {  // off the knots (the slope jumps there)
    const double omega = d12_natural_frequency(kD12BeamMass + payload);
    const Estimate p = payload_from_d12({omega, 0.01 * omega, true, {}});
    ASSERT_TRUE(p.ok);
    EXPECT_NEAR(p.value, payload, 1e-12) << payload;
    // The standard error is |dm/domega| sd(omega), the slope the table's own by a difference.
    const double lo = payload_from_d12({omega * 0.9999, 0.0, true, {}}).value;
    const double hi = payload_from_d12({omega * 1.0001, 0.0, true, {}}).value;
    EXPECT_NEAR(p.std_error, std::abs(hi - lo) / (0.0002 * omega) * 0.01 * omega, 1e-3 * p.std_error) << payload;
  }
  EXPECT_FALSE(payload_from_d12({}).ok);
}

TEST(RigIdentification, CameraDelayIsTheMeanLag) {
  std::vector<double> t, ta;
  std::mt19937 rng(1);
  std::normal_distribution<double> lag(0.097, 0.003);
  for (int i = 0; i < 1200; ++i) {
    t.push_back(i / 60.0);
    ta.push_back(t.back() + lag(rng));
  }
  const DelayEstimate d = camera_delay(t, ta);
  ASSERT_TRUE(d.delay.ok);
  EXPECT_NEAR(d.delay.value, 0.097, 4 * 0.003 / std::sqrt(1200.0));
  EXPECT_NEAR(d.spread, 0.003, 3e-4);
  EXPECT_NEAR(d.delay.std_error, 0.003 / std::sqrt(1200.0), 1e-5);
}

TEST(RigIdentification, AccelBiasAtRestRegressesOutTheLeftoverVibration) {
  // At rest after a stop: x = (omega^2 + k) w + 2 zeta omega w' + bias, w ringing down.
  const double omega = 16.0, zeta = 0.0135, bias = 0.3, k_tilt = 27.9;
  std::vector<double> t, ax, w, wr;
  std::vector<bool> rest;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.4);
  for (int i = 0; i < 11000 * 6; ++i) {
    const double ti = i / 11000.0, e = std::exp(-zeta * omega * ti);
    t.push_back(ti);
    w.push_back(0.01 * e * std::cos(omega * ti));
    wr.push_back(0.01 * e * (-omega * std::sin(omega * ti) - zeta * omega * std::cos(omega * ti)));
    ax.push_back((omega * omega + k_tilt) * w.back() + 2 * zeta * omega * wr.back() + bias + noise(rng));
    rest.push_back(ti > 1.0);
  }
  const Estimate b = accel_bias_at_rest(t, ax, w, wr, rest);
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_NEAR(b.value, bias, 0.01);
  EXPECT_GT(b.std_error, 0.0);
  // Without rest there is nothing to say.
  const Estimate none = accel_bias_at_rest(t, ax, w, wr, std::vector<bool>(t.size(), false));
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.error.find("at rest"), std::string::npos);
}

TEST(RigIdentification, APresetWithTheOtherKindsSectionsLoads) {
  tipcast_test::TempDir dir;
  const auto path = dir / "identified.yaml";
  tipcast_test::write_file(path,
                           "identified:\n  frequency: {value: 16.3, std_error: 0.01, unit: rad/s}\n"
                           "payload:\n  payload: 0.02\n"
                           "modal:\n  frequency: 16.3\n  motor_gain_reverse: 0.05\n"
                           "fusion:\n  payload: 0.02\n"
                           "rig:\n  platform_mass: 1.2\n");
  const ModelPreset preset = load_preset_file(path.string());
  EXPECT_DOUBLE_EQ(preset.values.beam.payload, 0.02);
  ASSERT_EQ(preset.given.size(), 1u);
  EXPECT_EQ(preset.given[0], "payload");
  // An unknown section is still refused, at its line.
  tipcast_test::write_file(path, "payload:\n  payload: 0.02\nmodle:\n  frequency: 16.3\n");
  try {
    load_preset_file(path.string());
    FAIL() << "an unknown section was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ":3:1: unknown section 'modle' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)");
  }
}

}  // namespace
