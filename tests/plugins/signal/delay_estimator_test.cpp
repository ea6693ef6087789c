// The cross-correlation delay estimator (eq. 5.15-5.22) on synthetic signals with known
// delays and noise (issue 5 tests): a decaying two-mode vibration as the reference (with a
// drifting offset, as the accelerometer-only displacement has), camera-like measurements at
// 57-60 fps with dropped frames, pixel noise and jittered delays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "tipcast/signal/delay_estimator.hpp"

namespace {

using namespace tipcast::signal;

double vibration(double t) {
  const double w1 = 2 * std::numbers::pi * 3.1, w2 = 2 * std::numbers::pi * 17.0;
  return 0.02 * std::exp(-0.05 * t) * std::sin(w1 * t) + 0.002 * std::sin(w2 * t + 0.3);
}

struct Scenario {
  double delay = 0.097, jitter = 0.003, noise = 0.0004, drift = 0.0;
  double span = 8.0;
  std::uint64_t seed = 1;
};

/// Feeds the estimator as a run would: the reference at 2 kHz, each measurement delivered at
/// its arrival time. Returns the final estimate.
std::optional<DelayEstimate> run(DelayEstimator& est, const Scenario& s) {
  std::mt19937_64 gen(s.seed);
  std::uniform_real_distribution<double> period(1 / 60.0, 1 / 57.0), u(0, 1);
  std::normal_distribution<double> jitter(0, s.jitter), noise(0, s.noise);
  struct Pending {
    double arrival, value;
  };
  std::vector<Pending> frames;
  for (double t = 0.05; t < s.span; t += period(gen)) {
    if (u(gen) < 0.01) continue;  // dropped
    frames.push_back({t + s.delay + jitter(gen), vibration(t) + noise(gen)});
  }
  std::sort(frames.begin(), frames.end(), [](const Pending& a, const Pending& b) { return a.arrival < b.arrival; });
  std::size_t next = 0;
  const double h = 1 / 2000.0;
  for (int k = 0; k * h < s.span + 0.3; ++k) {
    const double t = k * h;
    while (next < frames.size() && frames[next].arrival <= t) {
      est.add_measurement(frames[next].arrival, frames[next].value);
      ++next;
    }
    est.add_reference(t, vibration(t) + s.drift * t * t);
    est.update();
  }
  return est.estimate();
}

TEST(DelayEstimator, FindsKnownDelays) {
  for (double d : {0.0203, 0.0613, 0.097, 0.1507, 0.2}) {
    DelayEstimator est;
    Scenario s;
    s.delay = d;
    const auto e = run(est, s);
    ASSERT_TRUE(e) << d;
    EXPECT_NEAR(e->delay, d, 1e-3) << d;
    EXPECT_GT(e->peak, 0.9);
  }
}

TEST(DelayEstimator, ToleratesNoiseJitterAndDrift) {
  DelayEstimator est;
  Scenario s;
  s.noise = 0.002;  // 5 px at 2602 px/m
  s.jitter = 0.004;
  s.drift = 0.001;  // the reference wanders by 6 cm over 8 s, three times the vibration
  s.seed = 9;
  const auto e = run(est, s);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->delay, 0.097, 2e-3);
}

TEST(DelayEstimator, RawProductOfEq518FindsTheDelayOfZeroMeanSignals) {
  DelayEstimatorParams p;
  p.normalise = false;
  DelayEstimator est(p);
  Scenario s;
  const auto e = run(est, s);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->delay, 0.097, 1.5e-3);
}

TEST(DelayEstimator, RecencyWeightFollowsAChangingDelay) {
  // The delay steps from 0.06 to 0.12 s; with k = 0.7 (memory about 25 frames, still more
  // than a period) the estimate follows.
  DelayEstimatorParams p;
  p.k = 0.7;
  p.window = 1.0;
  DelayEstimator est(p);
  Scenario first;
  first.delay = 0.06;
  first.span = 4;
  // Build one stream: first half at 0.06, then 0.12, by shifting the arrival of later frames.
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> period(1 / 60.0, 1 / 57.0);
  std::vector<std::pair<double, double>> frames;
  for (double t = 0.05; t < 8; t += period(gen)) frames.emplace_back(t + (t < 4 ? 0.06 : 0.12), vibration(t));
  std::sort(frames.begin(), frames.end());
  std::size_t next = 0;
  std::optional<DelayEstimate> at4;
  for (int k = 0; k * 0.0005 < 8.2; ++k) {
    const double t = k * 0.0005;
    while (next < frames.size() && frames[next].first <= t) {
      est.add_measurement(frames[next].first, frames[next].second);
      ++next;
    }
    est.add_reference(t, vibration(t));
    est.update();
    if (!at4 && t >= 4.0) at4 = est.estimate();
  }
  ASSERT_TRUE(at4);
  EXPECT_NEAR(at4->delay, 0.06, 2e-3);
  const auto end = est.estimate();
  ASSERT_TRUE(end);
  EXPECT_NEAR(end->delay, 0.12, 2e-3);
}

TEST(DelayEstimator, GivesNothingWithoutEnoughData) {
  DelayEstimator est;
  EXPECT_FALSE(est.estimate());
  // Measurements the reference does not reach back to are counted, not folded.
  est.add_reference(0.0, 0.0);
  est.add_reference(0.01, 0.0);
  est.add_measurement(0.01, 1.0);
  EXPECT_EQ(est.uncovered(), 0u);  // waits for detrend / 2 of both signals
  est.add_measurement(0.5, 1.0);
  est.add_reference(0.5, 0.0);
  est.update();
  EXPECT_EQ(est.uncovered(), 1u);
  EXPECT_FALSE(est.estimate());
  // A flat camera signal correlates with nothing: no estimate however many samples.
  DelayEstimator flat;
  for (int k = 0; k < 4000; ++k) {
    flat.add_reference(k * 0.001, vibration(k * 0.001));
    if (k > 400 && k % 17 == 0) flat.add_measurement(k * 0.001, 0.01);
  }
  EXPECT_FALSE(flat.estimate());
}

TEST(DelayEstimator, RejectsImpossibleParameters) {
  DelayEstimatorParams p;
  p.max_delay = p.min_delay;
  EXPECT_THROW(DelayEstimator{p}, std::invalid_argument);
  p = {};
  p.k = 0;
  EXPECT_THROW(DelayEstimator{p}, std::invalid_argument);
}

}  // namespace
