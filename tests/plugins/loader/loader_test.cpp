// PluginRegistry on good and bad libraries: every refusal is one line naming the file and
// the reason, a refused library leaves no kinds behind, and loaded libraries stay mapped.
#include <dlfcn.h>
#include <stdlib.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "test_support.hpp"
#include "tipcast/plugin_registry.hpp"

namespace {

using namespace tipcast;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path fixture(const std::string& case_dir, const std::string& lib) {
  return fs::path(TIPCAST_LOADER_FIXTURES) / case_dir / lib;
}

std::string abi(unsigned major, unsigned minor) { return std::to_string(major) + "." + std::to_string(minor); }

void expect_one_line(const std::optional<std::string>& reason) {
  ASSERT_TRUE(reason.has_value());
  EXPECT_EQ(reason->find('\n'), std::string::npos) << *reason;
}

TEST(PluginLoader, LoadsTheBuiltInPluginsAndTheirKinds) {
  PluginRegistry registry;
  const fs::path basic = tipcast_test::plugin_dir() / "libtipcast_basic.so";
  EXPECT_EQ(registry.load(basic), std::nullopt);
  const KindInfo* gain = registry.find("basic.gain");
  ASSERT_NE(gain, nullptr);
  EXPECT_EQ(gain->plugin, "basic");
  EXPECT_EQ(gain->file, fs::canonical(basic).string());
  EXPECT_EQ(registry.find("basic.nope"), nullptr);
  std::vector<std::string> names;
  for (const KindInfo* k : registry.kinds()) names.push_back(k->descriptor->kind);
  EXPECT_THAT(names, ElementsAre("basic.decimator", "basic.delay", "basic.gain", "basic.probe", "basic.signal"));
  EXPECT_NE(registry.find("basic.delay")->descriptor->flags & kKindBreaksCycles, 0u);
  EXPECT_EQ(registry.find("basic.gain")->descriptor->flags & kKindBreaksCycles, 0u);
}

TEST(PluginLoader, LoadingTheSameFileTwiceIsHarmless) {
  PluginRegistry registry;
  const fs::path basic = tipcast_test::plugin_dir() / "libtipcast_basic.so";
  ASSERT_EQ(registry.load(basic), std::nullopt);
  // Again, through another spelling of the path and through a symlink: the same library.
  EXPECT_EQ(registry.load(tipcast_test::plugin_dir() / ".." / "tipcast" / "libtipcast_basic.so"), std::nullopt);
  tipcast_test::TempDir tmp;
  fs::create_symlink(basic, tmp / "libtipcast_link.so");
  EXPECT_EQ(registry.load(tmp / "libtipcast_link.so"), std::nullopt);
  EXPECT_EQ(registry.kinds().size(), 5u);
}

TEST(PluginLoader, MissingFile) {
  PluginRegistry registry;
  tipcast_test::TempDir tmp;
  const auto reason = registry.load(tmp / "libtipcast_gone.so");
  expect_one_line(reason);
  EXPECT_EQ(*reason, (tmp / "libtipcast_gone.so").string() + ": plugin file not found");
}

TEST(PluginLoader, TextFileNamedLikeAPluginIsNotLoadable) {
  PluginRegistry registry;
  const fs::path fake = fixture("fake", "libtipcast_fake.so");
  ASSERT_TRUE(fs::is_regular_file(fake));
  const auto reason = registry.load(fake);
  expect_one_line(reason);
  EXPECT_THAT(*reason, ::testing::StartsWith(fake.string() + ": not a loadable library ("));
  EXPECT_TRUE(registry.kinds().empty());
}

TEST(PluginLoader, LibraryWithAnUnresolvedSymbolIsNotLoadable) {
  PluginRegistry registry;
  const auto reason = registry.load(fixture("unresolved", "libtipcast_unresolved.so"));
  expect_one_line(reason);
  EXPECT_THAT(*reason, HasSubstr(": not a loadable library ("));
  EXPECT_THAT(*reason, HasSubstr("tipcast_fixture_symbol_nobody_defines"));
}

TEST(PluginLoader, SharedLibraryWithoutDescriptorIsNoPlugin) {
  PluginRegistry registry;
  const fs::path lib = fixture("not_plugin", "libtipcast_not_plugin.so");
  const auto reason = registry.load(lib);
  expect_one_line(reason);
  EXPECT_EQ(*reason, lib.string() + ": not a tipcast plugin (no 'tipcast_plugin_descriptor' symbol)");
}

TEST(PluginLoader, NullDescriptorIsNoPlugin) {
  PluginRegistry registry;
  const fs::path lib = fixture("null_descriptor", "libtipcast_null_descriptor.so");
  EXPECT_EQ(registry.load(lib), lib.string() + ": not a tipcast plugin (descriptor is null)");
}

TEST(PluginLoader, WrongAbiMajorIsRefusedNamingBothVersions) {
  PluginRegistry registry;
  const fs::path lib = fixture("abi_major", "libtipcast_abi_major.so");
  const auto reason = registry.load(lib);
  expect_one_line(reason);
  EXPECT_EQ(*reason, lib.string() + ": plugin 'abi_major' was built for tipcast ABI " +
                         abi(TIPCAST_ABI_MAJOR + 1, 0) + ", this runtime has ABI " +
                         abi(TIPCAST_ABI_MAJOR, TIPCAST_ABI_MINOR) + " (needs the same major and a minor no newer)");
  EXPECT_EQ(registry.find("fixture.abi_major"), nullptr);
}

TEST(PluginLoader, NewerAbiMinorIsRefused) {
  PluginRegistry registry;
  const fs::path lib = fixture("abi_newer_minor", "libtipcast_abi_newer_minor.so");
  const auto reason = registry.load(lib);
  expect_one_line(reason);
  EXPECT_THAT(*reason, HasSubstr("plugin 'abi_newer_minor' was built for tipcast ABI " +
                                 abi(TIPCAST_ABI_MAJOR, TIPCAST_ABI_MINOR + 1) + ", this runtime has ABI " +
                                 abi(TIPCAST_ABI_MAJOR, TIPCAST_ABI_MINOR)));
  EXPECT_EQ(registry.find("fixture.abi_newer_minor"), nullptr);
}

TEST(PluginLoader, OlderOrEqualAbiMinorIsAccepted) {
  PluginRegistry registry;
  const fs::path lib = fixture("abi_older_minor", "libtipcast_abi_older_minor.so");
  EXPECT_EQ(registry.load(lib), std::nullopt);
  const KindInfo* k = registry.find("fixture.abi_older_minor");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->plugin, "abi_older_minor");
  EXPECT_EQ(k->version, "0.0.1");
  // The fixture claims the minor before the runtime's (the same while the runtime is at .0).
  using Fn = const PluginDescriptor* (*)();
  void* handle = dlopen(lib.c_str(), RTLD_NOW | RTLD_NOLOAD);
  ASSERT_NE(handle, nullptr);
  const PluginDescriptor* d = reinterpret_cast<Fn>(dlsym(handle, TIPCAST_PLUGIN_SYMBOL))();
  EXPECT_EQ(d->abi_major, static_cast<std::uint32_t>(TIPCAST_ABI_MAJOR));
  EXPECT_EQ(d->abi_minor, TIPCAST_ABI_MINOR > 0 ? TIPCAST_ABI_MINOR - 1u : 0u);
  dlclose(handle);
}

