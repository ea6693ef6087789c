// The CMake package and the installed layout, as a plugin author and a user meet them:
// a plugin project outside the tree builds against this build tree (and against an
// install) with find_package(tipcast) and tipcast_add_plugin(), and an installed tipcast
// finds its own plugins without any environment variable.
//
// Slow: each test configures and compiles a small CMake project.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using tipcast_test::CommandResult;
using tipcast_test::read_file;
using tipcast_test::run_command;
using tipcast_test::TempDir;
using tipcast_test::write_file;
namespace fs = std::filesystem;

std::string describe(const CommandResult& r) { return "exit " + std::to_string(r.exit_code) + "\n" + r.out + r.err; }

/// Configures and builds the out-of-tree example plugin against the package in `tipcast_dir`.
void build_example_plugin(const fs::path& tipcast_dir, const fs::path& build) {
  const CommandResult configure =
      run_command(TIPCAST_CMAKE_COMMAND, {"-S", TIPCAST_OOT_SOURCE_DIR, "-B", build.string(),
                                          "-DCMAKE_BUILD_TYPE=Release", "-Dtipcast_DIR=" + tipcast_dir.string()});
  ASSERT_EQ(configure.exit_code, 0) << describe(configure);
  const CommandResult compile = run_command(TIPCAST_CMAKE_COMMAND, {"--build", build.string()});
  ASSERT_EQ(compile.exit_code, 0) << describe(compile);
  ASSERT_TRUE(fs::is_regular_file(build / "libtipcast_oot.so"));
}

std::vector<std::pair<std::string, std::string>> csv_rows(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    rows.emplace_back(line.substr(0, comma), line.substr(comma + 1));
  }
  return rows;
}

/// Runs `binary` on a sine doubled by oot.double and checks every output is twice its input.
void expect_doubling_run(const fs::path& binary, const fs::path& plugin_dir, const fs::path& tmp) {
  const fs::path pipeline = tmp / "double.yaml";
  write_file(pipeline, R"(name: oot
duration: 0.5
nodes:
  sig: {kind: basic.signal, params: {shape: sine, amplitude: 0.7, frequency: 3, rate: 100}}
  dbl: {kind: oot.double, inputs: {in: sig/out}}
)");
  const CommandResult run = run_command(binary.string(),
                                        {"run", pipeline.string(), "--fast", "--no-server", "--quiet", "--record",
                                         (tmp / "rec").string()},
                                        {{"TIPCAST_PLUGIN_PATH", plugin_dir.string()}});
  ASSERT_EQ(run.exit_code, 0) << describe(run);
  const auto in = csv_rows(read_file(tmp / "rec" / "sig.out.csv"));
  const auto out = csv_rows(read_file(tmp / "rec" / "dbl.out.csv"));
  ASSERT_EQ(in.size(), 51u);
  ASSERT_EQ(out.size(), in.size());
  int nonzero = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].first, in[i].first);
    const double x = std::stod(in[i].second);
    EXPECT_EQ(std::stod(out[i].second), 2 * x) << in[i].first;  // doubling is exact
    nonzero += x != 0;
  }
  EXPECT_GT(nonzero, 40);
}

nlohmann::json plugins_json(const fs::path& binary, const std::map<std::string, std::string>& env) {
  const CommandResult r = run_command(binary.string(), {"plugins", "--json"}, env);
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  return nlohmann::json::parse(r.out).at("kinds");
}

TEST(PluginPackage, OutOfTreePluginBuildsAgainstTheBuildTreeAndRuns) {
  TempDir tmp;
  build_example_plugin(tipcast_test::build_dir(), tmp / "build");
  if (HasFatalFailure()) return;

  bool found = false;
  for (const auto& k : plugins_json(tipcast_test::tipcast_binary(), {{"TIPCAST_PLUGIN_PATH", (tmp / "build").string()}})) {
    if (k.at("kind") != "oot.double") continue;
    found = true;
    EXPECT_EQ(k.at("plugin"), "oot");
    EXPECT_EQ(k.at("version"), "1.0.0");
    EXPECT_EQ(k.at("file"), fs::canonical(tmp / "build" / "libtipcast_oot.so").string());
    EXPECT_EQ(k.at("inputs").at(0).at("name"), "in");
  }
  EXPECT_TRUE(found) << "oot.double not listed";
  expect_doubling_run(tipcast_test::tipcast_binary(), tmp / "build", tmp.path());
}

TEST(PluginPackage, InstalledTipcastFindsItsPluginsAndBuildsOutOfTreePlugins) {
  TempDir tmp;
  const fs::path prefix = tmp / "prefix";
  const CommandResult install =
      run_command(TIPCAST_CMAKE_COMMAND, {"--install", tipcast_test::build_dir().string(), "--prefix", prefix.string()});
  ASSERT_EQ(install.exit_code, 0) << describe(install);
  const fs::path binary = prefix / TIPCAST_INSTALL_BINDIR / "tipcast";
  const fs::path plugins = prefix / TIPCAST_INSTALL_LIBDIR / "tipcast";
  ASSERT_TRUE(fs::is_regular_file(binary));
  EXPECT_TRUE(fs::is_regular_file(plugins / "libtipcast_basic.so"));
  EXPECT_TRUE(fs::is_regular_file(prefix / "include" / "tipcast" / "plugin.hpp"));
  EXPECT_TRUE(fs::is_regular_file(prefix / TIPCAST_INSTALL_LIBDIR / "cmake" / "tipcast" / "tipcastConfig.cmake"));
  EXPECT_TRUE(fs::is_regular_file(prefix / "share" / "tipcast" / "pipelines" / "default.yaml"));
  // No test fixture was installed.
  for (const auto& entry : fs::directory_iterator(plugins)) {
    EXPECT_THAT(entry.path().filename().string(), ::testing::Not(HasSubstr("fixture"))) << entry.path();
  }

  // No environment variable: the plugins are found beside the binary, in the prefix.
  std::vector<std::string> kinds;
  for (const auto& k : plugins_json(binary, {{"TIPCAST_PLUGIN_PATH", ""}})) {
    kinds.push_back(k.at("kind"));
    EXPECT_EQ(k.at("file").get<std::string>().rfind(fs::canonical(plugins).string() + "/", 0), 0u) << k.at("file");
  }
  EXPECT_THAT(kinds, Contains("basic.signal"));
  EXPECT_THAT(kinds, Contains("basic.gain"));
  EXPECT_THAT(kinds, Contains("eval.score"));
  EXPECT_THAT(kinds, Contains("replay.recording"));

  // Nothing installed points back into the build tree.
  if (fs::exists("/usr/bin/readelf")) {
    for (const fs::path& f : {binary, plugins / "libtipcast_basic.so"}) {
      const CommandResult elf = run_command("/usr/bin/readelf", {"-d", f.string()});
      EXPECT_THAT(elf.out, ::testing::Not(HasSubstr(tipcast_test::build_dir().string()))) << f;
    }
  }

  build_example_plugin(prefix / TIPCAST_INSTALL_LIBDIR / "cmake" / "tipcast", tmp / "oot");
  if (HasFatalFailure()) return;
  expect_doubling_run(binary, tmp / "oot", tmp.path());
}

}  // namespace
