// Checks a node kind's parameter schema against the described structs it declares (issue
// 18): the same fields in the same order, each with the struct's name, type, default,
// range, choices, unit, runtime flag, text and group; every default within its own range;
// and against the schema as it was before the structs (a pinned table), so that moving a
// parameter into a struct cannot change what a pipeline sees. Used by the fusion and the
// predict tests.
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "harness.hpp"
#include "tipcast/plugin_registry.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast_test {

/// The schema node kind `kind` declares in setup().
inline tipcast::NodeSpec schema_of(const std::string& kind) {
  const auto& registry = test_registry();
  const tipcast::KindInfo* info = registry.find(kind);
  if (!info) throw std::runtime_error("no kind " + kind);
  tipcast::NodeSpec spec;
  registry.create(*info, spec);  // the node goes, its schema stays (nothing here assigns a value)
  return spec;
}

/// A described struct as the group of parameters a node declares with spec.params(S, group).
struct StructGroup {
  std::string group;
  std::vector<tipcast::ParamSpec> fields;
};

template <tipcast::DescribedParams S>
StructGroup group_of(std::string group) {
  StructGroup g{std::move(group), {}};
  for (const auto& f : tipcast::fields_of<S>().fields()) g.fields.push_back(f.spec);
  return g;
}

/// The node's schema is exactly the structs' fields, in the order of `groups`; its group
/// set is theirs; every default passes its own range and choices.
inline void expect_schema_is_structs(const std::string& kind, const std::vector<StructGroup>& groups) {
  SCOPED_TRACE(kind);
  const tipcast::NodeSpec spec = schema_of(kind);
  std::vector<tipcast::ParamSpec> expected;
  std::set<std::string> group_names;
  for (const auto& g : groups) {
    group_names.insert(g.group);
    for (auto f : g.fields) {
      f.group = g.group;
      expected.push_back(f);
    }
  }
  const auto& got = spec.params();
  ASSERT_EQ(got.size(), expected.size()) << "every parameter comes from one of the structs, and each field is one parameter";
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& g = got[i];
    const auto& e = expected[i];
    SCOPED_TRACE(e.name);
    EXPECT_EQ(g.name, e.name);
    EXPECT_EQ(g.type, e.type);
    EXPECT_EQ(g.default_value, e.default_value);
    EXPECT_EQ(g.min, e.min);
    EXPECT_EQ(g.max, e.max);
    EXPECT_EQ(g.choices, e.choices);
    EXPECT_EQ(g.unit, e.unit);
    EXPECT_EQ(g.runtime, e.runtime);
    EXPECT_EQ(g.description, e.description);
    EXPECT_EQ(g.group, e.group);
    EXPECT_FALSE(g.required);
    EXPECT_EQ(tipcast::check_param_value(g, g.default_value), std::nullopt) << "the default passes its own check";
  }
  std::set<std::string> got_groups;
  for (const auto& g : spec.param_groups()) got_groups.insert(g.name);
  EXPECT_EQ(got_groups, group_names);
  EXPECT_EQ(spec.check_groups({}), std::nullopt) << "the defaults pass every struct's validate()";
}

/// One parameter as a pipeline saw it before the structs.
struct Pinned {
  std::string name;
  tipcast::ParamValue default_value;
  std::optional<double> min, max;
  std::string unit;
  bool runtime = false;
  std::vector<std::string> choices = {};
};

/// Names, defaults, ranges, units, runtime flags and choices are the pinned ones (any order).
inline void expect_schema_pinned(const std::string& kind, const std::vector<Pinned>& pinned) {
  SCOPED_TRACE(kind);
  const tipcast::NodeSpec spec = schema_of(kind);
  EXPECT_EQ(spec.params().size(), pinned.size());
  for (const auto& p : pinned) {
    SCOPED_TRACE(p.name);
    const tipcast::ParamSpec* s = spec.find_param(p.name);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->default_value, p.default_value);
    EXPECT_EQ(s->min, p.min);
    EXPECT_EQ(s->max, p.max);
    EXPECT_EQ(s->unit, p.unit);
    EXPECT_EQ(s->runtime, p.runtime);
    EXPECT_EQ(s->choices, p.choices);
  }
}

}  // namespace tipcast_test
