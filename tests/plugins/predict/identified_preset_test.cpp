// The preset `tipcast identify rig --out` writes (models/identified_preset.hpp), checked
// against its readers' own parameter descriptions (model.mflm, predict.modal, fusion.ekf, as
// the plugins define them): a fitted value outside a reader's range is clamped into it with
// a warning naming the key, the fitted value and the range, and marked `clamped` in the
// `identified` table; the readers then accept the preset, which they refuse unclamped.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/graph.hpp"
#include "tipcast/models/identified_preset.hpp"

namespace {

namespace models = tipcast::models;
using tipcast_test::TempDir;

models::Estimate fitted(double value, double std_error) { return {value, std_error, true, {}}; }

/// A table as `tipcast identify rig` prints it, from a fit gone out of its readers' ranges:
/// a first mode of 2000 rad/s (predict.modal and fusion.ekf take up to 1000), a damping below
/// 0 and the negative payload D.12 gives above the bare beam's frequency; no backward drive.
std::vector<models::IdentifiedConstant> out_of_range_table() {
  models::Estimate not_driven;
  not_driven.error = "platform fit: never driven backward";
  return {{"frequency", fitted(2000.0, 5.0), "rad/s", ""},      {"frequency_hz", fitted(2000.0 / (2 * M_PI), 0.8), "Hz", ""},
          {"damping", fitted(-0.002, 0.001), "-", ""},         {"forcing_gain", fitted(1.2, 0.01), "-", ""},
          {"payload", fitted(-0.03, 0.002), "kg", ""},          {"camera_offset", fitted(1e-4, 1e-5), "m", ""},
          {"motor_gain", fitted(0.5, 0.01), "m/s/V", ""},      {"time_constant", fitted(0.2, 0.01), "s", ""},
          {"dead_band", fitted(0.3, 0.01), "V", ""},           {"coulomb_friction", fitted(0.75, 0.02), "m/s^2", ""},
          {"motor_gain_reverse", not_driven, "m/s/V", ""},     {"dead_band_reverse", not_driven, "V", ""},
          {"camera_delay", fitted(0.097, 1e-4), "s", ""},      {"accel_bias", fitted(0.02, 0.005), "m/s^2", ""}};
}

/// A pipeline whose three readers take `preset`.
std::string readers_pipeline(const std::string& preset) {
  return "name: identified\nclock: fast\nduration: 1\nnodes:\n"
         "  v: {kind: test.sequence, params: {type: scalar, t: [0, 0.5], value: [0, 0]}}\n"
         "  acc: {kind: test.sequence, params: {type: vector3, t: [0, 0.5], value: [0, 0]}}\n"
         "  m: {kind: model.mflm, params: {preset: " + preset + "}, inputs: {voltage: v/out}}\n"
         "  pred: {kind: predict.modal, params: {preset: " + preset + "}}\n"
         "  fusion: {kind: fusion.ekf, params: {type: 5, preset: " + preset + "}, inputs: {accel: acc/out}}\n";
}

double param_of(const tipcast::Graph& g, const std::string& node, const std::string& name) {
  for (const auto& n : g.nodes)
    if (n.name == node) return std::get<double>(n.param_values.at(name));
  throw std::runtime_error("no node " + node);
}

}  // namespace

TEST(IdentifiedPreset, AValueOutsideItsReadersRangeIsClampedWithAWarning) {
  std::vector<models::PresetEntry> entries = models::identified_preset_entries(out_of_range_table());
  const auto readers = models::identified_preset_readers(tipcast_test::test_registry());
  const std::vector<std::string> warnings = models::clamp_to_readers(entries, readers);
  EXPECT_EQ(warnings, (std::vector<std::string>{
                          "payload.payload: the fitted payload -0.03 is outside model.mflm's range [0, 10]: 0 written",
                          "modal.frequency: the fitted frequency 2000 is outside predict.modal's range [0, 1000]: 1000 written",
                          "modal.damping: the fitted damping -0.002 is outside predict.modal's range [0, 1]: 0 written",
                          "fusion.payload: the fitted payload -0.03 is outside fusion.ekf's range [0, 1]: 0 written",
                          "fusion.beam_frequency: the fitted frequency 2000 is outside fusion.ekf's range [0, 1000]: 1000 written",
                          "fusion.beam_damping: the fitted damping -0.002 is outside fusion.ekf's range [0, 1]: 0 written",
                      }));
  EXPECT_EQ(models::clamped_keys(entries, "damping"), (std::vector<std::string>{"modal.damping", "fusion.beam_damping"}));
  EXPECT_TRUE(models::clamped_keys(entries, "motor_gain").empty());
  // What is in range is written as fitted; what was not determined is left out.
  for (const auto& e : entries) {
    if (!e.clamped) EXPECT_EQ(e.value, e.fitted) << e.section << "." << e.key;
    EXPECT_NE(e.key, "motor_gain_reverse");
  }
}

