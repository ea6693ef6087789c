// fusion.ekf with an input missing (issue 19, part 4): without the accelerometer the beam's
// own dynamics (eq. 3.128, forced by the platform's acceleration) step the filter, with a
// documented loss of accuracy; the accelerometer falling silent mid-run hands over to the
// model and back; type 3 without the encoder's velocity takes the model's acceleration.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "harness.hpp"
#include "tipcast/fusion/tip_ekf.hpp"

namespace {

using namespace tipcast;
using namespace tipcast::fusion;
using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::yaml_list;

using tipcast_test::events_with;

std::string all_events(const Observed& o) {
  std::string out;
  for (const auto& e : o.events) out += e + "\n";
  return out;
}

TEST(TipEkfBeamModel, FreeAndForcedResponseAreTheBeamEquations) {
  BeamModel beam{12.0, 0.02, 1.5};
  Vec3 x(0.01, 0.0, 0.0);  // w(0) = 0.01, w'(0) = 0
  Mat3 cov = Mat3::Zero();
  for (int k = 1; k <= 1500; ++k) TipEkf::propagate_beam(x, cov, 1e-3, 0.0, 0.0, 0.0, beam);
  const double t = 1.5, wd = beam.omega * std::sqrt(1 - beam.zeta * beam.zeta);
  const double expected = 0.01 * std::exp(-beam.zeta * beam.omega * t) *
                          (std::cos(wd * t) + beam.zeta * beam.omega / wd * std::sin(wd * t));
  EXPECT_NEAR(x(0), expected, 1e-12);
  EXPECT_EQ(cov, Mat3::Zero()) << "no noise, no variance";
  TipEkfParams p;
  // A constant platform acceleration settles at kappa a / omega^2 (strong damping here).
  BeamModel damped{12.0, 0.7, 1.5};
  TipEkf forced(p);
  for (int k = 0; k <= 3000; ++k) forced.step(seconds_to_time(k * 1e-3), 2.0, 0, 0, damped);
  EXPECT_NEAR(forced.state()(0), 1.5 * 2.0 / 144.0, 1e-9);
  EXPECT_TRUE(std::isfinite(forced.covariance()(0, 0)));
  EXPECT_GT(forced.covariance()(0, 0), 0.0);
}

/// The simulated rig (2.68 V from 1 s for 10 s), the camera tracked, the encoder's
/// velocity and the thesis's model; fusion.ekf of `type` fed `inputs` (a YAML map's body)
/// feeding predict.ekf_model_based 0.15 s ahead, scored against the truth (as
/// compare_predictors.yaml, 8 s).
std::string rig_pipeline(int type, const std::string& inputs) {
  const std::string t = std::to_string(type);
  return "name: ekf_missing\nclock: fast\nduration: 8\nseed: 1\nnodes:\n"
         "  rig: {kind: rig.mflm}\n"
         "  accel: {kind: signal.accel_calibration, inputs: {raw: rig/accel}}\n"
         "  odometry: {kind: odometry.encoder, inputs: {count: rig/encoder}}\n"
         "  camera: {kind: vision.led_tracker, params: {x_rest: 215, px_per_m: 2602}, inputs: {image: rig/camera}}\n"
         "  model: {kind: model.mflm, params: {preset: thesis}, inputs: {voltage: rig/voltage}}\n"
         "  fusion: {kind: fusion.ekf, params: {type: " + t + (type == 4 ? ", recalculation: true" : "") +
         "}, inputs: {" + inputs + "}}\n"
         "  predictor: {kind: predict.ekf_model_based, params: {type: " + t + "}, inputs: {estimate: fusion/estimate}}\n"
         "  eval: {kind: eval.prediction_error, params: {warmup: 0.5}, inputs: {value: predictor/prediction, reference: rig/truth}}\n";
}

/// skill = rmse / rms of the truth of the eval node.
double skill_of(const Observed& o) {
  const auto& m = o.result.metrics.at("eval");
  return m.at("rmse_m").get<double>() / m.at("rms_truth_m").get<double>();
}

TEST(FusionEkfMissingInputs, TypeFourWithoutTheAccelerometerRunsOnTheBeamModel) {
  const std::string rest = "camera: camera/deflection, velocity: odometry/velocity, model: model/deflection, "
                           "model_acceleration: model/acceleration";
  const Observed with = run_pipeline(rig_pipeline(4, "accel: accel/accel, " + rest));
  const Observed without = run_pipeline(rig_pipeline(4, rest));
  ASSERT_TRUE(with.result.ok) << with.result.error;
  ASSERT_TRUE(without.result.ok) << without.result.error;
  const double a = skill_of(with), b = skill_of(without);
  std::printf("EKF type 4 model-based skill: with accelerometer %.3f, without %.3f\n", a, b);
  EXPECT_GT(without.topic("fusion/estimate").size(), 7000u) << "an estimate per model sample (1 kHz) from 0.5 s on";
  // 8 s from rest: 0.77 with the accelerometer, 0.67 without (over the 25 s of
  // compare_predictors.yaml the accelerometer wins: docs/fusion.md).
  EXPECT_LT(a, 1.0);
  EXPECT_LT(b, 1.0) << "better than predicting zero";
  EXPECT_EQ(events_with(without, "fusion: no accelerometer sample for 0.5 s (outage): the beam's model"), 1) << all_events(without);
  EXPECT_EQ(events_with(with, "no accelerometer sample"), 0) << all_events(with);
}

TEST(FusionEkfMissingInputs, TypeThreeWithoutTheAccelerometerRunsOnTheEncoder) {
  const Observed without = run_pipeline(rig_pipeline(3, "camera: camera/deflection, velocity: odometry/velocity"));
  ASSERT_TRUE(without.result.ok) << without.result.error;
  const double b = skill_of(without);
  std::printf("EKF type 3 model-based skill without accelerometer %.3f\n", b);
  EXPECT_GT(without.topic("fusion/estimate").size(), 7000u);
  EXPECT_LT(b, 1.5) << "bounded (the documented loss: docs/fusion.md)";
}

TEST(FusionEkfMissingInputs, TypeThreeWithoutTheEncoderTakesTheModelsAcceleration) {
  // Before, a_base was 0 (the accelerometer's reading alone); the model's acceleration
  // stands in now (on compare_predictors.yaml: docs/fusion.md).
  const Observed modelled =
      run_pipeline(rig_pipeline(3, "accel: accel/accel, camera: camera/deflection, model_acceleration: model/acceleration"));
  ASSERT_TRUE(modelled.result.ok) << modelled.result.error;
  EXPECT_EQ(events_with(modelled, "fusion type 3 has no velocity input: the model's acceleration (model_acceleration) stands in"), 1)
      << all_events(modelled);
  const double b = skill_of(modelled);
  std::printf("EKF type 3 model-based without velocity, the model's acceleration: %.3f\n", b);
  EXPECT_LT(b, 1.0);
}

TEST(FusionEkfMissingInputs, AnAccelerometerFallingSilentHandsOverToTheModelAndBack) {
  // Accelerometer at 1 kHz for 0-1 s and 2-3 s, velocity (at rest) at 1 kHz all along,
  // camera at 60 Hz: the estimate goes on through the silence, stepped by the beam's model
  // from 1.5 s, and the accelerometer takes over again at 2 s.
  std::vector<double> at;
  for (int i = 0; i < 3000; ++i)
    if (i < 1000 || i >= 2000) at.push_back(i * 1e-3);
  const int na = static_cast<int>(at.size());
  const std::string yaml =
      "name: ekf_silent\nclock: fast\nduration: 3\nnodes:\n"
      "  acc: {kind: test.sequence, params: {type: vector3, t: " + yaml_list(na, [&](int i) { return at[i]; }) +
      ", value: " + yaml_list(na, [](int) { return 0.0; }) + "}}\n"
      "  vel: {kind: test.sequence, params: {t: " + yaml_list(3000, [](int i) { return i * 1e-3; }) +
      ", value: " + yaml_list(3000, [](int) { return 0.0; }) + "}}\n"
      "  cam: {kind: test.sequence, params: {t: " + yaml_list(180, [](int i) { return (i + 1) / 60.0; }) +
      ", t_avail: " + yaml_list(180, [](int i) { return (i + 1) / 60.0 + 0.1; }) +
      ", value: " + yaml_list(180, [](int) { return 0.0; }) + "}}\n"
      "  fusion: {kind: fusion.ekf, params: {type: 3}, inputs: {accel: acc/out, camera: cam/out, velocity: vel/out}}\n";
  const Observed o = run_pipeline(yaml);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& est = o.topic("fusion/estimate");
  std::size_t in_gap = 0;
  double worst = 0;
  for (const auto& m : est) {
    const double t = time_to_seconds(m.t);
    if (t > 1.0 && t < 2.0) ++in_gap;
    ASSERT_TRUE(std::isfinite(m.as<Estimate>().value));
    worst = std::max(worst, std::abs(m.as<Estimate>().value));
  }
  // 1.0-1.5 s: waiting (the accelerometer may only be late); 1.5-2 s: one step per
  // velocity sample.
  EXPECT_GE(in_gap, 490u);
  EXPECT_LE(in_gap, 500u);
  EXPECT_EQ(est.size(), 2000u + in_gap);
  EXPECT_LT(worst, 1e-4) << "at rest, the camera at 0: the estimate stays near 0";
  EXPECT_EQ(events_with(o, "fusion: no accelerometer sample for 0.5 s (outage)"), 1) << all_events(o);
  EXPECT_EQ(events_with(o, "fusion: accelerometer back"), 1) << all_events(o);
  // The frames captured in the last 0.1 s (the camera's lag) before the model takes over
  // arrive after the steps they belong to left the history: dropped and counted (6 at
  // 60 fps); none else, and no accelerometer sample (the first back may meet the model's
  // step at its own time: it only ends the model's stepping).
  EXPECT_LE(o.node("fusion").dropped, 6u) << all_events(o);
}


TEST(FusionEkfMissingInputs, AnAccelerometerBackALittleBehindTheVelocityStillTakesOver) {
  // As above, but each accelerometer sample is delivered 5 ms after its time (its path runs
  // behind the velocity's): the first one back is older than the model's last step. It must
  // end the model's stepping, not be dropped as out of order with every one after it.
  std::vector<double> at;
  for (int i = 0; i < 3000; ++i)
    if (i < 1000 || i >= 2000) at.push_back(i * 1e-3);
  const int na = static_cast<int>(at.size());
  const std::string yaml =
      "name: ekf_back_late\nclock: fast\nduration: 3\nnodes:\n"
      "  acc: {kind: test.sequence, params: {type: vector3, t: " + yaml_list(na, [&](int i) { return at[i]; }) +
      ", t_avail: " + yaml_list(na, [&](int i) { return at[i] + 0.005; }) +
      ", value: " + yaml_list(na, [](int) { return 0.0; }) + "}}\n"
      "  vel: {kind: test.sequence, params: {t: " + yaml_list(3000, [](int i) { return i * 1e-3; }) +
      ", value: " + yaml_list(3000, [](int) { return 0.0; }) + "}}\n"
      "  cam: {kind: test.sequence, params: {t: " + yaml_list(180, [](int i) { return (i + 1) / 60.0; }) +
      ", t_avail: " + yaml_list(180, [](int i) { return (i + 1) / 60.0 + 0.1; }) +
      ", value: " + yaml_list(180, [](int) { return 0.0; }) + "}}\n"
      "  fusion: {kind: fusion.ekf, params: {type: 3}, inputs: {accel: acc/out, camera: cam/out, velocity: vel/out}}\n";
  const Observed o = run_pipeline(yaml);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(events_with(o, "fusion: accelerometer back"), 1) << all_events(o);
  // After the hand-back the accelerometer steps the filter: its samples of 2-3 s become
  // estimates (a few at most are lost to the overlap with the model's last steps).
  std::size_t after = 0;
  for (const auto& m : o.topic("fusion/estimate")) after += time_to_seconds(m.t) > 2.01;
  EXPECT_GE(after, 980u) << all_events(o);
  EXPECT_LE(o.node("fusion").dropped, 6u + 10u) << all_events(o);
}

TEST(FusionEkfMissingInputs, AVelocityLostMidRunIsReplacedNotHeldAtItsLastSlope) {
  // Type 3 with model_acceleration connected; the velocity (a ramp: slope 0.5 m/s^2) stops
  // at 1 s while the accelerometer goes on to 3 s: its last slope must not be held as the
  // platform's acceleration; the model's (0 here) stands in once the velocity has been
  // missing for `outage` s, said once.
  const std::string yaml =
      "name: ekf_velocity_lost\nclock: fast\nduration: 3\nnodes:\n"
      "  acc: {kind: test.sequence, params: {type: vector3, t: " + yaml_list(3000, [](int i) { return (i + 1) * 1e-3; }) +
      ", value: " + yaml_list(3000, [](int) { return 0.0; }) + "}}\n"
      "  vel: {kind: test.sequence, params: {t: " + yaml_list(1000, [](int i) { return (i + 1) * 1e-3; }) +
      ", value: " + yaml_list(1000, [](int i) { return 0.5 * (i + 1) * 1e-3; }) + "}}\n"
      "  macc: {kind: test.sequence, params: {t: " + yaml_list(3000, [](int i) { return (i + 1) * 1e-3; }) +
      ", value: " + yaml_list(3000, [](int) { return 0.0; }) + "}}\n"
      "  cam: {kind: test.sequence, params: {t: " + yaml_list(180, [](int i) { return (i + 1) / 60.0; }) +
      ", t_avail: " + yaml_list(180, [](int i) { return (i + 1) / 60.0 + 0.1; }) +
      ", value: " + yaml_list(180, [](int) { return 0.0; }) + "}}\n"
      "  fusion: {kind: fusion.ekf, params: {type: 3}, inputs: {accel: acc/out, camera: cam/out, velocity: vel/out, "
      "model_acceleration: macc/out}}\n";
  const Observed o = run_pipeline(yaml);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(events_with(o, "fusion type 3 lost its velocity input: the model's acceleration (model_acceleration) stands in"), 1)
      << all_events(o);
}

}  // namespace
