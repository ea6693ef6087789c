// The model node kinds' parameters are their structs' descriptions (issue 18): names,
// order, types, defaults, ranges, units and texts; a preset fills what the pipeline leaves
// unset; validate() refuses a vehicle whose wheelbase is not x_rear + x_front.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/models/mflm_model.hpp"
#include "tipcast/models/vibration_fit.hpp"
#include "tipcast/plugin_registry.hpp"
#include "tipcast/sdk/node.hpp"

namespace models = tipcast::models;
using tipcast::ParamSpec;

namespace {

struct Expected {
  std::vector<ParamSpec> params;
  std::vector<std::string> groups;  ///< the group of each struct, in order
};

template <class S>
void add(Expected& e, const std::string& group) {
  for (const auto& f : tipcast::fields_of<S>().fields()) {
    ParamSpec spec = f.spec;
    spec.group = group;
    e.params.push_back(spec);
  }
  e.groups.push_back(group);
}

/// The node-only parameters: `preset`, and vibration_fit's window.
ParamSpec string_param(const std::string& name, const std::string& group) {
  ParamSpec p;
  p.name = name;
  p.type = tipcast::ParamType::string;
  p.default_value = std::string();
  p.group = group;
  return p;
}

void expect_schema(const std::string& kind, const Expected& expected, const std::vector<std::string>& node_only = {}) {
  SCOPED_TRACE(kind);
  const auto* info = tipcast_test::test_registry().find(kind);
  ASSERT_TRUE(info);
  tipcast::NodeSpec spec;
  auto node = tipcast_test::test_registry().create(*info, spec);
  ASSERT_TRUE(node);
  ASSERT_EQ(spec.params().size(), expected.params.size() + node_only.size());
  std::size_t k = 0;
  for (const ParamSpec& got : spec.params()) {
    if (std::find(node_only.begin(), node_only.end(), got.name) != node_only.end()) continue;
    const ParamSpec& want = expected.params.at(k++);
    SCOPED_TRACE(want.name);
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.type, want.type);
    EXPECT_EQ(tipcast::param_value_text(got.default_value), tipcast::param_value_text(want.default_value));
    EXPECT_EQ(got.min, want.min);
    EXPECT_EQ(got.max, want.max);
    EXPECT_EQ(got.unit, want.unit);
    EXPECT_EQ(got.runtime, want.runtime);
    if (want.type != tipcast::ParamType::string) EXPECT_EQ(got.description, want.description);
    EXPECT_EQ(got.group, want.group);
    EXPECT_EQ(tipcast::check_param_value(got, got.default_value), std::nullopt);
  }
  std::vector<std::string> groups;
  for (const auto& g : spec.param_groups()) groups.push_back(g.name);
  std::vector<std::string> want_groups = expected.groups;
  EXPECT_EQ(groups.size(), want_groups.size() + (node_only.empty() ? 0 : 1));
  EXPECT_FALSE(spec.check_groups({}));
}

std::vector<std::string> names(const std::string& kind) {
  tipcast::NodeSpec spec;
  auto node = tipcast_test::test_registry().create(*tipcast_test::test_registry().find(kind), spec);
  std::vector<std::string> out;
  for (const ParamSpec& p : spec.params()) out.push_back(p.name);
  return out;
}

}  // namespace

TEST(ModelSchema, EachKindDeclaresTheStructsOfItsConstants) {
  Expected platform, mflm, beam, fit;
  platform.params.push_back(string_param("preset", "preset"));
  platform.groups.push_back("preset");
  add<models::MotorConstants>(platform, "motor (Table 4.4)");
  add<models::LoadTorqueParams>(platform, "load torque (D.11)");
  add<models::VehicleParams>(platform, "vehicle (Table 5.3)");
  mflm = platform;
  add<models::TipPayload>(platform, "tip payload");
  add<models::BeamParams>(mflm, "beam (Table 5.1)");
  add<models::TipPayload>(mflm, "tip payload");
  beam.params.push_back(string_param("preset", "preset"));
  beam.groups.push_back("preset");
  add<models::BeamParams>(beam, "beam (Table 5.1)");
  add<models::TipPayload>(beam, "tip payload");
  add<models::VibrationFitOptions>(fit, "fit");
  fit.params.push_back(string_param("preset", "preset"));
  fit.groups.push_back("preset");
  add<models::BeamParams>(fit, "beam (Table 5.1)");
  expect_schema("model.platform", platform);
  expect_schema("model.mflm", mflm);
  expect_schema("model.beam", beam);
  expect_schema("model.vibration_fit", fit, {"window", "every"});
}