TEST(PluginLoader, DuplicateKindIsRefusedNamingBothFilesAndLeavesNoTrace) {
  PluginRegistry registry;
  const fs::path a = fixture("duplicate", "libtipcast_dup_a.so");
  const fs::path b = fixture("duplicate", "libtipcast_dup_b.so");
  ASSERT_EQ(registry.load(a), std::nullopt);
  const auto reason = registry.load(b);
  expect_one_line(reason);
  EXPECT_EQ(*reason, b.string() + ": kind 'fixture.same' is already defined by " + a.string());
  EXPECT_EQ(registry.find("fixture.same")->file, a.string());
  EXPECT_NE(registry.find("fixture.only_a"), nullptr);
  EXPECT_EQ(registry.find("fixture.only_b"), nullptr);  // nothing of the refused plugin registered

  // A refused file is not remembered as loaded: on its own it loads.
  PluginRegistry fresh;
  EXPECT_EQ(fresh.load(b), std::nullopt);
  EXPECT_NE(fresh.find("fixture.only_b"), nullptr);
}

TEST(PluginLoader, KindDefinedTwiceInOnePluginIsRefused) {
  PluginRegistry registry;
  const fs::path lib = fixture("twice", "libtipcast_twice.so");
  EXPECT_EQ(registry.load(lib), lib.string() + ": kind 'fixture.twice' is defined twice");
  EXPECT_TRUE(registry.kinds().empty());
}

