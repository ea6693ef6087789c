// tipcast/plugin_registry.hpp: loading the real plugin directory, kinds, suggestions.
// (Refusals of broken libraries are tested in tests/plugins/loader.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "test_support.hpp"
#include "tipcast/plugin_registry.hpp"

using namespace tipcast;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kCoreKinds = {"basic.decimator", "basic.delay",      "basic.gain",     "basic.probe",
                                             "basic.signal",    "eval.score",       "replay.recording"};

std::vector<std::string> kind_names(const PluginRegistry& r) {
  std::vector<std::string> out;
  for (const KindInfo* k : r.kinds()) out.emplace_back(k->descriptor->kind);
  return out;
}

const PluginRegistry& loaded() {
  static const PluginRegistry* r = [] {
    auto* reg = new PluginRegistry();  // leaked: plugins are never unloaded
    const auto errors = reg->load_directory(tipcast_test::plugin_dir());
    if (!errors.empty()) throw std::runtime_error(errors.front());
    return reg;
  }();
  return *r;
}

}  // namespace

TEST(CorePluginRegistry, LoadsTheRealPluginDirectory) {
  PluginRegistry r;
  const auto errors = r.load_directory(tipcast_test::plugin_dir());
  EXPECT_TRUE(errors.empty()) << (errors.empty() ? "" : errors.front());
  const auto names = kind_names(r);
  for (const auto& k : kCoreKinds) EXPECT_NE(std::find(names.begin(), names.end(), k), names.end()) << k;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());

  const KindInfo* gain = r.find("basic.gain");
  ASSERT_NE(gain, nullptr);
  EXPECT_EQ(gain->plugin, "basic");
  EXPECT_FALSE(gain->version.empty());
  EXPECT_EQ(fs::path(gain->file).filename(), "libtipcast_basic.so");
  EXPECT_TRUE(fs::equivalent(fs::path(gain->file).parent_path(), tipcast_test::plugin_dir()));
  EXPECT_THAT(gain->descriptor->description, HasSubstr("gain"));
  EXPECT_EQ(r.find("eval.score")->plugin, "eval");
  EXPECT_EQ(r.find("replay.recording")->plugin, "replay");
  EXPECT_EQ(r.find("basic.gian"), nullptr);
  EXPECT_EQ(r.find(""), nullptr);
  // Only basic.delay may close a cycle.
  for (const KindInfo* k : r.kinds()) {
    const bool breaks = (k->descriptor->flags & kKindBreaksCycles) != 0;
    if (std::string(k->descriptor->kind).rfind("basic.", 0) == 0 || std::string(k->descriptor->kind) == "eval.score") {
      EXPECT_EQ(breaks, std::string(k->descriptor->kind) == "basic.delay") << k->descriptor->kind;
    }
  }
}

TEST(CorePluginRegistry, LoadingAFileTwiceIsHarmless) {
  PluginRegistry r;
  const auto file = tipcast_test::plugin_dir() / "libtipcast_basic.so";
  EXPECT_EQ(r.load(file), std::nullopt);
  const auto before = kind_names(r);
  EXPECT_EQ(r.load(file), std::nullopt);  // same file again: nothing happens, no "defined twice"
  EXPECT_EQ(r.load(tipcast_test::plugin_dir() / "." / "libtipcast_basic.so"), std::nullopt);  // same file, other spelling
  EXPECT_EQ(kind_names(r), before);
  EXPECT_EQ(before.size(), 5u);  // signal, gain, delay, decimator, probe
}

