// `preset: FILE` on the predictors that run the thesis's model ahead (issue 19):
// predict.model_based and predict.ekf_model_based take the preset's model sections (motor,
// vehicle, beam, payload, read by models::load_preset_file as model.mflm reads them) for the
// model run ahead and its `modal:` section's first mode (frequency, damping, forcing_gain)
// for the beam's horizon (predictor_support.hpp, ModelAheadParams::load_preset). Checked
// against a model and a horizon built here from the same constants; the pipeline's own
// `payload` wins; a bad preset is refused at FILE:LINE:COL; a preset of the thesis's
// constants (or none) leaves every prediction bit-identical on a short rig run.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/models/beam.hpp"
#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/predict/horizon.hpp"

namespace {

namespace models = tipcast::models;
using tipcast::predict::Mat2;
using tipcast::Message;
using tipcast::Prediction;
using tipcast::Time;
using tipcast::predict::BeamHorizon;
using tipcast::predict::BeamHorizonParams;
using tipcast::predict::ModelLookahead;
using tipcast::predict::Vec2;
using tipcast_test::Observed;
using tipcast_test::yaml_list;

constexpr double kGrid = 1e-3, kHorizon = 0.15;

/// A rig's preset as `tipcast identify rig` writes one (an identified table, the payload, the
/// first mode in `modal:`, fusion's), plus a motor constant of another motor.
const char* kRigPreset =
    "identified:\n  frequency: {value: 11.0, std_error: 0.01, unit: rad/s}\n"
    "motor:\n  ke: 0.40\n"
    "payload:\n  payload: 0.02\n"
    "modal:\n  frequency: 11.0\n  damping: 0.03\n  forcing_gain: 1.2\n  motor_gain: 0.05\n"
    "fusion:\n  beam_frequency: 11.0\n";

/// The drive both runs know in advance: 2.68 V from 0.2 s.
models::VoltageSchedule drive() {
  models::VoltageSchedule s;
  s.voltage = 2.68;
  s.step_start = 0.2;
  s.step_duration = 10.0;
  return s;
}
const std::string kDriveParams = "voltage: 2.68, step_start: 0.2, step_duration: 10.0, guard: false";

/// The grid point at or before t (as the predictors take it).
std::size_t step_of(Time t) { return static_cast<std::size_t>(std::max(0.0, std::floor(tipcast::time_to_seconds(t) / kGrid))); }

/// The horizon's forced response S(k) by the naive sum over a(k) .. a(k + j - 1).
Vec2 naive_forcing(const BeamHorizon& h, ModelLookahead& model, std::size_t k) {
  std::deque<double> window;
  for (std::size_t i = 0; i < h.steps(); ++i) window.push_back(model.acceleration(k + i));
  return h.naive_forcing(window);
}

/// The model run ahead with `p` (payload `payload`) and the horizon of (omega, zeta, kappa).
models::MflmParams with_payload(models::MflmParams p, double payload) {
  p.beam.payload = payload;
  return p;
}
BeamHorizonParams horizon_of(double omega, double zeta, double kappa) {
  BeamHorizonParams h;
  h.omega = omega;
  h.zeta = zeta;
  h.kappa = kappa;
  h.grid = kGrid;
  h.horizon = kHorizon;
  return h;
}
struct Reference {
  ModelLookahead model;
  BeamHorizon horizon;
  Reference(const models::MflmParams& p, double payload, double omega, double zeta, double kappa)
      : model(with_payload(p, payload), drive().voltage_function(), kGrid), horizon(horizon_of(omega, zeta, kappa)) {}
};

/// The thesis's beam horizon constants for a payload: D.12's frequency, 0.0135, eq. 3.128's m / M.
double thesis_kappa(double payload) {
  models::BeamParams b;
  b.payload = payload;
  const auto eq = models::beam_equation(b);
  return eq.forcing_mass / eq.modal_mass;
}

/// Estimates (value 5 mm sin 2 Hz, rate 0) at 100 Hz for 1.5 s into predict.ekf_model_based
/// nodes with the given params ("{...}" each, by name).
Observed run_ekf(const std::vector<std::pair<std::string, std::string>>& nodes) {
  const int n = 150;
  std::string yaml = "name: ekf_preset\nduration: 1.5\nnodes:\n  est: {kind: test.sequence, params: {type: estimate, t: " +
                     yaml_list(n, [](int i) { return (i + 1) * 0.01; }) +
                     ", value: " + yaml_list(n, [](int i) { return 0.005 * std::sin(2 * M_PI * 2.0 * (i + 1) * 0.01); }) + "}}\n";
  for (const auto& [name, params] : nodes)
    yaml += "  " + name + ": {kind: predict.ekf_model_based, params: {" + kDriveParams + (params.empty() ? "" : ", " + params) +
            "}, inputs: {estimate: est/out}}\n";
  return tipcast_test::run_pipeline(yaml);
}

std::vector<double> values(const std::vector<Message>& messages) {
  std::vector<double> v;
  for (const auto& m : messages) v.push_back(m.as<Prediction>().value);
  return v;
}

}  // namespace

