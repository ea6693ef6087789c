// The models' parameter structs (issue 18): their descriptions, their checks, and preset
// files read through them (tipcast/models/model_preset.hpp, param_preset.hpp).
#include <gtest/gtest.h>

#include <functional>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tipcast/models/dc_motor.hpp"
#include "tipcast/models/mflm_model.hpp"
#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/param_preset.hpp"
#include "tipcast/models/vibration_fit.hpp"

namespace models = tipcast::models;
using tipcast::FieldList;
using tipcast::fields_of;
using tipcast_test::TempDir;

namespace {

/// The message `read` (load_preset_file unless given) throws for a preset file holding `text`.
std::string preset_error(const std::string& text,
                         const std::function<void(const std::string&)>& read = [](const std::string& path) { models::load_preset_file(path); }) {
  TempDir dir;
  const auto file = dir / "p.yaml";
  tipcast_test::write_file(file, text);
  try {
    read(file.string());
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    // The path is the temporary one; the tests compare what follows it.
    EXPECT_EQ(what.rfind(file.string(), 0), 0u) << what;
    return what.substr(file.string().size());
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

template <class S>
void expect_defaults_pass_their_checks() {
  for (const auto& f : fields_of<S>().fields()) {
    EXPECT_EQ(tipcast::check_param_value(f.spec, f.spec.default_value), std::nullopt) << f.spec.name;
    EXPECT_EQ(tipcast::param_value_text(f.get(S{})), tipcast::param_value_text(f.spec.default_value)) << f.spec.name;
  }
  const auto problem = tipcast::check_fields(S{});
  EXPECT_FALSE(problem) << problem->field << ": " << problem->message;
}

}  // namespace

TEST(ModelParams, EveryDefaultPassesItsOwnCheck) {
  expect_defaults_pass_their_checks<models::MotorConstants>();
  expect_defaults_pass_their_checks<models::LoadTorqueParams>();
  expect_defaults_pass_their_checks<models::VehicleParams>();
  expect_defaults_pass_their_checks<models::BeamParams>();
  expect_defaults_pass_their_checks<models::TipPayload>();
  expect_defaults_pass_their_checks<models::MflmParams>();
  expect_defaults_pass_their_checks<models::VibrationFitOptions>();
}

TEST(ModelParams, MflmParamsIsItsPartsInOrder) {
  std::vector<std::string> parts;
  auto add = [&](const auto& list) {
    for (const auto& f : list.fields()) parts.push_back(f.spec.name);
  };
  add(fields_of<models::MotorConstants>());
  add(fields_of<models::LoadTorqueParams>());
  add(fields_of<models::VehicleParams>());
  add(fields_of<models::BeamParams>());
  add(fields_of<models::TipPayload>());
  std::vector<std::string> whole;
  for (const auto& f : fields_of<models::MflmParams>().fields()) whole.push_back(f.spec.name);
  EXPECT_EQ(whole, parts);
  // The payload is described once (TipPayload), wherever it is reached from.
  const auto* in_whole = fields_of<models::MflmParams>().find("payload");
  const auto* own = fields_of<models::TipPayload>().find("payload");
  ASSERT_TRUE(in_whole && own);
  EXPECT_EQ(in_whole->spec.min, own->spec.min);
  EXPECT_EQ(in_whole->spec.max, own->spec.max);
  EXPECT_EQ(in_whole->spec.description, own->spec.description);
  // Setting a field through MflmParams's description reaches the part.
  models::MflmParams p;
  fields_of<models::MflmParams>().find("payload")->set(p, tipcast::ParamValue{0.03});
  fields_of<models::MflmParams>().find("ke")->set(p, tipcast::ParamValue{0.5});
  EXPECT_EQ(p.beam.payload, 0.03);
  EXPECT_EQ(p.motor.ke, 0.5);
}

TEST(ModelParams, TheReferenceMotorStartsAtTable44) {
  const models::MotorConstants table;
  const models::DcMotorParams rk;
  EXPECT_EQ(rk.ke, table.ke);
  EXPECT_EQ(rk.resistance, table.resistance);
  EXPECT_EQ(rk.ki, table.ki);
  EXPECT_EQ(rk.inductance, table.inductance);
  EXPECT_EQ(rk.inertia, table.motor_inertia);
  EXPECT_EQ(models::kD12LightestMass, models::kD12BeamMass);
}

TEST(ModelParams, TheWheelbaseIsTheTwoDistancesFromTheCentreOfGravity) {
  const models::VehicleParams thesis;  // Table 5.3: 0.09 + 0.14 = 0.23 m
  EXPECT_FALSE(thesis.validate());
  models::VehicleParams v = thesis;
  v.x_rear = 0.1;
  const auto problem = v.validate();
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "wheelbase");
  EXPECT_NE(problem->message.find("must equal x_rear + x_front (0.1 + 0.14 m;"), std::string::npos) << problem->message;
  models::MflmParams p;
  p.vehicle = v;
  EXPECT_TRUE(tipcast::check_fields(p));
  try {
    models::MflmModel model(p);
    ADD_FAILURE() << "a wheelbase that is not x_rear + x_front was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("wheelbase: must equal", 0), 0u) << e.what();
  }
  v.wheelbase = 0.24;
  EXPECT_FALSE(v.validate());
}

TEST(ModelParams, TheModelRefusesAConstantOutsideItsRangeByName) {
  models::MflmParams p;
  p.motor.ke = 200;
  try {
    models::MflmModel model(p);
    ADD_FAILURE() << "ke 200 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "ke: must be at most 100, got 200");
  }
}

TEST(ModelPresets, AnUnknownConstantIsNamedWithItsLine) {
  EXPECT_EQ(preset_error("motor:\n  ke: 0.5\n  kee: 0.5\n"), ":3:3: unknown constant 'kee' in section 'motor'");
  // One that another section holds says which.
  EXPECT_EQ(preset_error("vehicle:\n  mass: 1.0\nmotor: {mass: 1.0}\n"),
            ":3:9: unknown constant 'mass' in section 'motor' (it belongs in section 'vehicle')");
  // Options are not constants.
  EXPECT_EQ(preset_error("motor: {dead_zone: false}\n"), ":1:9: unknown constant 'dead_zone' in section 'motor'");
  EXPECT_EQ(preset_error("rotor:\n  ke: 0.5\n"), ":1:1: unknown section 'rotor' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)");
}

TEST(ModelPresets, AValueOutOfRangeOrOfTheWrongTypeIsNamedWithItsLine) {
  EXPECT_EQ(preset_error("beam:\n  density: 7000\n  beam_length: 200\n"),
            ":3:16: constant 'beam_length' must be at most 100, got 200");
  EXPECT_EQ(preset_error("payload: {payload: -0.01}\n"), ":1:20: constant 'payload' must be at least 0, got -0.01");
  EXPECT_EQ(preset_error("motor:\n  resistance: low\n"), ":2:15: constant 'resistance' expects double, got 'low'");
  EXPECT_EQ(preset_error("motor: [ke, 0.5]\n"), ":1:8: expected a map of constants in section 'motor'");
  EXPECT_EQ(preset_error("[]\n"), ":1:1: a preset is a map of sections (identified, motor, vehicle, beam, payload, modal, fusion or rig)");
}

TEST(ModelPresets, APresetGivesWhatItSetsAndKeepsTheDefaultsOfTheRest) {
  TempDir dir;
  tipcast_test::write_file(dir / "light.yaml", "motor: {motor_inertia: 0.001}\nvehicle: {mass: 1.0}\n");
  const models::ModelPreset preset = models::load_preset_file((dir / "light.yaml").string());
  EXPECT_EQ(preset.given, (std::vector<std::string>{"motor_inertia", "mass"}));
  EXPECT_EQ(preset.values.motor.motor_inertia, 0.001);
  EXPECT_EQ(preset.values.vehicle.mass, 1.0);
  EXPECT_EQ(preset.values.motor.ke, models::MotorConstants{}.ke);
  EXPECT_FALSE(preset.gives("ke"));
}

TEST(ModelPresets, AWrittenPresetReadsBackToTheSameValues) {
  models::MflmParams p;
  p.motor.ke = 0.1 + 0.2;  // not a short decimal
  p.motor.resistance = 3.9871234567891234;
  p.beam.youngs_modulus = 1.87e11;
  p.beam.payload = 0.03;
  TempDir dir;
  tipcast_test::write_file(dir / "written.yaml", models::preset_yaml(p));
  const models::ModelPreset back = models::load_preset_file((dir / "written.yaml").string());
  std::size_t constants = 0;
  for (const auto& f : fields_of<models::MflmParams>().fields()) {
    if (f.spec.type != tipcast::ParamType::number) continue;
    ++constants;
    EXPECT_TRUE(back.gives(f.spec.name)) << f.spec.name;
    EXPECT_EQ(std::get<double>(f.get(back.values)), std::get<double>(f.get(p))) << f.spec.name;
  }
  EXPECT_EQ(back.given.size(), constants);
  // The thesis preset is what the defaults write, key for key.
  const models::ModelPreset thesis = models::load_preset_file(models::resolve_preset("thesis", ""));
  TempDir again;
  tipcast_test::write_file(again / "defaults.yaml", models::preset_yaml(models::MflmParams{}));
  EXPECT_EQ(models::load_preset_file((again / "defaults.yaml").string()).given, thesis.given);
}

TEST(ParamPreset, ReadsAnyDescribedStructAndNamesTheKey) {
  YAML::Node map = YAML::Load("min_r2: 0.75\n");
  models::VibrationFitOptions options;
  const models::YamlSource source{"opts.yaml"};
  EXPECT_EQ(models::read_fields(map, source, options), std::vector<std::string>{"min_r2"});
  EXPECT_EQ(options.min_r2, 0.75);
  try {
    models::read_fields(YAML::Load("min_r2: 0.75\nmin_r3: 1\n"), source, options);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "opts.yaml:2:1: unknown key 'min_r3'");
  }
  try {
    models::read_fields(YAML::Load("min_r2: 1.5\n"), source, options);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "opts.yaml:1:9: key 'min_r2' must be at most 1, got 1.5");
  }
  EXPECT_EQ(options.min_r2, 0.75);  // a refused value is not written
}