TEST(PluginLoader, LoadDirectoryLoadsEverySoFileInNameOrderAndReportsEachRefusal) {
  PluginRegistry registry;
  const fs::path dir = fs::path(TIPCAST_LOADER_FIXTURES) / "duplicate";
  const auto errors = registry.load_directory(dir);
  ASSERT_EQ(errors.size(), 1u);  // dup_a sorts first and wins
  EXPECT_THAT(errors[0], ::testing::StartsWith((dir / "libtipcast_dup_b.so").string() + ": kind 'fixture.same'"));
  EXPECT_NE(registry.find("fixture.only_a"), nullptr);

  tipcast_test::TempDir tmp;
  tipcast_test::write_file(tmp / "README.txt", "not a library, and not named like one: ignored\n");
  fs::copy_file(fixture("abi_older_minor", "libtipcast_abi_older_minor.so"), tmp / "libtipcast_copy.so");
  PluginRegistry other;
  EXPECT_TRUE(other.load_directory(tmp.path()).empty());
  EXPECT_NE(other.find("fixture.abi_older_minor"), nullptr);

  EXPECT_THAT(other.load_directory(tmp / "nowhere"),
              ElementsAre((tmp / "nowhere").string() + ": plugin directory not found"));
}

TEST(PluginLoader, DefaultSearchPathIsBesideTheBinaryThenTipcastPluginPath) {
  // The test binary lives in build/tests/, so build/lib/tipcast/ is "beside" it, as for
  // build/bin/tipcast.
  const char* old = std::getenv("TIPCAST_PLUGIN_PATH");
  const std::string saved = old ? old : "";
  setenv("TIPCAST_PLUGIN_PATH", "/tmp/tipcast-a::/tmp/tipcast-b:", 1);
  const auto dirs = PluginRegistry::default_search_path();
  if (old) {
    setenv("TIPCAST_PLUGIN_PATH", saved.c_str(), 1);
  } else {
    unsetenv("TIPCAST_PLUGIN_PATH");
  }
  ASSERT_GE(dirs.size(), 3u);
  EXPECT_EQ(fs::canonical(dirs[0]), fs::canonical(tipcast_test::plugin_dir()));
  EXPECT_EQ(dirs[dirs.size() - 2], fs::path("/tmp/tipcast-a"));
  EXPECT_EQ(dirs.back(), fs::path("/tmp/tipcast-b"));
}

TEST(PluginLoader, SuggestsCloseKindNames) {
  PluginRegistry registry;
  ASSERT_EQ(registry.load(tipcast_test::plugin_dir() / "libtipcast_basic.so"), std::nullopt);
  EXPECT_THAT(registry.suggest("basic.gian"), ::testing::Contains("basic.gain"));
  EXPECT_EQ(registry.suggest("gain").front(), "basic.gain");
  EXPECT_TRUE(registry.suggest("something.else.entirely").empty());
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(PluginLoader, LibrariesStayLoadedWhileTheirNodesLive) {
  const fs::path lib = fixture("abi_older_minor", "libtipcast_abi_older_minor.so");
  std::unique_ptr<Node> node;
  {
    auto registry = std::make_unique<PluginRegistry>();
    ASSERT_EQ(registry->load(lib), std::nullopt);
    NodeSpec spec;
    node = registry->create(*registry->find("fixture.abi_older_minor"), spec);
    EXPECT_EQ(spec.outputs().at(0).name, "out");
  }
  // The registry is gone; the library must not have been closed: the node's code is still
  // mapped, so calling into it and deleting it work.
  void* handle = dlopen(lib.c_str(), RTLD_NOW | RTLD_NOLOAD);
  EXPECT_NE(handle, nullptr) << "the plugin library was unloaded";
  if (handle) dlclose(handle);
  NodeSpec again;
  node->setup(again);
  EXPECT_EQ(again.params().at(0).name, "factor");
  node.reset();
  handle = dlopen(lib.c_str(), RTLD_NOW | RTLD_NOLOAD);
  EXPECT_NE(handle, nullptr);
  if (handle) dlclose(handle);
}

}  // namespace
