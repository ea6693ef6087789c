// predict.modal as a node (issue 19, parts 2 and 4): starts and stops told from a noisy
// measured voltage with a minimum step and a hold, the schedule's clean steps announced as
// before; driving backwards (a negative step, a reversal); running without an accelerometer
// or an encoder; identified priors (`frequency`, `damping`, `forcing_gain`) and a preset
// file's `modal:` section, with FILE:LINE errors for a bad one.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/predict/modal_filter.hpp"

namespace {

using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::yaml_list;

using tipcast_test::events_with;

/// The first event containing `text` ("" when none).
std::string event_with(const Observed& o, const std::string& text) {
  for (const auto& e : o.events)
    if (e.find(text) != std::string::npos) return e;
  return {};
}

/// A test.sequence of `n` samples at `rate` Hz from 1 / rate: "{type: T, t: [...], value: [...]}".
std::string sequence(int n, double rate, const std::function<double(int)>& value, const std::string& type = "scalar") {
  return "{type: " + type + ", t: " + yaml_list(n, [rate](int i) { return (i + 1) / rate; }) + ", value: " + yaml_list(n, value) + "}";
}

/// A measured voltage at 1 kHz over `seconds`: `level` plus seeded Gaussian noise of sd
/// `noise_sd`, read to 1 mV (an ADC's last digit).
std::vector<double> measured_voltage(double seconds, double noise_sd, const std::function<double(double)>& level) {
  std::mt19937 rng(19);
  std::normal_distribution<double> noise(0.0, noise_sd);
  std::vector<double> v;
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) v.push_back(std::round((level((i + 1) * 1e-3) + noise(rng)) * 1000) / 1000);
  return v;
}

/// predict.modal fed a zero accelerometer at 500 Hz and `voltage` (1 kHz) for `seconds`.
Observed run_on_voltage(const std::vector<double>& voltage, const std::string& params = "{}") {
  const double seconds = voltage.size() * 1e-3;
  return run_pipeline("name: modal_voltage\nduration: " + std::to_string(seconds) + "\nnodes:\n  acc: {kind: test.sequence, params: " +
                      sequence(static_cast<int>(seconds * 500), 500, [](int) { return 0.0; }, "vector3") +
                      "}\n  volts: {kind: test.sequence, params: " +
                      sequence(static_cast<int>(voltage.size()), 1000, [&](int i) { return voltage[i]; }) +
                      "}\n  pred: {kind: predict.modal, params: " + params + ", inputs: {accel: acc/out, voltage: volts/out}}\n");
}

double step_level(double t) { return t >= 1.0 && t < 4.0 ? 2.68 : 0.0; }

TEST(ModalNode, ANoisyMeasuredVoltageGivesOneStartAndOneStop) {
  const std::vector<double> v = measured_voltage(6.0, 0.005, step_level);
  int changes = 0;
  for (std::size_t i = 1; i < v.size(); ++i) changes += v[i] != v[i - 1];
  ASSERT_GT(changes, 3000) << "the last digit changes at most samples";
  const Observed o = run_on_voltage(v);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(events_with(o, "pred: start: voltage"), 1);
  EXPECT_EQ(events_with(o, "pred: stop: voltage"), 1);
  EXPECT_EQ(events_with(o, "reversal"), 0);
  // The levels announced are the held ones (the mean over the hold), not a noisy sample's.
  std::smatch m;
  const std::string start = event_with(o, "pred: start:");
  ASSERT_TRUE(std::regex_search(start, m, std::regex(R"(voltage (-?[0-9.]+) -> (-?[0-9.]+) V)"))) << start;
  EXPECT_NEAR(std::stod(m[1]), 0.0, 0.01);
  EXPECT_NEAR(std::stod(m[2]), 2.68, 0.01);
  EXPECT_FALSE(o.topic("pred/prediction").empty());
}