// models::read_preset_section (param_preset.hpp): the one reader of a preset file's section
// that model.mflm, predict.modal and fusion.ekf share. A section is read through the struct's
// description; a missing section leaves the defaults; an unknown section, an unknown key and
// a value out of range are refused at the file's line and column.
namespace {

/// A small described struct, as a node kind's parameters are.
struct PresetKind {
  double frequency = 0.0;
  double damping = 0.0;
  std::string preset;

  static void describe(FieldList<PresetKind>& f) {
    f.field(&PresetKind::frequency, "frequency", "rad/s, 0 = prior").range(0.0, 300.0);
    f.field(&PresetKind::damping, "damping", "zeta, 0 = prior").range(0.0, 1.0);
    f.field(&PresetKind::preset, "preset", "a preset file");
  }
};

/// The message read_preset_section throws for `text` read as predict.modal's section `modal`.
std::string section_error(const std::string& text) {
  return preset_error(text, [](const std::string& path) {
    PresetKind kind;
    models::read_preset_section(path, "modal", kind, "predict.modal");
  });
}

}  // namespace

TEST(PresetSection, ReadsItsSectionAndSkipsTheOtherKnownOnes) {
  TempDir dir;
  const auto file = (dir / "p.yaml").string();
  tipcast_test::write_file(dir / "p.yaml",
                           "identified: {frequency: {value: 1, se: 2}}\nmotor: {ke: 0.5}\nmodal:\n  damping: 0.02\n  frequency: 15.5\n"
                           "fusion: {accel_bias: 0.1}\nrig: {payload: 0.01}\n");
  PresetKind kind;
  EXPECT_EQ(models::read_preset_section(file, "modal", kind), (std::vector<std::string>{"damping", "frequency"}));
  EXPECT_EQ(kind.frequency, 15.5);
  EXPECT_EQ(kind.damping, 0.02);
}