TEST(IdentifiedPreset, TheClampedPresetIsAcceptedByItsReadersTheFittedOneIsNot) {
  const std::vector<models::IdentifiedConstant> table = out_of_range_table();
  TempDir dir;
  // As fitted: every reader refuses it at configure time, which is what the check prevents.
  const std::vector<models::PresetEntry> as_fitted = models::identified_preset_entries(table);
  tipcast_test::write_file(dir / "fitted.yaml", models::identified_preset_yaml(table, as_fitted));
  const std::string refused = tipcast_test::build_errors(readers_pipeline((dir / "fitted.yaml").string()));
  // (each node names the first key it refuses)
  EXPECT_NE(refused.find("node 'm': " + (dir / "fitted.yaml").string() + ":17:12: constant 'payload' must be at least 0, got -0.03"),
            std::string::npos) << refused;
  EXPECT_NE(refused.find("node 'pred': " + (dir / "fitted.yaml").string() + ":19:14: parameter 'frequency' must be at most 1000, got 2000"),
            std::string::npos) << refused;
  EXPECT_NE(refused.find("node 'fusion': " + (dir / "fitted.yaml").string() + ":26:12: parameter 'payload' must be at least 0, got -0.03"),
            std::string::npos) << refused;

  std::vector<models::PresetEntry> entries = models::identified_preset_entries(table);
  models::clamp_to_readers(entries, models::identified_preset_readers(tipcast_test::test_registry()));
  const std::string text = models::identified_preset_yaml(table, entries);
  tipcast_test::write_file(dir / "clamped.yaml", text);
  const std::string preset = (dir / "clamped.yaml").string();
  EXPECT_EQ(tipcast_test::build_errors(readers_pipeline(preset)), "");
  const tipcast::Graph g = tipcast_test::build_pipeline(readers_pipeline(preset));
  EXPECT_EQ(param_of(g, "pred", "frequency"), 1000.0);
  EXPECT_EQ(param_of(g, "pred", "damping"), 0.0);  // 0: predict.modal's own prior
  EXPECT_EQ(param_of(g, "pred", "motor_gain"), 0.5);
  EXPECT_EQ(param_of(g, "fusion", "beam_frequency"), 1000.0);
  EXPECT_EQ(param_of(g, "fusion", "history"), 0.5);
  EXPECT_EQ(param_of(g, "m", "payload"), 0.0);

  // The table in the file says which keys were clamped; the fitted value stays in it.
  const YAML::Node root = YAML::Load(text);
  EXPECT_EQ(root["identified"]["damping"]["value"].as<double>(), -0.002);
  EXPECT_EQ(root["identified"]["damping"]["clamped"].as<std::vector<std::string>>(),
            (std::vector<std::string>{"modal.damping", "fusion.beam_damping"}));
  EXPECT_FALSE(root["identified"]["motor_gain"]["clamped"]);
  EXPECT_FALSE(root["modal"]["motor_gain_reverse"]);
}

// The payload section has two readers: model.mflm (0 to 10 kg) and predict.model_based (and
// ekf_model_based: 0 to 1 kg, the predictors' payload). A fit of 2 kg is narrowed to both.
TEST(IdentifiedPreset, AValueIsNarrowedToEveryReaderOfItsSection) {
  std::vector<models::IdentifiedConstant> table = out_of_range_table();
  for (auto& row : table)
    if (row.name == "payload") row.value = fitted(2.0, 0.01);
  std::vector<models::PresetEntry> entries = models::identified_preset_entries(table);
  const auto readers = models::identified_preset_readers(tipcast_test::test_registry());
  const std::vector<std::string> warnings = models::clamp_to_readers(entries, readers);
  ASSERT_FALSE(warnings.empty());
  EXPECT_EQ(warnings.front(), "payload.payload: the fitted payload 2 is outside predict.model_based's range [0, 1]: 1 written");
  for (const auto& e : entries) {
    if (e.section == "payload" && e.key == "payload") {
      EXPECT_TRUE(e.clamped);
      EXPECT_EQ(e.value, 1.0);
    }
  }
}