TEST(ModalNode, AMeasuredSpikeOrASmallChangeIsNoStart) {
  // A 5 ms spike of 3 V (shorter than start_hold) and a lasting 0.1 V offset (below
  // start_step) on a noisy 0 V.
  const Observed o = run_on_voltage(measured_voltage(3.0, 0.005, [](double t) { return (t >= 1.0 && t < 1.005 ? 3.0 : 0.0) + (t >= 2.0 ? 0.1 : 0.0); }));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(events_with(o, "voltage"), 0);
  // start_step 0 and start_hold 0: every change of the last digit counts, as before.
  const Observed every = run_on_voltage(measured_voltage(1.0, 0.005, [](double) { return 0.0; }), "{start_step: 0, start_hold: 0}");
  ASSERT_TRUE(every.result.ok) << every.result.error;
  EXPECT_GT(events_with(every, "pred: st"), 100);
}

TEST(ModalNode, TheSchedulesStepsAreAnnouncedAtTheirStepAsBefore) {
  // No `voltage` input: the schedule's clean step (2.68 V from 1 s for 3 s) is a start and a
  // stop at the filter step it begins in, whatever start_step and start_hold say.
  const Observed o = run_pipeline("name: modal_schedule\nduration: 5\nnodes:\n  acc: {kind: test.sequence, params: " +
                                  sequence(2500, 500, [](int) { return 0.0; }, "vector3") +
                                  "}\n  pred: {kind: predict.modal, params: {step_duration: 3, start_step: 5, start_hold: 1}, "
                                  "inputs: {accel: acc/out}}\n");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(events_with(o, "pred: start: voltage 0.000000 -> 2.680000 V"), 1);
  EXPECT_EQ(events_with(o, "pred: stop: voltage 2.680000 -> 0.000000 V"), 1);
}

/// The rig (rig.mflm with `rig_params`) through its sensors into predict.modal (`params`,
/// `inputs`), scored against the rig's truth 0.15 s ahead, for `seconds`.
Observed run_on_rig(const std::string& rig_params, const std::string& params, const std::string& inputs, double seconds = 8,
                    int seed = 1) {
  return run_pipeline("name: modal_rig\nclock: fast\nduration: " + std::to_string(seconds) +
                      "\nseed: " + std::to_string(seed) + "\nnodes:\n"
                      "  rig: {kind: rig.mflm, params: " + rig_params + "}\n"
                      "  accel: {kind: signal.accel_calibration, inputs: {raw: rig/accel}}\n"
                      "  odometry: {kind: odometry.encoder, inputs: {count: rig/encoder}}\n"
                      "  camera: {kind: vision.led_tracker, params: {x_rest: 215, px_per_m: 2602}, inputs: {image: rig/camera}}\n"
                      "  modal: {kind: predict.modal, params: " + params + ", inputs: " + inputs + "}\n"
                      "  eval: {kind: eval.prediction_error, params: {warmup: 0.5}, inputs: {value: modal/prediction, reference: rig/truth}}\n");
}

/// rmse / rms of the truth of the run's `eval` node (1: no better than predicting zero).
double skill(const Observed& o) {
  const auto& m = o.result.metrics.at("eval");
  return m.at("rmse_m").get<double>() / m.at("rms_truth_m").get<double>();
}

/// Every prediction finite, and how many.
std::size_t finite_predictions(const Observed& o) {
  const auto& p = o.topic("modal/prediction");
  for (const auto& m : p) {
    const auto& x = m.as<tipcast::Prediction>();
    if (!std::isfinite(x.value) || !std::isfinite(x.variance)) return 0;
  }
  return p.size();
}

const std::string kAllInputs = "{accel: accel/accel, position: odometry/position, camera: camera/deflection}";

