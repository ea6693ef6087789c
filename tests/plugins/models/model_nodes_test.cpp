// The model node kinds through the tipcast binary: platform_model.yaml, presets, errors.
#include <gtest/gtest.h>

#include <sstream>

#include "test_support.hpp"

using tipcast_test::run_tipcast;
using tipcast_test::TempDir;

namespace {

std::vector<std::pair<double, double>> read_scalar_csv(const std::filesystem::path& file) {
  std::istringstream in(tipcast_test::read_file(file));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,value");
  std::vector<std::pair<double, double>> rows;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    rows.emplace_back(std::stod(line.substr(0, comma)), std::stod(line.substr(comma + 1)));
  }
  return rows;
}

double value_at(const std::vector<std::pair<double, double>>& rows, double t) {
  for (const auto& [time, v] : rows) {
    if (time >= t - 1e-9) return v;
  }
  return rows.back().second;
}

const std::string kPipeline = (tipcast_test::source_dir() / "pipelines/thesis/platform_model.yaml").string();

}  // namespace

TEST(ModelNodes, PlatformModelPipelineRecordsVelocityAndDeflection) {
  TempDir dir;
  const auto r = run_tipcast({"run", kPipeline, "--record", (dir / "rec").string(), "--quiet", "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto velocity = read_scalar_csv(dir / "rec/model.velocity.csv");
  const auto deflection = read_scalar_csv(dir / "rec/model.deflection.csv");
  ASSERT_EQ(velocity.size(), deflection.size());
  EXPECT_EQ(velocity.size(), 14001u);  // 1 kHz voltage for 14 s
  EXPECT_EQ(value_at(velocity, 0.9), 0.0);
  EXPECT_GT(value_at(velocity, 11.0), 0.09);  // 2.68 V after 10 s (steady 0.1228)
  EXPECT_LT(value_at(velocity, 11.0), 0.1228);
  double max_deflection = 0.0;
  for (const auto& [t, w] : deflection) max_deflection = std::max(max_deflection, std::abs(w));
  EXPECT_GT(max_deflection, 1e-5);
  EXPECT_LT(max_deflection, 0.01);
}

TEST(ModelNodes, PayloadAndVoltageArgumentsChangeTheRun) {
  TempDir dir;
  const auto r = run_tipcast({"run", kPipeline, "--set", "args.voltage=0.67", "--set", "args.payload=0.03", "--record",
                              (dir / "rec").string(), "--quiet", "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& [t, v] : read_scalar_csv(dir / "rec/model.velocity.csv")) ASSERT_EQ(v, 0.0) << "moved at t=" << t;
}

TEST(ModelNodes, PresetFileFillsUnsetConstantsAndPipelineValuesWin) {
  TempDir dir;
  tipcast_test::write_file(dir / "light.yaml", "motor: {motor_inertia: 0.001}\nvehicle: {mass: 1.0}\n");
  tipcast_test::write_file(dir / "p.yaml",
                           "name: p\nclock: fast\nduration: 3\nnodes:\n"
                           "  v: {kind: basic.signal, params: {shape: step, amplitude: 3.35, step_time: 0.5}}\n"
                           "  fast: {kind: model.platform, params: {preset: light.yaml}, inputs: {voltage: v/out}}\n"
                           "  heavy: {kind: model.platform, params: {preset: light.yaml, motor_inertia: 0.08083}, inputs: {voltage: v/out}}\n");
  const auto r = run_tipcast({"run", (dir / "p.yaml").string(), "--record", (dir / "rec").string(), "--quiet", "--no-server"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double fast = read_scalar_csv(dir / "rec/fast.velocity.csv").back().second;
  const double heavy = read_scalar_csv(dir / "rec/heavy.velocity.csv").back().second;
  EXPECT_GT(fast, 0.15);     // near steady state after 2.5 s with the light rotor
  EXPECT_LT(heavy, 0.5 * fast);  // the pipeline's J_m overrides the preset's
}

TEST(ModelNodes, BadPresetIsAConfigurationErrorAtItsLine) {
  TempDir dir;
  tipcast_test::write_file(dir / "bad.yaml", "motor:\n  kee: 0.5\n");
  tipcast_test::write_file(dir / "p.yaml",
                           "name: p\nclock: fast\nduration: 1\nnodes:\n"
                           "  v: {kind: basic.signal, params: {shape: constant}}\n"
                           "  m:\n    kind: model.mflm\n    params:\n      preset: bad.yaml\n    inputs: {voltage: v/out}\n");
  const auto r = run_tipcast({"validate", (dir / "p.yaml").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("p.yaml:9:15: error: node 'm': "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.yaml:2:3: unknown constant 'kee' in section 'motor'"), std::string::npos) << r.err;
  const auto missing = run_tipcast({"validate", (dir / "p.yaml").string(), "--set", "m.preset=nosuch"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no preset named 'nosuch'"), std::string::npos) << missing.err;
}

TEST(ModelNodes, PluginsListsTheModelKindsWithTheirSchemas) {
  const auto r = run_tipcast({"plugins", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* kind : {"\"model.platform\"", "\"model.beam\"", "\"model.mflm\""}) {
    EXPECT_NE(r.out.find(kind), std::string::npos) << kind;
  }
  EXPECT_NE(r.out.find("\"motor_inertia\""), std::string::npos);
  EXPECT_NE(r.out.find("\"beam_damping\""), std::string::npos);
}
