// The walking-bias remover on synthetic segments (issue 5 tests; section 3.1.6, D.9): quiet
// stretches near zero become 0, quiet stretches away from zero become their mean, changing
// acceleration passes unchanged, samples leave in blocks of `step`.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "tipcast/signal/walking_bias.hpp"

namespace {

using namespace tipcast::signal;

std::vector<double> run(WalkingBiasRemover& r, const std::vector<double>& x, std::vector<BiasDecision>* decisions = nullptr) {
  std::vector<double> out, block;
  for (double v : x) {
    if (r.push(v, block)) {
      out.insert(out.end(), block.begin(), block.end());
      if (decisions) decisions->push_back(r.last_decision());
    }
  }
  return out;
}

TEST(WalkingBias, SegmentsAreZeroedHeldOrPassed) {
  // 0.5 s at rest with a small drifting bias, 0.5 s at +1 g with the same noise, 0.5 s of a
  // 10 Hz vibration of 2 m/s^2, at 11 kHz after a low-pass (noise 0.01 m/s^2).
  const double rate = 11000;
  std::mt19937_64 gen(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> x;
  const int seg = 5500;
  for (int k = 0; k < seg; ++k) x.push_back(0.12 + 0.02 * k / seg + noise(gen));
  for (int k = 0; k < seg; ++k) x.push_back(9.81 + 0.1 + noise(gen));
  for (int k = 0; k < seg; ++k) x.push_back(2.0 * std::sin(2 * std::numbers::pi * 10 * k / rate) + noise(gen));
  WalkingBiasRemover r;  // D.9: 500 samples, step 25, 0.045, 1
  std::vector<BiasDecision> decisions;
  const auto y = run(r, x, &decisions);
  ASSERT_EQ(y.size(), x.size() - x.size() % 25);
  // Warm-up: the first 500 - 25 samples pass unchanged (the 20th block fills the window).
  for (int k = 0; k < 475; ++k) ASSERT_EQ(y[k], x[k]) << k;
  for (int k = 500; k < seg; ++k) ASSERT_EQ(y[k], 0.0) << k;
  // The first blocks after the switch still see a window spanning both levels (large std):
  // they pass; once the window is all +1 g the block is the window's mean.
  double held_mean = 0;
  int held = 0;
  for (int k = seg + 500; k < 2 * seg; ++k) {
    EXPECT_NE(y[k], x[k]);
    held_mean += y[k];
    ++held;
  }
  EXPECT_NEAR(held_mean / held, 9.91, 2e-3);
  // The vibration is changing acceleration: unchanged (away from its zero crossings' windows
  // too: its std over 500 samples is far above 0.045 everywhere).
  for (int k = 2 * seg + 500; k < 3 * seg - 25; ++k) ASSERT_EQ(y[k], x[k]) << k;
  EXPECT_EQ(decisions.front(), BiasDecision::warming_up);
  EXPECT_EQ(decisions.back(), BiasDecision::changing);
}

TEST(WalkingBias, RestIntegratesToNoDisplacement) {
  // Section 4.1.4: at rest the drifting bias integrates to a large displacement; removed, to
  // none (after the warm-up).
  std::mt19937_64 gen(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  const double h = 1.0 / 11000;
  WalkingBiasRemover r;
  std::vector<double> x;
  for (int k = 0; k < 11000 * 3; ++k) x.push_back(0.1 * std::sin(k * h * 0.5) + 0.05 + noise(gen));
  const auto y = run(r, x);
  double v_raw = 0, d_raw = 0, v = 0, d = 0;
  for (std::size_t k = 500; k < y.size(); ++k) {
    v_raw += h * x[k], d_raw += h * v_raw;
    v += h * y[k], d += h * v;
  }
  EXPECT_GT(std::fabs(d_raw), 0.3);
  EXPECT_EQ(d, 0.0);
}

TEST(WalkingBias, ThresholdsAreParameters) {
  WalkingBiasParams p;
  p.window = 300;  // section 3.1.6's numbers
  p.step = 30;
  p.std_threshold = 0.1;
  p.mean_threshold = 0.5;
  WalkingBiasRemover r(p);
  std::vector<double> x(600, 0.7);  // quiet, |mean| above 0.5: constant acceleration, held
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += (k % 2 ? 0.05 : -0.05);
  const auto y = run(r, x);
  ASSERT_EQ(y.size(), 600u);
  for (std::size_t k = 300; k < 600; ++k) EXPECT_NEAR(y[k], 0.7, 1e-12);
  EXPECT_THROW(WalkingBiasRemover(WalkingBiasParams{10, 11, 0.1, 1}), std::invalid_argument);
}

}  // namespace
