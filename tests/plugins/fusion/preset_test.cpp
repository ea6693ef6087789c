// fusion.ekf's `preset: FILE` (issue 19): the `fusion:` section of an identified preset
// fills the parameters the pipeline did not give (the pipeline's win), the other known
// sections are skipped, and an unknown section, key or value is an error at its FILE:LINE;
// `accel_bias` is taken off each reading.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "harness.hpp"
#include "tipcast/graph.hpp"

namespace {

namespace fs = std::filesystem;
using namespace tipcast;
using tipcast_test::build_errors;
using tipcast_test::build_pipeline;
using tipcast_test::run_pipeline;
using tipcast_test::yaml_list;

/// A folder of its own under the system's temporary one, removed at the end.
struct Folder {
  fs::path path;
  Folder() : path(fs::temp_directory_path() / ("tipcast_fusion_preset_" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~Folder() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

/// fusion.ekf fed a constant accelerometer reading; `params` its parameters' YAML body.
std::string pipeline(const std::string& params) {
  return "name: preset\nclock: fast\nduration: 1\nnodes:\n"
         "  acc: {kind: test.sequence, params: {type: vector3, t: " + yaml_list(1000, [](int i) { return i * 1e-3; }) +
         ", value: " + yaml_list(1000, [](int) { return 0.5; }) + "}}\n"
         "  fusion:\n    kind: fusion.ekf\n    params: {type: 5, " + params + "}\n    inputs: {accel: acc/out}\n";
}

const std::map<std::string, ParamValue>& values_of(const Graph& g, const std::string& node) {
  for (const auto& n : g.nodes)
    if (n.name == node) return n.param_values;
  throw std::runtime_error("no node " + node);
}

constexpr const char* kIdentified =
    "identified: {frequency: {value: 15.2, se: 0.1}}\n"
    "motor: {ke: 0.48}\n"
    "modal: {frequency: 15.2}\n"
    "rig: {platform_mass: 1.2}\n"
    "fusion:\n"
    "  accel_bias: 0.5\n"
    "  beam_frequency: 15.2\n"
    "  beam_damping: 0.012\n"
    "  history: 0.6\n";

TEST(FusionPreset, FillsWhatThePipelineDidNotGiveAndThePipelinesValuesWin) {
  Folder dir;
  dir.write("id.yaml", kIdentified);
  const std::string file = (dir.path / "p.yaml").string();
  const Graph g = build_pipeline(pipeline("preset: id.yaml, beam_damping: 0.03"), file);
  const auto& v = values_of(g, "fusion");
  EXPECT_EQ(v.at("accel_bias"), ParamValue(0.5));
  EXPECT_EQ(v.at("beam_frequency"), ParamValue(15.2));
  EXPECT_EQ(v.at("history"), ParamValue(0.6)) << "the filter's parameters too";
  EXPECT_EQ(v.at("beam_damping"), ParamValue(0.03)) << "the pipeline's value wins";
  EXPECT_EQ(v.at("camera_noise"), ParamValue(1.2 / 2602.0)) << "not in the file: the default";
}

TEST(FusionPreset, TheAccelerometerBiasIsTakenOffEachReading) {
  // A constant 0.5 m/s^2 reading at rest with no camera: integrated it drifts the
  // estimate (u = -0.5, w'' = -0.5: -0.25 m over 1 s); with the bias identified, it stays 0.
  Folder dir;
  dir.write("id.yaml", kIdentified);
  const std::string file = (dir.path / "p.yaml").string();
  const auto drift = run_pipeline(pipeline("accel_noise: 1.2"), {}, file).topic("fusion/estimate").back().as<Estimate>().value;
  const auto held = run_pipeline(pipeline("preset: id.yaml"), {}, file).topic("fusion/estimate").back().as<Estimate>().value;
  EXPECT_NEAR(drift, -0.25, 0.01);
  EXPECT_EQ(held, 0.0);
}

TEST(FusionPreset, UnknownSectionsKeysAndValuesAreErrorsAtTheirLine) {
  Folder dir;
  const std::string file = (dir.path / "p.yaml").string();
  dir.write("section.yaml", "fusion: {accel_bias: 0.1}\nfuson: {accel_bias: 0.1}\n");
  EXPECT_NE(build_errors(pipeline("preset: section.yaml"), file)
                .find("section.yaml:2:1: unknown section 'fuson' (expected identified, motor, vehicle, beam, payload, modal, "
                      "fusion or rig)"),
            std::string::npos)
      << build_errors(pipeline("preset: section.yaml"), file);
  dir.write("key.yaml", "motor: {ke: 0.48}\nfusion:\n  accel_bais: 0.1\n");
  EXPECT_NE(build_errors(pipeline("preset: key.yaml"), file)
                .find("key.yaml:3:3: unknown parameter 'accel_bais' in section 'fusion' (fusion.ekf's parameters)"),
            std::string::npos)
      << build_errors(pipeline("preset: key.yaml"), file);
  dir.write("range.yaml", "fusion:\n  beam_damping: 2\n");
  const std::string range = build_errors(pipeline("preset: range.yaml"), file);
  EXPECT_NE(range.find("range.yaml:2:17: "), std::string::npos) << range;
  EXPECT_NE(range.find("beam_damping"), std::string::npos) << range;
  dir.write("self.yaml", "fusion:\n  preset: other.yaml\n");
  EXPECT_NE(build_errors(pipeline("preset: self.yaml"), file).find("self.yaml:2:3: unknown parameter 'preset'"), std::string::npos);
  EXPECT_NE(build_errors(pipeline("preset: missing.yaml"), file).find("does not exist"), std::string::npos);
}

}  // namespace
