// predict.modal: the cantilever's tip participation against its textbook value, the
// filter-predictor against the closed-form free vibration, late frames against on-time ones,
// and the node in pipelines/thesis/compare_predictors.yaml against issue 6's goals at the
// grid point where EKF type 4 does worst (3.35 V, 70 g).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "test_support.hpp"
#include "tipcast/predict/modal_filter.hpp"

namespace {

using tipcast::predict::cantilever_tip_participation;
using tipcast::predict::FrameResult;
using tipcast::predict::ModalFilter;
using tipcast::predict::ModalFilterParams;

TEST(PredictModal, TipParticipationIsTheCantileversAndTendsToOneWithAHeavyTip) {
  // Uniform cantilever, first mode: the tip's participation factor is the textbook 1.566.
  EXPECT_NEAR(cantilever_tip_participation(0.107, 0.0), 1.566, 0.002);
  EXPECT_NEAR(cantilever_tip_participation(0.107, 100.0), 1.0, 0.01);
  EXPECT_GT(cantilever_tip_participation(0.107, 0.0075), cantilever_tip_participation(0.107, 0.0775));
}

/// A beam vibrating freely on a platform at rest, as the sensors see it.
struct FreeBeam {
  double omega = 14.0, zeta = 0.01, w0 = 0.004, tilt = 27.9, bias = 0.05;
  double w(double t) const {
    const double wd = omega * std::sqrt(1 - zeta * zeta);
    return w0 * std::exp(-zeta * omega * t) * (std::cos(wd * t) + zeta * omega / wd * std::sin(wd * t));
  }
  double rate(double t) const { return (w(t + 1e-6) - w(t - 1e-6)) / 2e-6; }
  /// The accelerometer's x: a - w'' + tilt w + bias with a = 0, w'' = -omega^2 w - 2 zeta omega w'.
  double accel(double t) const { return omega * omega * w(t) + 2 * zeta * omega * rate(t) + tilt * w(t) + bias; }
};

ModalFilterParams free_beam_params(const FreeBeam& b) {
  ModalFilterParams p;
  // The library's defaults are predict.modal's since issue 18; these tests were written
  // against the earlier library defaults, given here so that they test the same filter.
  p.step = 1e-3;  // the tests step the filter every 1 ms
  p.omega_sd = 0.1;
  p.gain_sd = 0.2;
  p.platform_noise = 0.3;
  p.transient_noise = 3.0;
  p.omega = b.omega * 1.03;  // the prior 3 % off: learned from the data
  p.zeta = b.zeta;
  p.tilt_gain = b.tilt;
  p.accel_noise = 0.05;
  p.camera_noise = 2e-5;
  p.beam_noise = 0.001;
  p.bias_walk = 1e-3;  // the bias here is constant
  return p;
}

TEST(PredictModal, FreeVibrationIsLearnedAndPredictedAsTheClosedForm) {
  const FreeBeam beam;
  ModalFilter f(free_beam_params(beam));
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  const double h = 1e-3;
  double next_frame = 1.0 / 60;
  const auto zero = [](double) { return 0.0; };
  for (int k = 1; k <= 8000; ++k) {
    const double t = k * h;
    const double a = beam.accel(t) + noise(rng), enc = 0.0;
    f.step(t, 0.0, &a, &enc);
    if (t >= next_frame + 0.1) {  // frames of 60 Hz, each arriving 0.1 s after its capture
      ASSERT_EQ(f.camera(next_frame, beam.w(next_frame)), FrameResult::applied);
      next_frame += 1.0 / 60;
    }
  }
  EXPECT_NEAR(std::sqrt(f.state()(ModalFilter::S)), beam.omega, 0.01 * beam.omega);
  const double t = f.time();
  const double amplitude = beam.w0 * std::exp(-beam.zeta * beam.omega * t);
  EXPECT_NEAR(f.state()(ModalFilter::W), beam.w(t), 0.03 * amplitude);
  EXPECT_NEAR(f.state()(ModalFilter::B), beam.bias, 0.01);
  double variance = -1.0;
  EXPECT_NEAR(f.predict(0.15, zero, &variance), beam.w(t + 0.15), 0.03 * amplitude);
  EXPECT_GT(variance, 0.0);
}

TEST(PredictModal, AFrameArrivingLateEqualsOneAppliedAtItsCaptureStep) {
  const FreeBeam beam;
  ModalFilter on_time(free_beam_params(beam)), late(free_beam_params(beam));
  const double h = 1e-3;
  for (int k = 1; k <= 1000; ++k) {
    const double t = k * h, a = beam.accel(t), enc = 0.0;
    on_time.step(t, 0.0, &a, &enc);
    late.step(t, 0.0, &a, &enc);
    if (k % 17 == 0) {
      ASSERT_EQ(on_time.camera(t - 0.5 * h, beam.w(t - 0.5 * h)), FrameResult::applied);
    }
    const int j = k - 100;  // the late filter gets step j's frame now
    if (j > 0 && j % 17 == 0) {
      ASSERT_EQ(late.camera(j * h - 0.5 * h, beam.w(j * h - 0.5 * h)), FrameResult::applied);
    }
  }
  // Frames the late filter has not been given yet are the last 100 steps' (k > 900).
  for (int k = 901; k <= 1000; ++k) {
    if (k % 17 == 0) {
      ASSERT_EQ(late.camera(k * h - 0.5 * h, beam.w(k * h - 0.5 * h)), FrameResult::applied);
    }
  }
  for (int i = 0; i < ModalFilter::N; ++i) EXPECT_NEAR(late.state()(i), on_time.state()(i), 1e-9 * (1 + std::abs(on_time.state()(i)))) << i;
  EXPECT_EQ(late.camera(986 * h - 0.5 * h, 0.0), FrameResult::duplicate);
  EXPECT_EQ(late.camera(0.2, 0.0), FrameResult::too_old);
}

TEST(PredictModal, BeatsEkfType4OnComparePredictorsAtItsWorstGridPoint) {
  tipcast_test::TempDir dir;
  const auto summary = (dir.path() / "s.json").string();
  const auto r = tipcast_test::run_tipcast({"run", (tipcast_test::source_dir() / "pipelines/thesis/compare_predictors.yaml").string(),
                                            "--quiet", "--no-server", "--set", "args.voltage=3.35", "--set", "args.payload=0.07",
                                            "--summary-json", summary});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(tipcast_test::read_file(summary))["metrics"];
  const auto& modal = m["eval_modal"];
  const auto& ekf4 = m["eval_ekf4_mbp"];
  const double skill = modal["rmse_m"].get<double>() / modal["rms_truth_m"].get<double>();
  // Issue 6's goals for the predictor beyond the thesis, start and stop included.
  EXPECT_LE(modal["rmse_m"].get<double>(), 0.5 * ekf4["rmse_m"].get<double>());
  EXPECT_LE(skill, 0.25);
  EXPECT_LE(modal["max_abs_m"].get<double>(), 0.003);
}

}  // namespace
