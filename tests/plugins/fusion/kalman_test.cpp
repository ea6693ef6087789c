// The filters against closed forms and each other: the multisensor KF's consistency (NEES
// within chi-square bounds), its information and standard forms, the tip EKF equal to the
// KF on the linear model, and a late camera frame applied at its capture time equal to the
// same frame applied on time.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tipcast/fusion/fill_sources.hpp"
#include "tipcast/fusion/multisensor_kf.hpp"
#include "tipcast/fusion/tip_ekf.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::fusion;

Eigen::Matrix2d g_of(double dt) { return (Eigen::Matrix2d() << 1, dt, 0, 1).finished(); }
Eigen::MatrixXd b_of(double dt) { return (Eigen::MatrixXd(2, 1) << 0.5 * dt * dt, dt).finished(); }
Eigen::Matrix2d q_of(double dt, double s) {
  return s * s * (Eigen::Matrix2d() << dt * dt * dt * dt / 4, dt * dt * dt / 2, dt * dt * dt / 2, dt * dt).finished();
}
SensorMeasurement position(double z, double sd) {
  SensorMeasurement m{Eigen::MatrixXd(1, 2), Eigen::MatrixXd(1, 1), Eigen::VectorXd(1)};
  m.h << 1, 0;
  m.r(0, 0) = sd * sd;
  m.z(0) = z;
  return m;
}

TEST(MultisensorKf, NormalisedEstimationErrorSquaredIsWithinChiSquareBounds) {
  // 200 independent runs of 400 steps: the final NEES of a consistent filter is chi-square
  // with 2 degrees of freedom, so the mean of 200 lies in [1.73, 2.29] with 95 % chance
  // (chi-square 400 dof / 200: 345.7 / 200 to 457.3 / 200).
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 0.01, s = 0.5, r1 = 0.02, r2 = 0.05;
  double nees_sum = 0;
  const int runs = 200;
  for (int run = 0; run < runs; ++run) {
    Eigen::Vector2d x(0.0, 0.0);
    MultisensorKf kf(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() * 1e-6);
    for (int k = 0; k < 400; ++k) {
      const double u = std::sin(0.05 * k);
      // Truth: the input disturbed by white acceleration noise of sd s.
      const double a = u + s * n01(rng);
      x = g_of(dt) * x + b_of(dt) * a;
      kf.predict(g_of(dt), b_of(dt), Eigen::VectorXd::Constant(1, u), q_of(dt, s));
      kf.update_information({position(x(0) + r1 * n01(rng), r1), position(x(0) + r2 * n01(rng), r2)});
    }
    const Eigen::Vector2d e = x - kf.state();
    nees_sum += e.dot(kf.covariance().inverse() * e);
  }
  const double mean = nees_sum / runs;
  EXPECT_GT(mean, 1.73);
  EXPECT_LT(mean, 2.29);
}

TEST(MultisensorKf, InformationAndStandardFormsAgree) {
  MultisensorKf a(Eigen::Vector2d(0.1, -0.2), (Eigen::Matrix2d() << 2e-3, 1e-4, 1e-4, 5e-3).finished());
  MultisensorKf b = a;
  const std::vector<SensorMeasurement> z = {position(0.13, 0.02), position(0.09, 0.05), position(0.11, 0.01)};
  a.update_information(z);
  b.update_sequential(z);
  EXPECT_LT((a.state() - b.state()).norm(), 1e-12);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-12);
}

TEST(TipEkf, EqualsTheKalmanFilterOnTheLinearModel) {
  TipEkf ekf(TipEkfParams{1.2, 1e-4, 0.5});
  MultisensorKf kf(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() * 1e-4);
  const Time step = 90'909;  // 11 kHz
  ekf.step(0, 0.0);
  for (int k = 1; k <= 5000; ++k) {
    const double dt = time_to_seconds(step);
    const double u = 3.0 * std::sin(0.01 * k);
    const bool measured = k % 183 == 0;
    const double z = 0.01 * std::cos(0.002 * k);
    ekf.step(k * step, u, z, measured ? 1e-6 : 0.0);
    kf.predict(g_of(dt), b_of(dt), Eigen::VectorXd::Constant(1, u), q_of(dt, 1.2));
    if (measured) kf.update_sequential({position(z, 1e-3)});
  }
  EXPECT_LT((ekf.state() - kf.state()).norm(), 1e-12);
  EXPECT_LT((ekf.covariance() - kf.covariance()).norm(), 1e-15);
}

TEST(TipEkf, ALateFrameAppliedAtItsCaptureTimeEqualsTheSameFrameOnTime) {
  TipEkf on_time, late;
  const Time step = 90'909;
  const int capture_k = 2000, arrival_k = 3067;  // ~0.097 s later
  on_time.step(0, 0.0);
  late.step(0, 0.0);
  for (int k = 1; k <= 4000; ++k) {
    const double u = 2.0 * std::sin(0.003 * k);
    on_time.step(k * step, u);
    late.step(k * step, u);
    if (k == capture_k) on_time.camera(k * step, 0.004, 1e-6);
    if (k == arrival_k) {
      EXPECT_EQ(late.camera(capture_k * step, 0.004, 1e-6), CameraResult::applied);
    }
  }
  EXPECT_LT((on_time.state() - late.state()).norm(), 1e-15);
  EXPECT_LT((on_time.covariance() - late.covariance()).norm(), 1e-18);
}

