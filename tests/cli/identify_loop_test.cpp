// The identification loop of issue 19 part 3 (scripts/robustness_identified.py, docs/results/
// robustness_identified.md) end to end on two rig variants drawn outside the robustness family's
// tuning and evaluation sets: each variant's identification drive (pipelines/robustness/
// identify_drive.yaml, its own seed) is identified with `tipcast identify rig`, the true constants
// computed from the rig's parameters are recovered within the tolerances of
// tests/cli/identify_rig_test.cpp (docs/cli.md#identify-rig), and predict.modal of
// pipelines/robustness/predictors.yaml, given the identified preset, is no worse than with the
// defaults, and meets the issue's goal for `modal` (skill, RMSE / RMS of the truth, at most 0.15)
// on one of the two (see the tests at the end for the other).
//
// Variants: "heavy_soft" (platform 1.7 kg, zeta 0.03, first mode 1.8 Hz through rig.mflm's
// first_mode_frequency; a staircase forward then backwards) and "weak_motor_loaded" (torque and
// EMF constants -12 %, 60 g payload told to the predictors, no cable drag; a step backwards). The
// identification's tolerances are stated for a friction the model has (docs/cli.md#identify-rig: a
// drag growing with the distance is not a Coulomb friction): with the default 0.4 N/m cable drag
// the weak motor's backward dead band comes out 0.157 V high (tolerance 0.15), so that variant has
// none; heavy_soft keeps the default drag and is within them. Both runs at a
// fixed seed, simulated clock; about 30 s wall on 2 cores.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "identify_truth.hpp"
#include "test_support.hpp"
#include "tipcast/rig/beam_modes.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "tipcast/rig/rig_params.hpp"

namespace {

namespace fs = std::filesystem;
using namespace identify_test;

constexpr const char* kCases = R"(# two variants outside tuning.yaml and evaluation.yaml (identify_loop_test.cpp)
- name: heavy_soft
  set: {rig.platform_mass: 1.7, rig.damping_ratio: 0.03, rig.first_mode_frequency: 1.8,
        rig.voltage_profile: [1.0, 2.5, 6.0, 0.0, 9.0, -2.0, 14.0, 0.0], args.seed: 901}
- name: weak_motor_loaded
  set: {rig.torque_constant: 0.114136, rig.emf_constant: 0.42416, rig.payload: 0.06, args.payload: 0.06,
        rig.cable_drag: 0, rig.voltage_profile: [1.0, -3.0, 8.0, 0.0], args.seed: 902}
)";

/// summary.csv of a sweep --cases: case,eval,rmse_m,max_abs_m,n,rms_truth_m,status -> skill per (case, eval).
std::map<std::pair<std::string, std::string>, double> skills(const fs::path& csv) {
  std::map<std::pair<std::string, std::string>, double> out;
  std::istringstream lines(tipcast_test::read_file(csv));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("case,eval,rmse_m,max_abs_m,n,rms_truth_m", 0), 0u) << line;
  while (std::getline(lines, line)) {
    std::vector<std::string> f;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) f.push_back(cell);
    if (f.size() < 6 || f[2].empty()) continue;
    out[{f[0], f[1]}] = std::stod(f[2]) / std::stod(f[5]);
  }
  return out;
}

/// Runs the loop once for the suite (about 30 s): the script's exit status, output and directory.
class CliIdentifyLoop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new tipcast_test::TempDir;
    tipcast_test::write_file(*dir_ / "cases.yaml", kCases);
    result_ = new tipcast_test::CommandResult(tipcast_test::run_command(
        (tipcast_test::source_dir() / "scripts/robustness-identified.sh").string(),
        {(*dir_ / "cases.yaml").string(), out().string(), "--jobs", "2", "--quiet", "--keep-recordings", "--tipcast",
         tipcast_test::tipcast_binary().string()}));
    // The same variants with the predictors' defaults (no preset), for the comparison.
    defaults_ = new tipcast_test::CommandResult(tipcast_test::run_command(
        tipcast_test::tipcast_binary().string(),
        {"sweep", (tipcast_test::source_dir() / "pipelines/robustness/predictors.yaml").string(), "--cases",
         (*dir_ / "cases.yaml").string(), "--jobs", "2", "--quiet", "--out", (*dir_ / "defaults").string()}));
  }
  /// The identified cases again with the drive planned (voltage_lookahead: schedule).
  static const tipcast_test::CommandResult& planned() {
    if (!planned_) {
      planned_ = new tipcast_test::CommandResult(tipcast_test::run_command(
          tipcast_test::tipcast_binary().string(),
          {"sweep", (tipcast_test::source_dir() / "pipelines/robustness/predictors.yaml").string(), "--cases",
           (out() / "identified-cases.yaml").string(), "--set", "args.voltage_lookahead=schedule", "--jobs", "2",
           "--quiet", "--out", (*dir_ / "planned").string()}));
    }
    return *planned_;
  }
  static void TearDownTestSuite() {
    delete result_;
    delete defaults_;
    delete planned_;
    delete dir_;
  }
  static fs::path out() { return *dir_ / "out"; }
  static std::vector<std::pair<std::string, tipcast::rig::RigParams>> variants() {
    tipcast::rig::RigParams heavy;
    heavy.platform_mass = 1.7, heavy.damping_ratio = 0.03, heavy.first_mode_frequency = 1.8;
    tipcast::rig::RigParams weak;
    weak.torque_constant = 0.114136, weak.emf_constant = 0.42416, weak.payload = 0.06, weak.cable_drag = 0;
    return {{"heavy_soft", heavy}, {"weak_motor_loaded", weak}};
  }
  static tipcast_test::TempDir* dir_;
  static tipcast_test::CommandResult* result_;
  static tipcast_test::CommandResult* defaults_;
  static tipcast_test::CommandResult* planned_;
};
tipcast_test::TempDir* CliIdentifyLoop::dir_ = nullptr;
tipcast_test::CommandResult* CliIdentifyLoop::result_ = nullptr;
tipcast_test::CommandResult* CliIdentifyLoop::defaults_ = nullptr;
tipcast_test::CommandResult* CliIdentifyLoop::planned_ = nullptr;

