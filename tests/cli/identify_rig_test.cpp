// `tipcast identify rig REC` on recordings of rig variants (tests/cli/identify_rig.yaml with
// --set overrides, 20 s simulated each): the rig's true constants, computed from its
// parameters, are recovered within the tolerances below; the preset it writes has the
// sections of docs/cli.md#identify and loads as a model preset; a missing or malformed
// recording, or one without a needed topic, is exit 2 naming the file.
//
// Tolerances, and why (docs/cli.md#identify gives the same):
//   frequency 3 %      the rig's beam softens with amplitude (7 % of the stiffness at large
//                      amplitude) and has a second mode; the truth is mode 1 at the run's amplitude
//   damping 30 %       the decay is seen over a few cycles after each stop, with the platform's
//                      backlash and stiction rocking the base
//   forcing gain 5 %   the second mode's quasi-static share (about 1.5 %) goes into it
//   motor gain 10 %, time constant 20 %, dead band 0.15 V: the first-order model leaves out the
//                      gear's backlash and compliance, the stiction at breakaway and the current
//   camera delay 5 ms  frames lag by the set mean +- 3 ms
//   accel bias 0.05 m/s^2: the walking bias (sd 0.05 m/s^2, 0.4 s) averaged over ~8 s at rest
//   payload 10 g       D.12's table read at the small-amplitude frequency (about 4 g light)
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "identify_truth.hpp"
#include "test_support.hpp"
#include "tipcast/models/model_preset.hpp"
#include "tipcast/rig/beam_modes.hpp"
#include "tipcast/rig/rig_params.hpp"