/// Type 4: x(t + h) = Phi(h) [w, w'] + S(t), Phi and S of the preset's first mode, S driven by
/// the platform model with the preset's motor constant and payload: the node's predictions
/// are those of a model and horizon built here from the same constants; without the preset
/// they are the thesis's (D.12's frequency, 0.0135, m / M, the thesis's motor).
TEST(ModelAheadPreset, EkfModelBasedTakesThePresetsModelAndFirstMode) {
  tipcast_test::TempDir dir;
  const auto preset = (dir / "rig.preset.yaml").string();
  tipcast_test::write_file(preset, kRigPreset);
  const Observed o = run_ekf({{"identified", "type: 4, preset: " + preset}, {"thesis", "type: 4"}});
  ASSERT_TRUE(o.result.ok) << o.result.error;

  const models::ModelPreset read = models::load_preset_file(preset);
  ASSERT_EQ(read.values.motor.ke, 0.40);
  Reference identified(read.values, 0.02, 11.0, 0.03, 1.2);
  Reference thesis(models::MflmParams{}, 0.0, models::d12_natural_frequency(models::kD12BeamMass), 0.0135, thesis_kappa(0.0));
  const auto& a = o.topic("identified/prediction");
  const auto& b = o.topic("thesis/prediction");
  ASSERT_EQ(a.size(), 150u);
  ASSERT_EQ(b.size(), 150u);
  double largest_difference = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double w = 0.005 * std::sin(2 * M_PI * 2.0 * (i + 1) * 0.01);
    const std::size_t k = step_of(a[i].t);
    for (Reference* r : {&identified, &thesis}) {
      const Vec2 x = r->horizon.transition(r->horizon.horizon()) * Vec2(w, 0.0) + naive_forcing(r->horizon, r->model, k);
      const double got = (r == &identified ? a : b)[i].as<Prediction>().value;
      ASSERT_NEAR(got, x(0), 1e-12) << (r == &identified ? "identified " : "thesis ") << i;
    }
    largest_difference = std::max(largest_difference, std::abs(a[i].as<Prediction>().value - b[i].as<Prediction>().value));
  }
  EXPECT_GT(largest_difference, 1e-3) << "the preset's beam is not the thesis's: 11 against 16.07 rad/s";
}

/// A preset without a first mode but with another beam (shorter and denser: another mass):
/// the model run ahead has that beam, the horizon D.12's frequency and 0.0135 with eq.
/// 3.128's forcing m / M of that beam with the 30 g payload.
TEST(ModelAheadPreset, APresetsBeamWithoutAFirstModeGivesTheHorizonItsForcing) {
  tipcast_test::TempDir dir;
  const auto preset = (dir / "beam.yaml").string();
  tipcast_test::write_file(preset, "beam:\n  beam_length: 0.45\n  density: 9000\n");
  const Observed o = run_ekf({{"beam", "type: 4, payload: 0.03, preset: " + preset}});
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const models::MflmParams p = models::load_preset_file(preset).values;
  models::BeamParams b = p.beam;
  b.payload = 0.03;
  const auto eq = models::beam_equation(b);
  ASSERT_GT(std::abs(eq.forcing_mass / eq.modal_mass - thesis_kappa(0.03)), 0.02) << "another beam mass, another m / M";
  Reference r(p, 0.03, models::d12_natural_frequency(models::kD12BeamMass + 0.03), 0.0135, eq.forcing_mass / eq.modal_mass);
  const auto& a = o.topic("beam/prediction");
  ASSERT_EQ(a.size(), 150u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double w = 0.005 * std::sin(2 * M_PI * 2.0 * (i + 1) * 0.01);
    const Vec2 x = r.horizon.transition(r.horizon.horizon()) * Vec2(w, 0.0) + naive_forcing(r.horizon, r.model, step_of(a[i].t));
    ASSERT_NEAR(a[i].as<Prediction>().value, x(0), 1e-12) << i;
  }
}

/// Type 3 carries the estimate by the free response alone: Phi of the preset's frequency and
/// damping (the forcing gain and the model do not enter).
TEST(ModelAheadPreset, EkfType3CarriesTheEstimateByThePresetsFreeResponse) {
  tipcast_test::TempDir dir;
  const auto preset = (dir / "rig.preset.yaml").string();
  tipcast_test::write_file(preset, kRigPreset);
  const Observed o = run_ekf({{"identified", "type: 3, preset: " + preset}});
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const BeamHorizon h(horizon_of(11.0, 0.03, 1.2));
  const Mat2 phi = h.transition(h.horizon());
  const auto& a = o.topic("identified/prediction");
  ASSERT_EQ(a.size(), 150u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double w = 0.005 * std::sin(2 * M_PI * 2.0 * (i + 1) * 0.01);
    ASSERT_EQ(a[i].as<Prediction>().value, (phi * Vec2(w, 0.0))(0)) << i;
  }
}

