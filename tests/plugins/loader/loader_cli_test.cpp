// What the binary does with plugins found through TIPCAST_PLUGIN_PATH and a pipeline's
// plugin_path: good ones add kinds; a refused library is a configuration error (exit 2)
// with its one-line reason, and nothing starts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace {

using ::testing::HasSubstr;
using tipcast_test::run_tipcast;
using tipcast_test::TempDir;
using tipcast_test::write_file;
namespace fs = std::filesystem;

fs::path fixture_dir(const std::string& case_dir) { return fs::path(TIPCAST_LOADER_FIXTURES) / case_dir; }

std::string abi_text(unsigned major, unsigned minor) { return std::to_string(major) + "." + std::to_string(minor); }

const std::string kAbiMajorReason = "plugin 'abi_major' was built for tipcast ABI " +
                                    abi_text(TIPCAST_ABI_MAJOR + 1, 0) + ", this runtime has ABI " +
                                    abi_text(TIPCAST_ABI_MAJOR, TIPCAST_ABI_MINOR) +
                                    " (needs the same major and a minor no newer)";

/// A pipeline in `dir` that doubles a constant 1.5 with the given kind (which takes `factor`).
fs::path write_fixture_pipeline(const fs::path& dir, const std::string& kind, const std::string& header = "") {
  const fs::path file = dir / "p.yaml";
  write_file(file, header + "duration: 0.05\nnodes:\n"
                            "  sig: {kind: basic.signal, params: {shape: constant, amplitude: 1.5, rate: 100}}\n"
                            "  fix: {kind: " + kind + ", params: {factor: 2}, inputs: {in: sig/out}}\n");
  return file;
}

std::vector<std::string> run_args(const fs::path& pipeline, const fs::path& record) {
  return {"run", pipeline.string(), "--fast", "--no-server", "--quiet", "--record", record.string()};
}

std::vector<std::string> kinds_of(const std::string& plugins_json) {
  std::vector<std::string> out;
  const nlohmann::json listing = nlohmann::json::parse(plugins_json);
  for (const auto& k : listing.at("kinds")) out.push_back(k.at("kind"));
  return out;
}

TEST(PluginLoaderCli, PluginPathEnvironmentAddsKinds) {
  TempDir tmp;
  const std::map<std::string, std::string> env = {{"TIPCAST_PLUGIN_PATH", fixture_dir("abi_older_minor").string()}};
  const auto listed = run_tipcast({"plugins", "--json"}, env);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const auto kinds = kinds_of(listed.out);
  EXPECT_THAT(kinds, ::testing::Contains("fixture.abi_older_minor"));
  EXPECT_THAT(kinds, ::testing::Contains("basic.signal"));

  const auto r = run_tipcast(run_args(write_fixture_pipeline(tmp.path(), "fixture.abi_older_minor"), tmp / "rec"), env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(tipcast_test::read_file(tmp / "rec" / "fix.out.csv"),
            "t,value\n0.000000000,3\n0.010000000,3\n0.020000000,3\n0.030000000,3\n0.040000000,3\n0.050000000,3\n");

  // Without the variable the kind is unknown, and the error says where it is used.
  const auto without = run_tipcast({"validate", (tmp / "p.yaml").string()}, {{"TIPCAST_PLUGIN_PATH", ""}});
  EXPECT_EQ(without.exit_code, 2);
  EXPECT_THAT(without.err, HasSubstr((tmp / "p.yaml").string() + ":4:15: error: unknown kind 'fixture.abi_older_minor'"));
}

TEST(PluginLoaderCli, BadPluginOnPluginPathEnvironmentIsAConfigurationError) {
  TempDir tmp;
  const fs::path lib = fixture_dir("abi_major") / "libtipcast_abi_major.so";
  const std::map<std::string, std::string> env = {{"TIPCAST_PLUGIN_PATH", fixture_dir("abi_major").string()}};
  const std::string expected = "tipcast: error: " + lib.string() + ": " + kAbiMajorReason + "\n";

  const auto listed = run_tipcast({"plugins", "--json"}, env);
  EXPECT_EQ(listed.exit_code, 2);
  EXPECT_EQ(listed.err, expected);
  EXPECT_EQ(listed.out, "");

  // Even a pipeline that does not use the plugin does not start: the stale library has to go.
  const fs::path pipeline = write_fixture_pipeline(tmp.path(), "basic.gain");
  const auto r = run_tipcast(run_args(pipeline, tmp / "rec"), env);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, expected);
  EXPECT_FALSE(fs::exists(tmp / "rec"));
}