namespace {

namespace fs = std::filesystem;
using namespace identify_test;
using tipcast_test::run_tipcast;

struct Variant {
  std::string name;
  std::vector<std::string> sets;  ///< --set KEY=VALUE on node rig
  double platform_mass = 1.3072, torque_constant = 0.1297, emf_constant = 0.482, damping_ratio = 0.0135;
  double payload = 0.0, omega_scale = 1.0, camera_lag = 0.097, accel_offset_shift = 0.0;
  double first_mode_frequency = 0.0;  ///< Hz, rig.mflm's (0: D.12's table)
};

std::ostream& operator<<(std::ostream& os, const Variant& v) { return os << v.name; }

std::string scaled_table(double s) {
  std::string text = "rig.table_omega=[";
  for (std::size_t i = 0; i < std::size(tipcast::models::kD12TableOmega); ++i) {
    if (i) text += ",";
    text += std::to_string(tipcast::models::kD12TableOmega[i] * s);
  }
  return text + "]";
}

std::vector<Variant> variants() {
  std::vector<Variant> out;
  out.push_back({"thesis", {}});
  Variant heavy{"heavy_loaded",
                {"rig.platform_mass=1.7", "rig.payload=0.04", "rig.damping_ratio=0.03", "rig.camera_lag_mean=0.13",
                 "rig.accel_offset=[0.97885,1.0187,1.2715]"}};
  heavy.platform_mass = 1.7, heavy.payload = 0.04, heavy.damping_ratio = 0.03, heavy.camera_lag = 0.13;
  heavy.accel_offset_shift = 0.01;
  out.push_back(heavy);
  Variant stiff{"strong_motor_stiff_beam",
                {"rig.torque_constant=0.149", "rig.emf_constant=0.41", "rig.damping_ratio=0.008", "rig.payload=0.02",
                 scaled_table(1.5)}};
  stiff.torque_constant = 0.149, stiff.emf_constant = 0.41, stiff.damping_ratio = 0.008, stiff.payload = 0.02;
  stiff.omega_scale = 1.5;
  out.push_back(stiff);
  Variant light{"light_soft_beam",
                {"rig.platform_mass=0.95", "rig.damping_ratio=0.045", "rig.camera_lag_mean=0.065", scaled_table(0.7)}};
  light.platform_mass = 0.95, light.damping_ratio = 0.045, light.camera_lag = 0.065, light.omega_scale = 0.7;
  out.push_back(light);
  // The family's low end through rig.mflm's own first_mode_frequency (EI scaled), heavier.
  Variant low{"low_mode_heavy_platform",
              {"rig.first_mode_frequency=1.6", "rig.platform_mass=1.6", "rig.payload=0.06", "rig.damping_ratio=0.02"}};
  low.first_mode_frequency = 1.6, low.platform_mass = 1.6, low.payload = 0.06, low.damping_ratio = 0.02;
  out.push_back(low);
  return out;
}

/// The rig of a variant (tests/cli/identify_rig.yaml's with the variant's overrides).
tipcast::rig::RigParams rig_of(const Variant& v) {
  tipcast::rig::RigParams p;
  p.platform_mass = v.platform_mass;
  p.torque_constant = v.torque_constant;
  p.emf_constant = v.emf_constant;
  p.damping_ratio = v.damping_ratio;
  p.payload = v.payload;
  for (double& w : p.table_omega) w *= v.omega_scale;
  p.first_mode_frequency = v.first_mode_frequency;
  return p;
}

/// x at rest: the offset the Table 4.2 calibration does not know, and z's gravity through c_xz.
double accel_bias_of(const Variant& v) {
  const double gain_x = 0.43215, c_xz = 0.0045;
  return v.accel_offset_shift / gain_x * 9.81 + c_xz * 9.81;
}

class CliIdentifyRig : public ::testing::TestWithParam<Variant> {
 protected:
  tipcast_test::TempDir dir_;
};

TEST_P(CliIdentifyRig, RecoversTheVariantsConstants) {
  const Variant& v = GetParam();
  const fs::path rec = dir_ / "rec", preset = dir_ / "preset.yaml";
  std::vector<std::string> run = {"run", (tipcast_test::source_dir() / "tests/cli/identify_rig.yaml").string(), "--no-server",
                                  "--fast", "--quiet", "--record", rec.string()};
  for (const auto& s : v.sets) run.insert(run.end(), {"--set", s});
  const auto recorded = run_tipcast(run);
  ASSERT_EQ(recorded.exit_code, 0) << recorded.err;

  const auto r = run_tipcast({"identify", "rig", rec.string(), "--json", "--quiet", "--out", preset.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  auto checks = identify_checks(rig_truth(rig_of(v), recorded_amplitude(rec)), v.camera_lag);
  checks.emplace_back("accel_bias", accel_bias_of(v), 0.05);
  if (v.omega_scale == 1.0 && v.first_mode_frequency == 0.0) checks.emplace_back("payload", v.payload, 0.010);
  expect_recovered(v.name, j, checks);
  for (const auto& c : j["constants"]) {
    EXPECT_TRUE(c["std_error"].is_number() && c["std_error"].get<double>() >= 0) << c.dump();
  }

  // The preset: the fitted table, model.mflm's payload, predict.modal's and fusion.ekf's parameters.
  const YAML::Node y = YAML::LoadFile(preset.string());
  EXPECT_DOUBLE_EQ(y["identified"]["frequency"]["value"].as<double>(), value_of(j, "frequency"));
  EXPECT_TRUE(y["identified"]["frequency"]["std_error"].IsScalar());
  for (const char* key : {"frequency", "damping", "forcing_gain", "motor_gain", "dead_band", "time_constant",
                          "motor_gain_reverse", "dead_band_reverse"}) {
    EXPECT_DOUBLE_EQ(y["modal"][key].as<double>(), value_of(j, key)) << key;
  }
  EXPECT_DOUBLE_EQ(y["payload"]["payload"].as<double>(), std::max(0.0, value_of(j, "payload")));
  EXPECT_DOUBLE_EQ(y["fusion"]["payload"].as<double>(), std::max(0.0, value_of(j, "payload")));
  EXPECT_DOUBLE_EQ(y["fusion"]["beam_frequency"].as<double>(), value_of(j, "frequency"));
  EXPECT_DOUBLE_EQ(y["fusion"]["beam_damping"].as<double>(), value_of(j, "damping"));
  EXPECT_DOUBLE_EQ(y["fusion"]["accel_bias"].as<double>(), value_of(j, "accel_bias"));
  EXPECT_DOUBLE_EQ(y["fusion"]["history"].as<double>(), std::max(0.5, value_of(j, "camera_delay") + 0.1));
  const auto loaded = tipcast::models::load_preset_file(preset.string());
  EXPECT_DOUBLE_EQ(loaded.values.beam.payload, std::max(0.0, value_of(j, "payload")));
  // Checked against the readers' ranges before writing (identified_preset.hpp): on these
  // variants only a negative payload (D.12's, above the bare beam's frequency) is outside
  // them, written as 0 with a warning and marked clamped.
  const bool negative_payload = value_of(j, "payload") < 0;
  for (const auto& c : j["constants"]) {
    const bool clamped = negative_payload && c["name"] == "payload";
    const nlohmann::json expected = clamped ? nlohmann::json{"payload.payload", "fusion.payload"} : nlohmann::json::array();
    EXPECT_EQ(c["clamped"], expected) << c.dump();
  }
  EXPECT_EQ(r.err.find("tipcast identify rig: warning: payload.payload: the fitted payload ") != std::string::npos, negative_payload) << r.err;
  EXPECT_EQ(y["identified"]["payload"]["clamped"].IsDefined(), negative_payload);
  RecordProperty("identified", r.out);
}

INSTANTIATE_TEST_SUITE_P(Variants, CliIdentifyRig, ::testing::ValuesIn(variants()),
                         [](const auto& info) { return info.param.name; });

class CliIdentifyRigErrors : public ::testing::Test {
 protected:
  tipcast_test::TempDir dir_;
};

TEST_F(CliIdentifyRigErrors, AMissingRecordingIsExitTwoNamingIt) {
  const std::string missing = (dir_ / "nothing").string();
  const auto r = run_tipcast({"identify", "rig", missing});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing + ": no such recording directory"), std::string::npos) << r.err;
  fs::create_directories(dir_ / "empty");
  const auto e = run_tipcast({"identify", "rig", (dir_ / "empty").string()});
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("not a recording (no meta.yaml)"), std::string::npos) << e.err;
}