TEST(ModalNode, DrivesBackwardsAsWellAsForwards) {
  // A 4 s step from 1 s, forwards and backwards, the schedule known.
  const Observed forwards = run_on_rig("{voltage: 2.68, step_duration: 4}", "{voltage: 2.68, step_duration: 4}", kAllInputs);
  const Observed backwards = run_on_rig("{voltage: -2.68, step_duration: 4}", "{voltage: -2.68, step_duration: 4}", kAllInputs);
  ASSERT_TRUE(forwards.result.ok) << forwards.result.error;
  ASSERT_TRUE(backwards.result.ok) << backwards.result.error;
  EXPECT_EQ(events_with(backwards, "modal: start: voltage 0.000000 -> -2.680000 V"), 1);
  EXPECT_EQ(events_with(backwards, "modal: stop: voltage -2.680000 -> 0.000000 V"), 1);
  EXPECT_GT(finite_predictions(backwards), 3000u);
  EXPECT_LE(skill(forwards), 0.1);
  EXPECT_LE(skill(backwards), 0.2);
}

TEST(ModalNode, AMeasuredReversalIsOneEventAndPredicted) {
  // Forwards from 1 s, backwards from 4 s, stop at 7 s; the predictor knows only the
  // measured voltage.
  const Observed o = run_on_rig("{voltage_profile: [1, 2.68, 4, -2.68, 7, 0]}", "{}",
                                "{accel: accel/accel, position: odometry/position, camera: camera/deflection, voltage: rig/voltage}", 9);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(events_with(o, "modal: start: voltage"), 1);
  EXPECT_EQ(events_with(o, "modal: reversal: voltage 2.680000 -> -2.680000 V"), 1);
  EXPECT_EQ(events_with(o, "modal: stop: voltage"), 1);
  EXPECT_GT(finite_predictions(o), 3000u);
  EXPECT_LE(skill(o), 0.5);
}

TEST(ModalNode, AMeasuredVoltageWithThePlannedProfileFollowsItOverTheHorizon) {
  // The reversal above, the predictor told the rig's profile as a plan
  // (voltage_lookahead: schedule): it foresees the start, the reversal and the stop within
  // its horizon instead of holding the measured voltage; the events still come from the
  // measured voltage.
  const std::string rig = "{voltage_profile: [1, 2.68, 4, -2.68, 7, 0]}";
  const std::string inputs = "{accel: accel/accel, position: odometry/position, camera: camera/deflection, voltage: rig/voltage}";
  const Observed held = run_on_rig(rig, "{voltage_profile: [1, 2.68, 4, -2.68, 7, 0]}", inputs, 9);
  const Observed planned = run_on_rig(rig, "{voltage_profile: [1, 2.68, 4, -2.68, 7, 0], voltage_lookahead: schedule}", inputs, 9);
  ASSERT_TRUE(held.result.ok) << held.result.error;
  ASSERT_TRUE(planned.result.ok) << planned.result.error;
  EXPECT_EQ(events_with(planned, "modal: reversal: voltage 2.680000 -> -2.680000 V"), 1);
  EXPECT_GT(finite_predictions(planned), 3000u);
  EXPECT_LE(skill(planned), 0.5 * skill(held)) << "held " << skill(held) << ", planned " << skill(planned);
}

// A rig off D.12's table (tuning-04 of pipelines/robustness/tuning.yaml: 1.586 Hz, heavy
// friction, a 35 fps camera; its seed), the drive known. With D.12's priors the guard judges the
// filter's settling on its first frames and predicts zero until the model has shown itself in
// motion (the start it foresees with the wrong period is worse than zero on such rigs); told
// the beam's frequency (identified: a preset) it judges from the settled filter on, and the
// model predicts the first start.
TEST(ModalNode, WithTheFrequencyIdentifiedTheGuardDoesNotJudgeTheSettlingFrames) {
  const std::string rig =
      "{platform_mass: 1.219, torque_constant: 0.1122, emf_constant: 0.4425, backlash: 0.04132, rolling_static: 0.05047, "
      "rolling_coulomb: 0.02915, rolling_viscous: 0.003171, first_mode_frequency: 1.586, damping_ratio: 0.02386, "
      "camera_lag_mean: 0.074, camera_fps_min: 34.96, camera_fps_max: 36.8, voltage_profile: [1.0, 1.857, 4.0, 0]}";
  const Observed priors = run_on_rig(rig, "{voltage_profile: [1.0, 1.857, 4.0, 0]}", kAllInputs, 4, 104);
  const Observed identified = run_on_rig(rig, "{voltage_profile: [1.0, 1.857, 4.0, 0], frequency: 9.965}", kAllInputs, 4, 104);
  ASSERT_TRUE(priors.result.ok) << priors.result.error;
  ASSERT_TRUE(identified.result.ok) << identified.result.error;
  EXPECT_EQ(events_with(priors, "exceeds zero's"), 1) << "the settling judged: zero until the model fits";
  EXPECT_EQ(events_with(identified, "guard:"), 0);
  EXPECT_LE(skill(identified), 0.15);
  EXPECT_LE(skill(identified), 0.25 * skill(priors));
}

