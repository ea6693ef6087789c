// Every node kind's parameters come from described structs (issue 18: one parameter
// mechanism). For each kind of every plugin this build made (build/lib/tipcast, plus the
// test.sequence fixture), after setup():
//   - parameter names are unique;
//   - each default passes its own schema check (type, range, choices);
//   - each parameter belongs to a described struct (a non-empty group), and the kind's
//     parameter groups name every parameter exactly once;
//   - the structs' validate() accepts the defaults (a node must build with no parameters
//     given, unless one is required).
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "harness.hpp"
#include "tipcast/plugin_registry.hpp"
#include "tipcast/sdk/node.hpp"

namespace {

using namespace tipcast;

std::map<std::string, ParamValue> defaults_of(const NodeSpec& spec) {
  std::map<std::string, ParamValue> values;
  for (const ParamSpec& p : spec.params()) values[p.name] = p.default_value;
  return values;
}

TEST(ParamSchema, EveryKindsParametersComeFromDescribedStructs) {
  const auto kinds = tipcast_test::test_registry().kinds();
  ASSERT_FALSE(kinds.empty());
  std::set<std::string> checked_plugins;
  for (const KindInfo* kind : kinds) {
    const std::string name = kind->descriptor->kind;
    SCOPED_TRACE(name + " (plugin " + kind->plugin + ")");
    NodeSpec spec;
    auto node = tipcast_test::test_registry().create(*kind, spec);
    ASSERT_TRUE(node);

    std::set<std::string> names;
    for (const ParamSpec& p : spec.params()) {
      EXPECT_TRUE(names.insert(p.name).second) << "parameter '" << p.name << "' declared twice";
      EXPECT_EQ(check_param_value(p, p.default_value), std::nullopt)
          << "the default of '" << p.name << "' (" << param_value_text(p.default_value) << ") fails its own check";
    }

    checked_plugins.insert(kind->plugin);
    std::map<std::string, int> in_groups;
    for (const ParamGroup& g : spec.param_groups()) {
      for (const std::string& f : g.fields) ++in_groups[f];
    }
    for (const ParamSpec& p : spec.params()) {
      EXPECT_FALSE(p.group.empty()) << "'" << p.name << "' is not a field of a described struct";
      EXPECT_EQ(in_groups[p.name], 1) << "'" << p.name << "' is in " << in_groups[p.name] << " parameter groups";
    }
    EXPECT_EQ(in_groups.size(), spec.params().size()) << "a group names a parameter the kind does not have";
    const auto problem = spec.check_groups(defaults_of(spec));
    EXPECT_FALSE(problem) << "the defaults fail validate(): " << problem->field << " " << problem->message;
  }
  // Every family of the tree is loaded and checked.
  for (const char* plugin : {"basic", "devices", "eval", "faults", "fusion", "models", "odometry", "predict", "replay",
                             "rig", "signal", "vision", "testnodes"}) {
    EXPECT_TRUE(checked_plugins.count(plugin)) << "plugin '" << plugin << "' was not checked";
  }
}

}  // namespace