/// D.13: w(t + h) = dlate + [w_model(t + h) - w_model(t)]. With the preset's first mode,
/// w_model is that mode driven by the platform model's acceleration (with the preset's motor
/// and payload); dlate is the camera's in both nodes, so their difference is the difference
/// of the modelled changes, each computed here from the same constants.
TEST(ModelAheadPreset, ModelBasedTakesThePresetsModelAndFirstMode) {
  tipcast_test::TempDir dir;
  const auto preset = (dir / "rig.preset.yaml").string();
  tipcast_test::write_file(preset, kRigPreset);
  const int n = 45;  // 1.5 s of camera frames at 30 fps, a 5 mm 2 Hz swing
  const std::string camera = "{t: " + yaml_list(n, [](int i) { return (i + 1) / 30.0; }) +
                             ", value: " + yaml_list(n, [](int i) { return 0.005 * std::sin(2 * M_PI * 2.0 * (i + 1) / 30.0); }) + "}";
  const Observed o = tipcast_test::run_pipeline("name: mbp_preset\nduration: 1.5\nnodes:\n  cam: {kind: test.sequence, params: " + camera +
                                                "}\n  identified: {kind: predict.model_based, params: {" + kDriveParams + ", preset: " +
                                                preset + "}, inputs: {camera: cam/out}}\n  thesis: {kind: predict.model_based, params: {" +
                                                kDriveParams + "}, inputs: {camera: cam/out}}\n");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  Reference identified(models::load_preset_file(preset).values, 0.02, 11.0, 0.03, 1.2);
  ModelLookahead thesis(models::MflmParams{}, drive().voltage_function(), kGrid);
  const auto& a = o.topic("identified/prediction");
  const auto& b = o.topic("thesis/prediction");
  ASSERT_EQ(a.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(b.size(), a.size());
  Vec2 mode = Vec2::Zero();  // the identified mode from rest, at grid point k
  std::size_t k = 0;
  double largest_change = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (const std::size_t to = step_of(a[i].t); k < to; ++k)
      mode = identified.horizon.phi() * mode + identified.horizon.gamma() * identified.model.acceleration(k);
    const Vec2 ahead = identified.horizon.transition(identified.horizon.horizon()) * mode + naive_forcing(identified.horizon, identified.model, k);
    const double mode_change = ahead(0) - mode(0);
    const Time target = a[i].t + tipcast::seconds_to_time(identified.horizon.horizon());
    const double thesis_change = thesis.deflection(step_of(target)) - thesis.deflection(step_of(a[i].t));
    ASSERT_NEAR(a[i].as<Prediction>().value - b[i].as<Prediction>().value, mode_change - thesis_change, 1e-12) << i;
    largest_change = std::max(largest_change, std::abs(mode_change - thesis_change));
  }
  EXPECT_GT(largest_change, 2e-4) << "the identified mode's change is not the thesis beam's";
}

/// The preset's payload fills `payload` when the pipeline does not set it; set, the
/// pipeline's wins (the preset's other values still apply).
TEST(ModelAheadPreset, ThePipelinesPayloadWinsOverThePresets) {
  tipcast_test::TempDir dir;
  const auto with_payload = (dir / "with.yaml").string();
  const auto without_payload = (dir / "without.yaml").string();
  tipcast_test::write_file(with_payload, kRigPreset);
  tipcast_test::write_file(without_payload, "motor:\n  ke: 0.40\nmodal:\n  frequency: 11.0\n  damping: 0.03\n  forcing_gain: 1.2\n");
  const Observed o = run_ekf({{"filled", "preset: " + with_payload},
                              {"as_filled", "preset: " + without_payload + ", payload: 0.02"},
                              {"given", "preset: " + with_payload + ", payload: 0.05"},
                              {"as_given", "preset: " + without_payload + ", payload: 0.05"}});
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(values(o.topic("filled/prediction")), values(o.topic("as_filled/prediction"))) << "the preset's 20 g, as if given";
  EXPECT_EQ(values(o.topic("given/prediction")), values(o.topic("as_given/prediction"))) << "the pipeline's 50 g wins";
  EXPECT_NE(values(o.topic("filled/prediction")), values(o.topic("given/prediction")));
}

