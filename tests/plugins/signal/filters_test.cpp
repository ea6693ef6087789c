// The smoothing filters against their design (issue 5 tests): Butterworth responses against
// the analytic bilinear-Butterworth magnitude (DC, cut-off, roll-off) both from the sections'
// coefficients and by filtering sines; Savitzky-Golay coefficients against published tables;
// Lowess and moving average on signals they must reproduce.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "tipcast/signal/butterworth.hpp"
#include "tipcast/signal/smoothing.hpp"

namespace {

using namespace tipcast::signal;

/// Amplitude of the steady-state response of `filter` to a unit sine at f.
double measured_gain(SosFilter filter, double f, double rate) {
  const int n = static_cast<int>(rate * 4);  // 4 s: long past the transient
  double peak = 0;
  for (int k = 0; k < n; ++k) {
    const double y = filter.step(std::sin(2 * std::numbers::pi * f * k / rate));
    if (k > n / 2) peak = std::max(peak, std::fabs(y));
  }
  return peak;
}

TEST(Butterworth, MagnitudeMatchesTheAnalyticDesign) {
  for (int order : {1, 2, 3, 4, 5, 8}) {
    const double rate = 11000, fc = 22;
    const auto sos = design_butterworth_lowpass(order, fc, rate);
    EXPECT_EQ(sos.size(), static_cast<std::size_t>((order + 1) / 2));
    EXPECT_NEAR(std::abs(sos_response(sos, 0, rate)), 1.0, 1e-10) << order;
    EXPECT_NEAR(std::abs(sos_response(sos, fc, rate)), 1 / std::sqrt(2.0), 1e-9) << order;
    for (double f : {1.0, 10.0, 30.0, 100.0, 220.0, 1000.0, 5000.0}) {
      EXPECT_NEAR(std::abs(sos_response(sos, f, rate)), butterworth_magnitude(order, fc, rate, f),
                  1e-9 * std::max(1.0, 1 / butterworth_magnitude(order, fc, rate, f)) + 1e-12)
          << "order " << order << " f " << f;
    }
    // A decade above the cut-off (still far below rate / 2) the gain has fallen by about
    // 20 order dB.
    const double db = 20 * std::log10(std::abs(sos_response(sos, 10 * fc, rate)));
    EXPECT_NEAR(db, -20.0 * order, 0.1 * order) << order;
  }
}

TEST(Butterworth, FilteringASineGivesTheDesignedGain) {
  const double rate = 11000, fc = 22;
  for (int order : {2, 3}) {
    SosFilter filter(design_butterworth_lowpass(order, fc, rate));
    for (double f : {2.0, 22.0, 100.0}) {
      EXPECT_NEAR(measured_gain(filter, f, rate), butterworth_magnitude(order, fc, rate, f), 2e-3)
          << "order " << order << " f " << f;
    }
  }
}

TEST(Butterworth, MatchesMatlabButterCoefficients) {
  // MATLAB: [b, a] = butter(2, 5 / 1250) (Appendix D.8's design):
  // b = 1.0e-4 * [0.3913 0.7826 0.3913], a = [1 -1.982228929792529 0.982385450614126].
  const auto sos = design_butterworth_lowpass(2, 5, 2500);
  ASSERT_EQ(sos.size(), 1u);
  EXPECT_NEAR(sos[0].b0, 3.913020539916823e-05, 1e-12);
  EXPECT_NEAR(sos[0].a1, -1.982228929792529, 1e-12);
  EXPECT_NEAR(sos[0].a2, 0.982385450614126, 1e-12);
}

TEST(Butterworth, SettledFilterPassesAConstantUnchanged) {
  SosFilter filter(design_butterworth_lowpass(4, 22, 11000));
  filter.settle(9.81);
  for (int k = 0; k < 1000; ++k) ASSERT_NEAR(filter.step(9.81), 9.81, 1e-10);
}

TEST(Butterworth, RejectsImpossibleDesigns) {
  EXPECT_THROW(design_butterworth_lowpass(0, 10, 1000), std::invalid_argument);
  EXPECT_THROW(design_butterworth_lowpass(2, 500, 1000), std::invalid_argument);
  EXPECT_THROW(design_butterworth_lowpass(2, -1, 1000), std::invalid_argument);
}

void expect_coefficients(const std::vector<double>& h, const std::vector<double>& numerators, double denominator) {
  ASSERT_EQ(h.size(), numerators.size());
  for (std::size_t i = 0; i < h.size(); ++i) EXPECT_NEAR(h[i], numerators[i] / denominator, 1e-12) << i;
}

TEST(SavitzkyGolay, CentredCoefficientsMatchTheTables) {
  // Savitzky and Golay (1964), smoothing, quadratic/cubic.
  expect_coefficients(savitzky_golay_coefficients(5, 2, EvalPoint::centred), {-3, 12, 17, 12, -3}, 35);
  expect_coefficients(savitzky_golay_coefficients(7, 2, EvalPoint::centred), {-2, 3, 6, 7, 6, 3, -2}, 21);
  expect_coefficients(savitzky_golay_coefficients(9, 3, EvalPoint::centred), {-21, 14, 39, 54, 59, 54, 39, 14, -21}, 231);
  expect_coefficients(savitzky_golay_coefficients(7, 4, EvalPoint::centred), {5, -30, 75, 131, 75, -30, 5}, 231);
  // Order 0 is the moving average.
  expect_coefficients(savitzky_golay_coefficients(4, 0, EvalPoint::causal), {1, 1, 1, 1}, 4);
}

TEST(SavitzkyGolay, CausalCoefficientsExtrapolateTheFitToTheNewestSample) {
  // Linear fit through 3 points evaluated at the last one: (-1, 2, 5) / 6.
  expect_coefficients(savitzky_golay_coefficients(3, 1, EvalPoint::causal), {-1, 2, 5}, 6);
  // Quadratic through 5 points at the end: (3, -5, -3, 9, 31) / 35.
  expect_coefficients(savitzky_golay_coefficients(5, 2, EvalPoint::causal), {3, -5, -3, 9, 31}, 35);
  // Any order-p filter reproduces polynomials of degree p.
  const auto h = savitzky_golay_coefficients(21, 3, EvalPoint::causal);
  double y = 0;
  for (int i = 0; i < 21; ++i) y += h[i] * (0.5 + 2.0 * i - 0.1 * i * i + 0.01 * i * i * i);
  EXPECT_NEAR(y, 0.5 + 40.0 - 40.0 + 80.0, 1e-9);
}

TEST(SavitzkyGolay, RejectsAnOrderNotBelowTheWindow) {
  EXPECT_THROW(savitzky_golay_coefficients(3, 3, EvalPoint::centred), std::invalid_argument);
}

TEST(Lowess, FixedWeightsSumToOneAndReproduceLines) {
  for (EvalPoint p : {EvalPoint::causal, EvalPoint::centred}) {
    const auto h = lowess_coefficients(25, p);
    EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 1.0, 1e-12);
    double y = 0;
    for (int i = 0; i < 25; ++i) y += h[i] * (3.0 - 0.2 * i);
    EXPECT_NEAR(y, p == EvalPoint::causal ? 3.0 - 0.2 * 24 : 3.0 - 0.2 * 12, 1e-10);
  }
  // Centred on a symmetric window the local line's value is the tricube-weighted mean:
  // distances 1 and 2 of 2 give weights (1 - 1/8)^3 and 0.
  const auto h = lowess_coefficients(5, EvalPoint::centred);
  const double w1 = std::pow(1 - 0.125, 3), total = 1 + 2 * w1;
  expect_coefficients(h, {0, w1, 1, w1, 0}, total);
}