TEST(ModalNode, ALinearProfilesRampIsOneStartNotAnEventPerStep) {
  // The schedule only (no voltage input): 0 V ramping to 2.5 V from 0.5 s to 2.5 s, held.
  const std::string profile = "voltage_profile: [0.5, 0, 2.5, 2.5, 3.5, 2.5], profile_interpolation: linear";
  const Observed o = run_on_rig("{" + profile + "}", "{" + profile + "}", "{accel: accel/accel, position: odometry/position}", 4);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_GE(events_with(o, "modal: start: voltage"), 1);
  EXPECT_LE(events_with(o, "modal: start: voltage") + events_with(o, "modal: stop: voltage"), 15)
      << "at least start_step (0.2 V) a change: the 2.5 V ramp is a dozen steps at most, not 1000";
}

TEST(ModalNode, RunsWithoutAnAccelerometer) {
  const Observed o = run_on_rig("{voltage: 2.68, step_duration: 4}", "{voltage: 2.68, step_duration: 4}",
                                "{position: odometry/position, camera: camera/deflection}");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_GT(finite_predictions(o), 3000u);
  EXPECT_EQ(events_with(o, "modal: no accelerometer sample for accel_timeout (0.1 s): the filter steps on the other inputs' clock"), 1);
  EXPECT_LE(skill(o), 0.2);
}

TEST(ModalNode, RunsWithoutAnEncoder) {
  const Observed o = run_on_rig("{voltage: 2.68, step_duration: 4}", "{voltage: 2.68, step_duration: 4}",
                                "{accel: accel/accel, camera: camera/deflection}");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_GT(finite_predictions(o), 3000u);
  EXPECT_LE(skill(o), 0.2);
}

TEST(ModalNode, RunsOnTheCameraAlone) {
  const Observed o = run_on_rig("{voltage: 2.68, step_duration: 4}", "{voltage: 2.68, step_duration: 4}", "{camera: camera/deflection}");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_GT(finite_predictions(o), 3000u);
  EXPECT_LE(skill(o), 0.2);
}

TEST(ModalNode, TheGuardLeavesAFittingModelAlone) {
  // From the start (the filter's priors before the first camera frame) through a start.
  const Observed on = run_on_rig("{voltage: 2.68, step_start: 0.5, step_duration: 4}", "{voltage: 2.68, step_start: 0.5, step_duration: 4, guard: true}", kAllInputs, 3);
  const Observed off = run_on_rig("{voltage: 2.68, step_start: 0.5, step_duration: 4}", "{voltage: 2.68, step_start: 0.5, step_duration: 4, guard: false}", kAllInputs, 3);
  ASSERT_TRUE(on.result.ok) << on.result.error;
  ASSERT_TRUE(off.result.ok) << off.result.error;
  const auto& a = on.topic("modal/prediction");
  const auto& b = off.topic("modal/prediction");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i].as<tipcast::Prediction>().value, b[i].as<tipcast::Prediction>().value) << i;
  EXPECT_EQ(events_with(on, "modal: guard:"), 0);
  EXPECT_EQ(on.result.metrics.at("modal").at("guard_fallback_share").get<double>(), 0.0);
  EXPECT_GT(on.result.metrics.at("modal").at("guard_scored").get<std::int64_t>(), 1000);
  EXPECT_EQ(off.result.metrics.count("modal"), 0u) << "no guard figures when it is off";
  const Observed by_default = run_on_rig("{voltage: 2.68, step_duration: 4}", "{voltage: 2.68, step_duration: 4}", kAllInputs, 1);
  ASSERT_TRUE(by_default.result.ok) << by_default.result.error;
  ASSERT_EQ(by_default.result.metrics.count("modal"), 1u) << "on by default, as on every predictor";
  EXPECT_EQ(by_default.result.metrics.at("modal").at("guard_fallback_share").get<double>(), 0.0);
  EXPECT_EQ(by_default.result.metrics.at("modal").at("guard_clamped").get<std::int64_t>(), 0) << "a start the model foresees is not cut";
}