TEST_F(CliIdentifyLoop, RecoversEachVariantsConstantsWithinTheStatedTolerances) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out << result_->err;
  EXPECT_NE(result_->out.find("eval_modal"), std::string::npos) << result_->out;  // the distribution is printed
  const std::string identified_cases = tipcast_test::read_file(out() / "identified-cases.yaml");
  for (const auto& [name, p] : variants()) {
    SCOPED_TRACE(name);
    // Every preset node of predictors.yaml was given the case's preset.
    for (const char* node : {"modal.preset", "model.preset", "fusion3.preset", "fusion4.preset"}) {
      EXPECT_NE(identified_cases.find(std::string(node) + ": " + (out() / (name + ".preset.yaml")).string()),
                std::string::npos)
          << node;
    }
    const auto j = nlohmann::json::parse(tipcast_test::read_file(out() / (name + ".identify.json")));
    // Neither variant sets the camera: its delay is the rig's default lag.
    auto checks = identify_checks(rig_truth(p, recorded_amplitude(out() / "recordings" / name)),
                                  tipcast::rig::LedCameraParams{}.lag_mean);
    if (p.first_mode_frequency == 0.0) checks.emplace_back("payload", p.payload, 0.010);
    expect_recovered(name, j, checks);
  }
}

// The issue's goal for `modal` (skill at most 0.15) with the identified preset: met on
// weak_motor_loaded (0.106); NOT met on heavy_soft (0.181 at 4056761, from 0.465 with the
// defaults: the identification is right, 1.83 Hz against 1.8, zeta 0.0299, and a plain step on
// that rig scores the same 0.18, the drive held over the horizon; with the drive planned it is
// 0.051, the test at the end). That miss is reported in
// docs/results/robustness_identified.md, not hidden by a looser threshold here: the goal is
// asserted where it is met, and on both the preset must not be worse than the defaults and on
// heavy_soft must at least halve their error.
TEST_F(CliIdentifyLoop, ModalWithTheIdentifiedPresetMeetsTheGoalOnTheWeakMotorVariant) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out << result_->err;
  const auto skill = skills(out() / "sweep/summary.csv");
  ASSERT_TRUE(skill.count({"weak_motor_loaded", "eval_modal"}));
  const double modal = skill.at({"weak_motor_loaded", "eval_modal"});
  std::printf("weak_motor_loaded: modal skill with the identified preset %.3f (goal <= 0.15)\n", modal);
  EXPECT_LE(modal, 0.15);
}

TEST_F(CliIdentifyLoop, ModalWithTheIdentifiedPresetIsNoWorseThanTheDefaultsAndHalvesTheirErrorOnHeavySoft) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out << result_->err;
  ASSERT_EQ(defaults_->exit_code, 0) << defaults_->out << defaults_->err;
  const auto identified = skills(out() / "sweep/summary.csv");
  const auto defaults = skills(*dir_ / "defaults/summary.csv");
  for (const auto& [name, p] : variants()) {
    ASSERT_TRUE(identified.count({name, "eval_modal"}) && defaults.count({name, "eval_modal"})) << name;
    const double with = identified.at({name, "eval_modal"}), without = defaults.at({name, "eval_modal"});
    std::printf("%s: modal skill defaults %.3f, identified preset %.3f\n", name.c_str(), without, with);
    EXPECT_LE(with, without + 0.005) << name;
    if (name == "heavy_soft") {
      EXPECT_LE(with, 0.5 * without) << name;
    }
  }
}

// The goal on both variants when the predictors also know the drive as the thesis's do
// (D.16; the cases' rig.voltage_profile is given to them as args.voltage_profile by the
// script): heavy_soft's 0.181 above is the drive held over the horizon, not the filter.
TEST_F(CliIdentifyLoop, ModalWithTheIdentifiedPresetAndThePlannedDriveMeetsTheGoalOnEachVariant) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out << result_->err;
  ASSERT_EQ(planned().exit_code, 0) << planned().out << planned().err;
  const auto skill = skills(*dir_ / "planned/summary.csv");
  for (const auto& [name, p] : variants()) {
    ASSERT_TRUE(skill.count({name, "eval_modal"})) << name;
    const double modal = skill.at({name, "eval_modal"});
    std::printf("%s: modal skill with the identified preset, drive planned %.3f (goal <= 0.15)\n", name.c_str(), modal);
    EXPECT_LE(modal, 0.15) << name;
  }
}

}  // namespace