TEST(TipEkf, FramesArrivingOutOfOrderEqualTheSameFramesInOrder) {
  TipEkf in_order, reversed;
  const Time step = 90'909;
  in_order.step(0, 0.0);
  reversed.step(0, 0.0);
  for (int k = 1; k <= 4000; ++k) {
    const double u = 2.0 * std::sin(0.003 * k);
    in_order.step(k * step, u);
    reversed.step(k * step, u);
    if (k == 3100) {
      EXPECT_EQ(in_order.camera(2000 * step, 0.004, 1e-6), CameraResult::applied);
      EXPECT_EQ(in_order.camera(2183 * step, 0.003, 1e-6), CameraResult::applied);
      EXPECT_EQ(reversed.camera(2183 * step, 0.003, 1e-6), CameraResult::applied);
      EXPECT_EQ(reversed.camera(2000 * step, 0.004, 1e-6), CameraResult::applied);  // older than the one before
      EXPECT_EQ(reversed.camera(2183 * step, 0.003, 1e-6), CameraResult::duplicate);  // not the last, still caught
    }
  }
  EXPECT_LT((in_order.state() - reversed.state()).norm(), 1e-15);
  EXPECT_LT((in_order.covariance() - reversed.covariance()).norm(), 1e-18);
}

TEST(TipEkf, FramesTooOldOrRepeatedAreRefused) {
  TipEkf ekf(TipEkfParams{1.2, 1e-4, 0.1});
  const Time step = 1'000'000;
  for (int k = 0; k <= 1000; ++k) ekf.step(k * step, 0.0);
  EXPECT_EQ(ekf.camera(500 * step, 0.01, 1e-6), CameraResult::too_old);
  EXPECT_EQ(ekf.camera(950 * step, 0.01, 1e-6), CameraResult::applied);
  EXPECT_EQ(ekf.camera(950 * step, 0.01, 1e-6), CameraResult::duplicate);
  EXPECT_EQ(ekf.camera(940 * step, 0.01, 1e-6), CameraResult::applied);  // out of order but in reach
  EXPECT_LE(ekf.history_size(), 102u);
}

TEST(TipEkf, WithoutMeasurementsTheVarianceGrowsAndStaysFinite) {
  TipEkf ekf;
  ekf.step(0, 0.0);
  double previous = 0;
  for (int k = 1; k <= 11000 * 3; ++k) {
    ekf.step(k * Time{90'909}, 0.0);
    if (k % 11000 == 0) {
      EXPECT_GT(ekf.covariance()(0, 0), previous);
      previous = ekf.covariance()(0, 0);
    }
  }
  EXPECT_TRUE(std::isfinite(ekf.state()(0)));
  EXPECT_TRUE(std::isfinite(previous));
}

TEST(TipEkf, TheOptionalBiasStateLearnsAConstantAccelerometerBias) {
  // The tip at rest, the accelerometer reading 0.3 m/s^2 too much (u = -0.3), a still camera
  // frame every 183 samples arriving 1067 samples late.
  TipEkfParams with_bias;
  with_bias.bias_walk = 0.05;
  with_bias.initial_bias = 0.5;
  TipEkf plain, biased(with_bias);
  const Time step = 90'909;
  plain.step(0, 0.0);
  biased.step(0, 0.0);
  double worst_plain = 0, worst_biased = 0;
  for (int k = 1; k <= 11000 * 6; ++k) {
    plain.step(k * step, -0.3);
    biased.step(k * step, -0.3);
    if (k % 183 == 0 && k > 1067) {
      plain.camera((k - 1067) * step, 0.0, 2e-7);
      biased.camera((k - 1067) * step, 0.0, 2e-7);
    }
    if (k > 11000 * 3) {
      worst_plain = std::max(worst_plain, std::abs(plain.state()(0)));
      worst_biased = std::max(worst_biased, std::abs(biased.state()(0)));
    }
  }
  EXPECT_NEAR(biased.bias(), 0.3, 0.03);
  EXPECT_EQ(plain.bias(), 0.0);
  EXPECT_LT(worst_biased, 0.25 * worst_plain);
}

TEST(CameraExtrapolator, ParabolaThroughTheLastThreeFrames) {
  CameraExtrapolator c;
  EXPECT_FALSE(c.at(0).has_value());
  auto f = [](double t) { return 0.01 + 0.2 * t - 0.5 * t * t; };
  for (double t : {0.0, 0.0167, 0.0333, 0.05}) c.add(seconds_to_time(t), f(t));
  EXPECT_EQ(c.size(), 3u);
  EXPECT_NEAR(*c.at(seconds_to_time(0.15)), f(0.15), 1e-12);
  EXPECT_DOUBLE_EQ(*c.last(), f(0.05));
  c.add(seconds_to_time(0.04), 7.0);  // a late frame lands in time order, the oldest goes
  EXPECT_DOUBLE_EQ(*c.last(), f(0.05));
}

TEST(SlopeEstimator, FitsTheSlopeOfALine) {
  SlopeEstimator s(0.1);
  for (int k = 0; k < 200; ++k) s.add(k * Time{1'000'000}, 0.3 + 0.7 * k * 1e-3);
  EXPECT_NEAR(s.slope(), 0.7, 1e-9);
}

}  // namespace