TEST(ModalNode, GuardedItFallsBackWhenItsModelIsWrongAndSaysSo) {
  // The frequency prior 40 % low and held (omega_sd 0, and no acquisition: it would find the
  // beam's frequency again, after which the model is no longer wrong): the model's phase
  // drifts off the camera's; the guard says so once per change and its predictions score
  // better (skill 0.86 against 1.70 bare).
  const std::string wrong = "{voltage: 2.68, step_duration: 4, frequency: 9.6, omega_sd: 0, acquire_frequency: false";
  const Observed guarded = run_on_rig("{voltage: 2.68, step_duration: 4}", wrong + ", guard: true}", kAllInputs);
  const Observed bare = run_on_rig("{voltage: 2.68, step_duration: 4}", wrong + ", guard: false}", kAllInputs);
  ASSERT_TRUE(guarded.result.ok) << guarded.result.error;
  ASSERT_TRUE(bare.result.ok) << bare.result.error;
  EXPECT_GE(events_with(guarded, "modal: guard: the model's recent error"), 1);
  EXPECT_EQ(events_with(bare, "modal: guard:"), 0);
  const auto& m = guarded.result.metrics.at("modal");
  EXPECT_GT(m.at("guard_fallback_share").get<double>(), 0.0);
  EXPECT_GT(m.at("guard_scored").get<std::int64_t>(), 1000);
  EXPECT_LT(skill(guarded), skill(bare)) << "bare " << skill(bare);
  EXPECT_GT(finite_predictions(guarded), 3000u);
}

/// predict.modal on a clean measured step of 2.68 V from 0.5 s (1 kHz), no other input: the
/// model alone, run on the voltage's clock.
Observed run_model_alone(const std::string& params) {
  return run_pipeline("name: modal_model\nduration: 4\nnodes:\n  volts: {kind: test.sequence, params: " +
                      sequence(4000, 1000, [](int i) { return i + 1 >= 500 ? 2.68 : 0.0; }) +
                      "}\n  pred: {kind: predict.modal, params: " + params + ", inputs: {voltage: volts/out}}\n");
}

/// The largest |prediction| with its target time in [from, to).
double largest_prediction(const Observed& o, double from, double to) {
  double m = 0.0;
  for (const auto& msg : o.topic("pred/prediction")) {
    const auto& p = msg.as<tipcast::Prediction>();
    const double t = tipcast::time_to_seconds(p.t_target);
    if (t >= from && t < to) m = std::max(m, std::abs(p.value));
  }
  return m;
}

double first_frequency(const Observed& o) {
  const auto& f = o.topic("pred/frequency");
  return f.empty() ? 0.0 : f.front().as<tipcast::Scalar>().value;
}