TEST_F(CliIdentifyRigErrors, AMissingTopicOrAMalformedRowIsExitTwoNamingTheFile) {
  const fs::path rec = dir_ / "rec";
  tipcast_test::write_file(rec / "meta.yaml",
                           "format: tipcast-recording/1\npipeline: x\nseed: 1\ntopics:\n"
                           "  - {topic: rig/voltage, type: scalar, file: rig.voltage.csv}\n"
                           "  - {topic: rig/encoder, type: count, file: rig.encoder.csv}\n");
  tipcast_test::write_file(rec / "rig.voltage.csv", "t,value\n0.000000000,0\n0.001000000,oops\n");
  tipcast_test::write_file(rec / "rig.encoder.csv", "t,count\n0.000000000,0\n");
  const auto r = run_tipcast({"identify", "rig", rec.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((rec / "meta.yaml").string() + ": no topic 'rig/camera' (camera)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("recorded: rig/voltage, rig/encoder"), std::string::npos) << r.err;
  // With the topics named, the malformed voltage row is the error, at its line.
  tipcast_test::write_file(rec / "meta.yaml",
                           "format: tipcast-recording/1\npipeline: x\nseed: 1\ntopics:\n"
                           "  - {topic: rig/voltage, type: scalar, file: rig.voltage.csv}\n"
                           "  - {topic: rig/encoder, type: count, file: rig.encoder.csv}\n"
                           "  - {topic: rig/camera, type: image, file: rig.camera.csv}\n"
                           "  - {topic: rig/accel, type: vector3, file: rig.accel.csv}\n");
  tipcast_test::write_file(rec / "rig.camera.csv", "t,t_avail,file\n");
  tipcast_test::write_file(rec / "rig.accel.csv", "t,x,y,z\n");
  const auto m = run_tipcast({"identify", "rig", rec.string()});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("rig.voltage.csv:3"), std::string::npos) << m.err;
  // A topic of the wrong type.
  const auto w = run_tipcast({"identify", "rig", rec.string(), "--encoder", "rig/voltage"});
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.err.find("topic 'rig/voltage' (encoder) is scalar, expected count"), std::string::npos) << w.err;
}

TEST_F(CliIdentifyRigErrors, ADirectionNeverDrivenIsExitOneWithTheRestWritten) {
  // The first 4.9 s of the test drive: one forward step, never backward.
  const fs::path rec = dir_ / "rec", preset = dir_ / "preset.yaml";
  const auto recorded = run_tipcast({"run", (tipcast_test::source_dir() / "tests/cli/identify_rig.yaml").string(), "--no-server",
                                     "--fast", "--quiet", "--duration", "4.9", "--record", rec.string()});
  ASSERT_EQ(recorded.exit_code, 0) << recorded.err;
  const auto r = run_tipcast({"identify", "rig", rec.string(), "--quiet", "--out", preset.string()});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("motor_gain_reverse: the recording does not drive the platform backward"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("4 of 16 constants could not be determined: motor_gain_reverse time_constant_reverse "
                       "dead_band_reverse coulomb_friction_reverse"),
            std::string::npos)
      << r.err;
  const YAML::Node y = YAML::LoadFile(preset.string());
  EXPECT_TRUE(y["identified"]["motor_gain_reverse"]["value"].IsNull());
  EXPECT_TRUE(y["modal"]["motor_gain"].IsScalar());
  EXPECT_FALSE(y["modal"]["motor_gain_reverse"].IsDefined());
}

TEST_F(CliIdentifyRigErrors, HelpNamesWhatIsFitted) {
  const auto r = run_tipcast({"identify", "rig", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"REC", "--out", "dead band", "eq. 3.128", "camera delay", "Exit status"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
}

}  // namespace