TEST(PluginLoaderCli, EveryKindOfBadLibraryOnThePathIsReportedInOneLine) {
  const struct {
    const char* dir;
    const char* reason;
  } cases[] = {
      {"fake", ": not a loadable library ("},
      {"not_plugin", ": not a tipcast plugin (no 'tipcast_plugin_descriptor' symbol)"},
      {"abi_newer_minor", "plugin 'abi_newer_minor' was built for tipcast ABI"},
      {"duplicate", ": kind 'fixture.same' is already defined by "},
  };
  for (const auto& c : cases) {
    const auto r = run_tipcast({"plugins"}, {{"TIPCAST_PLUGIN_PATH", fixture_dir(c.dir).string()}});
    EXPECT_EQ(r.exit_code, 2) << c.dir;
    EXPECT_THAT(r.err, ::testing::StartsWith("tipcast: error: " + fixture_dir(c.dir).string() + "/")) << c.dir;
    EXPECT_THAT(r.err, HasSubstr(c.reason)) << c.dir;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

// The first kind of the copy's own list (basic.signal) is the one named.
TEST(PluginLoaderCli, DuplicateOfABuiltInKindNamesBothFiles) {
  TempDir tmp;
  fs::create_directories(tmp / "copy");
  fs::copy_file(tipcast_test::plugin_dir() / "libtipcast_basic.so", tmp / "copy" / "libtipcast_basic2.so");
  const auto r = run_tipcast({"plugins"}, {{"TIPCAST_PLUGIN_PATH", (tmp / "copy").string()}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "tipcast: error: " + (tmp / "copy" / "libtipcast_basic2.so").string() +
                       ": kind 'basic.signal' is already defined by " +
                       fs::canonical(tipcast_test::plugin_dir() / "libtipcast_basic.so").string() + "\n");
}

TEST(PluginLoaderCli, NamingTheBuiltInPluginDirectoryAgainIsHarmless) {
  // The same files reached twice are loaded once, not reported as duplicates.
  const auto r = run_tipcast({"plugins", "--json"}, {{"TIPCAST_PLUGIN_PATH", tipcast_test::plugin_dir().string() + ":" +
                                                                                (tipcast_test::plugin_dir() / "..").string() +
                                                                                "/tipcast"}});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(kinds_of(r.out), ::testing::Contains("basic.gain"));
}

TEST(PluginLoaderCli, MissingPluginPathEnvironmentDirectoryIsReported) {
  TempDir tmp;
  const auto r = run_tipcast({"plugins"}, {{"TIPCAST_PLUGIN_PATH", (tmp / "nowhere").string()}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "tipcast: error: " + (tmp / "nowhere").string() + ": plugin directory not found\n");
}

TEST(PluginLoaderCli, PipelinePluginPathIsRelativeToThePipelineFile) {
  TempDir tmp;
  fs::create_directories(tmp / "pipelines" / "plugins");
  fs::copy_file(fixture_dir("abi_older_minor") / "libtipcast_abi_older_minor.so",
                tmp / "pipelines" / "plugins" / "libtipcast_abi_older_minor.so");
  const fs::path pipeline =
      write_fixture_pipeline(tmp / "pipelines", "fixture.abi_older_minor", "plugin_path: [plugins]\n");
  // Run from elsewhere: the path is found from the file, not from the working directory.
  const auto r = run_tipcast(run_args(pipeline, tmp / "rec"), {{"TIPCAST_PLUGIN_PATH", ""}});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(tipcast_test::read_file(tmp / "rec" / "fix.out.csv"), HasSubstr("\n0.050000000,3\n"));

  // A single file may be named too.
  write_fixture_pipeline(tmp / "pipelines", "fixture.abi_older_minor",
                         "plugin_path: plugins/libtipcast_abi_older_minor.so\n");
  EXPECT_EQ(run_tipcast({"validate", pipeline.string()}, {{"TIPCAST_PLUGIN_PATH", ""}}).exit_code, 0);
}

TEST(PluginLoaderCli, BadPluginOnPipelinePluginPathIsReportedAtThatEntry) {
  TempDir tmp;
  const fs::path lib = fixture_dir("abi_major") / "libtipcast_abi_major.so";
  for (const fs::path& entry : {fixture_dir("abi_major"), lib}) {
    const std::string header = "plugin_path:\n  - " + entry.string() + "\n";
    const fs::path pipeline = write_fixture_pipeline(tmp.path(), "basic.gain", header);
    const auto r = run_tipcast(run_args(pipeline, tmp / "rec"), {{"TIPCAST_PLUGIN_PATH", ""}});
    EXPECT_EQ(r.exit_code, 2) << entry;
    EXPECT_EQ(r.err, pipeline.string() + ":2:5: error: plugin_path: " + lib.string() + ": " + kAbiMajorReason + "\n");
    EXPECT_FALSE(fs::exists(tmp / "rec"));
  }

  const fs::path pipeline = write_fixture_pipeline(tmp.path(), "basic.gain", "plugin_path: [here, nowhere]\n");
  fs::create_directories(tmp / "here");
  const auto r = run_tipcast({"validate", pipeline.string()}, {{"TIPCAST_PLUGIN_PATH", ""}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(pipeline.string() + ":1:21: error: plugin_path: " + (tmp / "nowhere").string()));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