TEST(ModalNode, IdentifiedFrequencyDampingAndForcingGainReplaceThePriors) {
  const Observed prior = run_model_alone("{}");
  const Observed identified = run_model_alone("{frequency: 12.5}");
  const Observed gain = run_model_alone("{forcing_gain: 3.0}");
  const Observed damped = run_model_alone("{damping: 0.3}");
  for (const Observed* o : {&prior, &identified, &gain, &damped}) ASSERT_TRUE(o->result.ok) << o->result.error;
  EXPECT_NEAR(first_frequency(prior), 16.0719862410150, 1e-9) << "D.12 for the 107 g beam";
  EXPECT_NEAR(first_frequency(identified), 12.5, 1e-9);
  // Nothing measures the beam here: its deflection is the model's, proportional to the gain.
  const double g0 = tipcast::predict::cantilever_tip_participation(0.107, 0.0075);
  const double w0 = largest_prediction(prior, 0.5, 1.5);
  ASSERT_GT(w0, 1e-4);
  EXPECT_NEAR(largest_prediction(gain, 0.5, 1.5) / w0, 3.0 / g0, 1e-6 * 3.0 / g0);
  // zeta 0.3 rings down within a second; D.12's 0.0135 keeps most of its swing.
  EXPECT_LT(largest_prediction(damped, 3.0, 4.0), 0.01 * largest_prediction(prior, 3.0, 4.0));
}

TEST(ModalNode, APresetsModalSectionFillsWhatThePipelineDoesNotGive) {
  tipcast_test::TempDir dir;
  const auto preset = (dir / "rig.yaml").string();
  tipcast_test::write_file(preset,
                           "identified:\n  frequency: {value: 12.5, standard_error: 0.1}\n"
                           "motor: {ke: 0.5}\n"
                           "modal:\n  frequency: 12.5\n  damping: 0.3\n"
                           "fusion: {camera_lag: 0.1}\n");
  const Observed filled = run_model_alone("{preset: " + preset + "}");
  const Observed given = run_model_alone("{preset: " + preset + ", frequency: 14.0}");
  const Observed damped = run_model_alone("{frequency: 12.5, damping: 0.3}");
  for (const Observed* o : {&filled, &given, &damped}) ASSERT_TRUE(o->result.ok) << o->result.error;
  EXPECT_NEAR(first_frequency(filled), 12.5, 1e-9);
  EXPECT_NEAR(first_frequency(given), 14.0, 1e-9) << "the pipeline's value wins";
  const auto& a = filled.topic("pred/prediction");
  const auto& b = damped.topic("pred/prediction");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_EQ(a[i].as<tipcast::Prediction>().value, b[i].as<tipcast::Prediction>().value) << "the preset's damping as if given, " << i;
}

TEST(ModalNode, ABadPresetIsRefusedAtItsLine) {
  tipcast_test::TempDir dir;
  const auto errors = [&](const std::string& text) {
    const auto file = (dir / "p.yaml").string();
    tipcast_test::write_file(file, text);
    return tipcast_test::build_errors("name: bad\nduration: 1\nnodes:\n  pred: {kind: predict.modal, params: {preset: " + file + "}}\n");
  };
  const std::string p = (dir / "p.yaml").string();
  const std::string section = errors("modal: {frequency: 12}\nrotor:\n  x: 1\n");
  EXPECT_NE(section.find(p + ":2:1: unknown section 'rotor' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)"),
            std::string::npos) << section;
  EXPECT_EQ(section.rfind("test.yaml:4:", 0), 0u) << "at the pipeline's `preset`: " << section;
  const std::string key = errors("modal:\n  frequency: 12\n  frequncy: 3\n");
  EXPECT_NE(key.find(p + ":3:3: unknown parameter 'frequncy' in section 'modal'"), std::string::npos) << key;
  const std::string range = errors("modal:\n  damping: 2\n");
  EXPECT_NE(range.find(p + ":2:12: parameter 'damping' must be at most 1"), std::string::npos) << range;
  const std::string type = errors("modal: {motor_gain: fast}\n");
  EXPECT_NE(type.find(p + ":1:21: parameter 'motor_gain' expects"), std::string::npos) << type;
  const std::string itself = errors("modal: {preset: other.yaml}\n");
  EXPECT_NE(itself.find("unknown parameter 'preset'"), std::string::npos) << itself;
  const std::string missing = tipcast_test::build_errors("name: bad\nduration: 1\nnodes:\n  pred: {kind: predict.modal, params: {preset: " +
                                                         (dir / "none.yaml").string() + "}}\n");
  EXPECT_NE(missing.find("does not exist"), std::string::npos) << missing;
}

}  // namespace