TEST(ModelSchema, TheParameterNamesAreThoseOfThePipelines) {
  // The names pipelines and presets use (before issue 18 they came from one table); only
  // dead_zone moved, from last to after the load torque it is about.
  const std::vector<std::string> motor = {"ke", "resistance", "ki", "inductance", "motor_inertia", "viscous",
                                          "extra_load_torque", "load_accel", "dead_zone"};
  const std::vector<std::string> vehicle = {"mass", "gravity", "mu_drive", "mu_caster", "x_rear", "x_front",
                                            "wheelbase", "cg_height", "wheel_radius", "caster_radius", "axle_radius"};
  const std::vector<std::string> beam = {"youngs_modulus", "beam_width", "beam_thickness", "beam_length", "density", "beam_damping"};
  auto join = [](std::initializer_list<std::vector<std::string>> parts) {
    std::vector<std::string> all;
    for (const auto& p : parts) all.insert(all.end(), p.begin(), p.end());
    return all;
  };
  EXPECT_EQ(names("model.platform"), join({{"preset"}, motor, vehicle, {"payload"}}));
  EXPECT_EQ(names("model.mflm"), join({{"preset"}, motor, vehicle, beam, {"payload"}}));
  EXPECT_EQ(names("model.beam"), join({{"preset"}, beam, {"payload"}}));
  EXPECT_EQ(names("model.vibration_fit"), join({{"window", "every", "min_r2", "preset"}, beam}));
}

TEST(ModelSchema, AWheelbaseThatIsNotTheTwoDistancesIsRefused) {
  const std::string errors = tipcast_test::build_errors(R"(
name: bad_wheelbase
nodes:
  v: {kind: basic.signal, params: {shape: constant}}
  m: {kind: model.platform, params: {x_rear: 0.1}, inputs: {voltage: v/out}}
)");
  EXPECT_NE(errors.find("wheelbase"), std::string::npos) << errors;
  EXPECT_NE(errors.find("x_rear + x_front"), std::string::npos) << errors;
  // Moving the centre of gravity along the same wheelbase is fine.
  EXPECT_EQ(tipcast_test::build_errors(R"(
name: moved_cg
nodes:
  v: {kind: basic.signal, params: {shape: constant}}
  m: {kind: model.platform, params: {x_rear: 0.1, x_front: 0.13}, inputs: {voltage: v/out}}
)"),
            "");
}

// The struct rule judges the values the node ends up with: a pipeline may give part of a
// combination and a preset the rest (x_front here), and it builds; the same overrides
// without the preset break the rule and are refused at the field.
TEST(ModelSchema, APresetCompletesACombinationThePipelineGivesInPart) {
  tipcast_test::TempDir dir;
  tipcast_test::write_file(dir / "long.yaml", "vehicle: {x_front: 0.15}\n");
  const std::string file = (dir / "p.yaml").string();
  const auto graph = tipcast_test::build_pipeline(R"(
name: preset_completes
nodes:
  v: {kind: basic.signal, params: {shape: constant}}
  m: {kind: model.platform, params: {preset: long.yaml, x_rear: 0.11, wheelbase: 0.26}, inputs: {voltage: v/out}}
)",
                                                  file);
  bool checked = false;
  for (const auto& n : graph.nodes) {
    if (n.name != "m") continue;
    EXPECT_EQ(std::get<double>(n.param_values.at("x_front")), 0.15);
    EXPECT_EQ(std::get<double>(n.param_values.at("wheelbase")), 0.26);
    checked = true;
  }
  EXPECT_TRUE(checked);
  const std::string errors = tipcast_test::build_errors(R"(
name: no_preset
nodes:
  v: {kind: basic.signal, params: {shape: constant}}
  m: {kind: model.platform, params: {x_rear: 0.11, wheelbase: 0.26}, inputs: {voltage: v/out}}
)");
  EXPECT_NE(errors.find("parameter 'm.wheelbase'"), std::string::npos) << errors;
}

TEST(ModelSchema, APresetFillsTheBeamOfTheVibrationFitAndThePipelineWins) {
  tipcast_test::TempDir dir;
  tipcast_test::write_file(dir / "stiff.yaml", "beam: {youngs_modulus: 2.0e11, beam_length: 0.4}\npayload: {payload: 0.05}\n");
  const std::string file = (dir / "p.yaml").string();
  auto graph = tipcast_test::build_pipeline(R"(
name: fit_preset
nodes:
  w: {kind: basic.signal, params: {shape: constant}}
  fit: {kind: model.vibration_fit, params: {preset: stiff.yaml, beam_length: 0.5}, inputs: {deflection: w/out}}
  beam: {kind: model.beam, params: {preset: stiff.yaml}, inputs: {accel: w/out}}
)",
                                            file);
  bool checked = false;
  for (const auto& n : graph.nodes) {
    if (n.name == "fit") {
      EXPECT_EQ(std::get<double>(n.param_values.at("youngs_modulus")), 2.0e11);
      EXPECT_EQ(std::get<double>(n.param_values.at("beam_length")), 0.5);  // the pipeline's
      EXPECT_EQ(n.param_values.count("payload"), 0u);  // not a parameter of the fit
      checked = true;
    }
    if (n.name == "beam") {
      EXPECT_EQ(std::get<double>(n.param_values.at("beam_length")), 0.4);
      EXPECT_EQ(std::get<double>(n.param_values.at("payload")), 0.05);
    }
  }
  EXPECT_TRUE(checked);
}
