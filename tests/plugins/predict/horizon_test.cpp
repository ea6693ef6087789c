// The predictors' horizon: the sliding forced-response sum equals the naive eq. 5.28 sum,
// the transition is the damped free response, and the model run ahead equals the model
// run step by step (the naive computation the MATLAB code repeats at every sample).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tipcast/models/beam.hpp"
#include "tipcast/predict/horizon.hpp"

namespace {

using namespace tipcast::predict;

TEST(BeamHorizon, SlidingSumEqualsTheNaiveSumEveryStep) {
  BeamHorizonParams p;
  p.kappa = 4.5;
  const BeamHorizon reference(p);
  BeamHorizon sliding(p);
  ASSERT_EQ(sliding.steps(), 150u);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> a(-2.0, 2.0);
  std::deque<double> stream;
  for (int i = 0; i < 20000; ++i) stream.push_back(a(rng));
  sliding.reset(std::deque<double>(stream.begin(), stream.begin() + 150));
  double worst = 0;
  for (std::size_t k = 0; k + 150 < stream.size(); ++k) {
    const std::deque<double> window(stream.begin() + static_cast<std::ptrdiff_t>(k), stream.begin() + static_cast<std::ptrdiff_t>(k + 150));
    const Vec2 naive = reference.naive_forcing(window);
    worst = std::max(worst, (sliding.forcing() - naive).norm() / std::max(1e-12, naive.norm()));
    sliding.advance(stream[k + 150]);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(BeamHorizon, TransitionIsTheDampedFreeResponse) {
  BeamHorizonParams p;
  p.omega = 12.0;
  p.zeta = 0.02;
  const BeamHorizon h(p);
  const double t = 0.15, wd = p.omega * std::sqrt(1 - p.zeta * p.zeta);
  const Mat2 phi = h.transition(t);
  // w(0) = 1, w'(0) = 0: w(t) = exp(-z w t) (cos(wd t) + z w / wd sin(wd t)).
  const double expected = std::exp(-p.zeta * p.omega * t) * (std::cos(wd * t) + p.zeta * p.omega / wd * std::sin(wd * t));
  EXPECT_NEAR(phi(0, 0), expected, 1e-12);
  // The grid's Phi^j is the same transition.
  Mat2 power = Mat2::Identity();
  for (std::size_t i = 0; i < h.steps(); ++i) power = h.phi() * power;
  EXPECT_LT((power - phi).norm(), 1e-12);
}

TEST(BeamHorizon, ConstantAccelerationSettlesToTheStaticDeflection) {
  BeamHorizonParams p;
  p.horizon = 2.0;
  p.zeta = 0.5;  // settles within the horizon
  const BeamHorizon h(p);
  const Vec2 s = h.naive_forcing(std::deque<double>(h.steps(), 1.0));
  EXPECT_NEAR(s(0), p.kappa / (p.omega * p.omega), 1e-6);
}

TEST(ModelLookahead, RunningAheadEqualsRunningStepByStep) {
  tipcast::models::MflmParams mp;
  auto schedule = [](double t) { return t >= 1.0 && t < 11.0 ? 2.68 : 0.0; };
  ModelLookahead ahead(mp, schedule, 1e-3);
  tipcast::models::MflmModel model(mp);
  for (std::size_t k = 1; k <= 12000; ++k) {
    model.advance(schedule((k - 0.5) * 1e-3), 1e-3);
    if (k % 500 == 0) {
      ASSERT_DOUBLE_EQ(ahead.acceleration(k), model.acceleration()) << k;
      ASSERT_DOUBLE_EQ(ahead.deflection(k), model.state().deflection) << k;
      ahead.forget_before(k);
    }
  }
  EXPECT_THROW(ahead.acceleration(10), std::out_of_range);
}

TEST(D12Frequency, InterpolatesTheTable) {
  EXPECT_NEAR(tipcast::models::d12_natural_frequency(0.107), 16.0719862410149994, 1e-12);
  EXPECT_NEAR(tipcast::models::d12_natural_frequency(0.147), 10.98, 1e-12);
  const double mid = tipcast::models::d12_natural_frequency(0.112);
  EXPECT_LT(mid, 16.08);
  EXPECT_GT(mid, 14.16);
}

}  // namespace