TEST(Lowess, RobustIterationsIgnoreAnOutlier) {
  std::vector<double> y(31), scratch;
  for (int i = 0; i < 31; ++i) y[i] = 0.1 * i;
  y[20] = 50;  // a spike
  const double plain = robust_lowess(y, EvalPoint::centred, 0, scratch);
  const double robust = robust_lowess(y, EvalPoint::centred, 4, scratch);
  EXPECT_GT(std::fabs(plain - 1.5), 1.0);
  EXPECT_NEAR(robust, 1.5, 1e-6);
  // Without iterations it is the fixed-weight filter.
  const auto h = lowess_coefficients(31, EvalPoint::centred);
  EXPECT_NEAR(plain, std::inner_product(h.begin(), h.end(), y.begin(), 0.0), 1e-9);
}

TEST(MovingAverage, RunningMeanOfTheLastSamples) {
  MovingAverage avg(4);
  std::vector<double> x = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  for (std::size_t k = 0; k < x.size(); ++k) {
    const bool full = avg.push(x[k]);
    EXPECT_EQ(full, k >= 3);
    if (full) {
      EXPECT_DOUBLE_EQ(avg.value(), x[k] - 1.5);
    }
  }
}

TEST(WindowFir, AppliesTheWeightsOldestFirst) {
  WindowFir fir({1, 10, 100});
  EXPECT_FALSE(fir.push(1));
  EXPECT_FALSE(fir.push(2));
  EXPECT_TRUE(fir.push(3));
  EXPECT_DOUBLE_EQ(fir.value(), 1 + 20 + 300);
  fir.push(4);
  EXPECT_DOUBLE_EQ(fir.value(), 2 + 30 + 400);
}

}  // namespace