TEST(CorePluginRegistry, CreateRunsSetup) {
  const PluginRegistry& r = loaded();
  NodeSpec spec;
  auto node = r.create(*r.find("basic.gain"), spec);
  ASSERT_NE(node, nullptr);
  ASSERT_EQ(spec.inputs().size(), 1u);
  EXPECT_EQ(spec.inputs()[0].name, "in");
  EXPECT_EQ(spec.inputs()[0].type, MessageType::scalar);
  ASSERT_EQ(spec.outputs().size(), 1u);
  EXPECT_EQ(spec.outputs()[0].name, "out");
  EXPECT_EQ(spec.find_input("in"), 0);
  EXPECT_EQ(spec.find_input("nope"), -1);
  EXPECT_EQ(spec.find_output("out"), 0);
  ASSERT_NE(spec.find_param("gain"), nullptr);
  EXPECT_TRUE(spec.find_param("gain")->runtime);
  EXPECT_FALSE(spec.is_source());

  NodeSpec sig;
  auto source = r.create(*r.find("basic.signal"), sig);
  EXPECT_TRUE(sig.is_source());
  EXPECT_EQ(sig.find_param("shape")->choices.size(), 5u);

  // Every kind can be created and declares unique names.
  for (const KindInfo* k : r.kinds()) {
    NodeSpec s;
    auto n = r.create(*k, s);
    ASSERT_NE(n, nullptr) << k->descriptor->kind;
    std::vector<std::string> params;
    for (const auto& p : s.params()) params.push_back(p.name);
    std::sort(params.begin(), params.end());
    EXPECT_EQ(std::adjacent_find(params.begin(), params.end()), params.end()) << k->descriptor->kind;
  }
}

TEST(CorePluginRegistry, SuggestsCloseKindNames) {
  const PluginRegistry& r = loaded();
  EXPECT_EQ(r.suggest("basic.gian").at(0), "basic.gain");
  EXPECT_EQ(r.suggest("basic.sgnal").at(0), "basic.signal");
  EXPECT_EQ(r.suggest("eval.scor").at(0), "eval.score");
  EXPECT_EQ(r.suggest("replay.recordin").at(0), "replay.recording");
  EXPECT_EQ(r.suggest("gain").at(0), "basic.gain");  // the part after the family
  EXPECT_EQ(r.suggest("delay").at(0), "basic.delay");
  EXPECT_EQ(r.suggest("basic.gain").at(0), "basic.gain");
  EXPECT_TRUE(r.suggest("completely.unrelated.thing").empty());
  EXPECT_TRUE(r.suggest("xyzzy").empty());
  // Best first.
  const auto s = r.suggest("basic.prob");
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.front(), "basic.probe");
}

TEST(CorePluginRegistry, EditDistance) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("gain", "gain"), 0u);
  EXPECT_EQ(edit_distance("gian", "gain"), 2u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);
  EXPECT_EQ(edit_distance("basic.gain", "basic.gains"), 1u);
}

TEST(CorePluginRegistry, DefaultSearchPathFindsTheBuildTree) {
  // The test binary is build/tests/X: build/lib/tipcast is beside its bin-like directory.
  const auto dirs = PluginRegistry::default_search_path();
  bool found = false;
  for (const auto& d : dirs) {
    std::error_code ec;
    found |= fs::equivalent(d, tipcast_test::plugin_dir(), ec);
  }
  EXPECT_TRUE(found);

  const char* old = std::getenv("TIPCAST_PLUGIN_PATH");
  const std::string saved = old ? old : "";
  ::setenv("TIPCAST_PLUGIN_PATH", "/first/dir::/second/dir", 1);
  const auto with_env = PluginRegistry::default_search_path();
  if (old) {
    ::setenv("TIPCAST_PLUGIN_PATH", saved.c_str(), 1);
  } else {
    ::unsetenv("TIPCAST_PLUGIN_PATH");
  }
  ASSERT_GE(with_env.size(), 2u);
  EXPECT_EQ(with_env[with_env.size() - 2], fs::path("/first/dir"));  // in order, empty entries skipped
  EXPECT_EQ(with_env.back(), fs::path("/second/dir"));

  PluginRegistry r;
  EXPECT_TRUE(r.load_default().empty());
  EXPECT_NE(r.find("basic.gain"), nullptr);
}