/// A bad preset is refused when the pipeline is built, at the preset's FILE:LINE:COL (the
/// shared readers' messages), and at the pipeline's `preset` line.
TEST(ModelAheadPreset, ABadPresetIsRefusedAtItsLine) {
  tipcast_test::TempDir dir;
  const std::string p = (dir / "p.yaml").string();
  for (const char* kind : {"predict.model_based", "predict.ekf_model_based"}) {
    SCOPED_TRACE(kind);
    const auto errors = [&](const std::string& text) {
      tipcast_test::write_file(p, text);
      return tipcast_test::build_errors("name: bad\nduration: 1\nnodes:\n  pred: {kind: " + std::string(kind) + ", params: {preset: " + p + "}}\n");
    };
    const std::string damping = errors("modal:\n  damping: -1\n");
    EXPECT_NE(damping.find(p + ":2:12: parameter 'damping' must be at least 0"), std::string::npos) << damping;
    EXPECT_EQ(damping.rfind("test.yaml:4:", 0), 0u) << "at the pipeline's `preset`: " << damping;
    const std::string key = errors("modal:\n  frequency: 12\n  frequncy: 3\n");
    EXPECT_NE(key.find(p + ":3:3: unknown parameter 'frequncy' in section 'modal'"), std::string::npos) << key;
    const std::string constant = errors("payload: {payload: 0.01}\nmotor:\n  kee: 0.5\n");
    EXPECT_NE(constant.find(p + ":3:3: unknown constant 'kee' in section 'motor'"), std::string::npos) << constant;
    const std::string section = errors("modal: {frequency: 12}\nrotor:\n  x: 1\n");
    EXPECT_NE(section.find(p + ":2:1: unknown section 'rotor'"), std::string::npos) << section;
    const std::string payload = errors("payload:\n  payload: 5\n");  // model.mflm takes up to 10 kg, a predictor 1 kg
    EXPECT_NE(payload.find(p + ":2:12: parameter 'payload' must be at most 1"), std::string::npos) << payload;
    const std::string missing = tipcast_test::build_errors("name: bad\nduration: 1\nnodes:\n  pred: {kind: " + std::string(kind) +
                                                           ", params: {preset: " + (dir / "none.yaml").string() + "}}\n");
    EXPECT_NE(missing.find("does not exist"), std::string::npos) << missing;
  }
}

/// A short run of the thesis's rig (rig.mflm, camera tracker, fusion.ekf types 3 and 4, 3 s,
/// the step at 1 s): each predictor with the thesis's constants as a preset
/// (plugins/models/presets/thesis.yaml: model sections only, no first mode) predicts exactly
/// what it predicts with none.
TEST(ModelAheadPreset, TheThesisPresetOrNoneGiveTheSamePredictionsBitForBit) {
  const std::string thesis = (tipcast_test::source_dir() / "plugins/models/presets/thesis.yaml").string();
  std::string yaml =
      "name: rig_preset\nclock: fast\nduration: 3\nseed: 1\nnodes:\n"
      "  rig: {kind: rig.mflm, params: {voltage: 2.68, step_start: 1.0, step_duration: 10.0}}\n"
      "  accel: {kind: signal.accel_calibration, inputs: {raw: rig/accel}}\n"
      "  odometry: {kind: odometry.encoder, inputs: {count: rig/encoder}}\n"
      "  camera: {kind: vision.led_tracker, params: {x_rest: 215, px_per_m: 2602}, inputs: {image: rig/camera}}\n"
      "  fusion3: {kind: fusion.ekf, params: {type: 3}, inputs: {accel: accel/accel, camera: camera/deflection, velocity: odometry/velocity}}\n";
  for (const std::string suffix : {"", "_preset"}) {
    const std::string preset = suffix.empty() ? "" : ", preset: " + thesis;
    yaml += "  mbp" + suffix + ": {kind: predict.model_based, params: {voltage: 2.68" + preset +
            "}, inputs: {camera: camera/deflection, voltage: rig/voltage}}\n";
    yaml += "  ekf3" + suffix + ": {kind: predict.ekf_model_based, params: {type: 3" + preset +
            "}, inputs: {estimate: fusion3/estimate, voltage: rig/voltage, camera: camera/deflection}}\n";
    yaml += "  ekf4" + suffix + ": {kind: predict.ekf_model_based, params: {type: 4" + preset +
            "}, inputs: {estimate: fusion3/estimate, camera: camera/deflection}}\n";
  }
  const Observed o = tipcast_test::run_pipeline(yaml);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  for (const char* node : {"mbp", "ekf3", "ekf4"}) {
    SCOPED_TRACE(node);
    const auto& a = o.topic(std::string(node) + "/prediction");
    const auto& b = o.topic(std::string(node) + "_preset/prediction");
    ASSERT_GT(a.size(), 50u);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].t, b[i].t) << i;
      ASSERT_EQ(a[i].as<Prediction>().value, b[i].as<Prediction>().value) << i;
      ASSERT_EQ(a[i].as<Prediction>().variance, b[i].as<Prediction>().variance) << i;
    }
  }
}