TEST(PresetSection, AMissingSectionLeavesTheValuesAsTheyWere) {
  TempDir dir;
  const auto file = (dir / "p.yaml").string();
  tipcast_test::write_file(dir / "p.yaml", "fusion: {accel_bias: 0.1}\n");
  PresetKind kind;
  kind.damping = 0.5;
  EXPECT_TRUE(models::read_preset_section(file, "modal", kind).empty());
  EXPECT_EQ(kind.damping, 0.5);
  EXPECT_EQ(kind.frequency, 0.0);
}

TEST(PresetSection, AnUnknownSectionIsRefusedAtItsLine) {
  EXPECT_EQ(section_error("modal: {damping: 0.01}\nmodle: {damping: 0.01}\n"),
            ":2:1: unknown section 'modle' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)");
  EXPECT_EQ(section_error("- modal\n"),
            ":1:1: a preset is a map of sections (identified, motor, vehicle, beam, payload, modal, fusion or rig)");
  // Every known section name is accepted: the list is the one known_preset_sections() holds.
  for (const auto& name : models::known_preset_sections()) {
    TempDir dir;
    tipcast_test::write_file(dir / "p.yaml", name + ": {}\n");
    PresetKind kind;
    EXPECT_NO_THROW(models::read_preset_section((dir / "p.yaml").string(), "modal", kind)) << name;
  }
}

TEST(PresetSection, ABadKeyOrValueIsRefusedWithFileLineAndColumn) {
  EXPECT_EQ(section_error("modal:\n  frequency: 15\n  damping: -0.1\n"), ":3:12: parameter 'damping' must be at least 0, got -0.1");
  EXPECT_EQ(section_error("modal:\n  frequency: fast\n"), ":2:14: parameter 'frequency' expects double, got 'fast'");
  EXPECT_EQ(section_error("modal:\n  dampnig: 0.1\n"), ":2:3: unknown parameter 'dampnig' in section 'modal' (predict.modal's parameters)");
  // A preset does not name another preset.
  EXPECT_EQ(section_error("modal: {preset: other.yaml}\n"),
            ":1:9: unknown parameter 'preset' in section 'modal' (predict.modal's parameters)");
  // A section in another kind's section is not read, but its name must still be known.
  EXPECT_EQ(section_error("modal: {damping: 0.1}\nfusoin: {}\n"),
            ":2:1: unknown section 'fusoin' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)");
}

TEST(PresetSection, AnUnreadableFileIsNamed) {
  PresetKind kind;
  try {
    models::read_preset_section("/nonexistent/p.yaml", "modal", kind);
    FAIL() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/p.yaml: cannot read the preset file");
  }
  // A syntax error is yaml-cpp's message at its line and column.
  const std::string syntax = section_error("modal: {damping: 0.1\n");
  EXPECT_TRUE(std::regex_search(syntax, std::regex("^:[0-9]+:[0-9]+: \\S"))) << syntax;
}
