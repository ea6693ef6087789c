// tipcast/param.hpp: parameter schema, validation, normalisation, text and JSON forms.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core_helpers.hpp"
#include "tipcast/node.hpp"
#include "tipcast/param.hpp"

using namespace tipcast;
using tipcast_core_test::build_errors;
using tipcast_core_test::registry;

namespace {

ParamSpec spec_of(ParamType type) {
  ParamSpec s;
  s.name = std::string("p");
  s.type = type;
  return s;
}

ParamSpec ranged(ParamType type, double lo, double hi) {
  ParamSpec s = spec_of(type);
  s.min = lo;
  s.max = hi;
  return s;
}

/// The refusal reason, or "" when the value is accepted.
std::string why(const ParamSpec& s, const ParamValue& v) { return check_param_value(s, v).value_or(""); }

using ::testing::HasSubstr;

}  // namespace

TEST(CoreParams, DeclarationRecordsSchemaAndDefault) {
  NodeSpec spec;
  Param<double> gain;
  Param<std::int64_t> n;
  Param<std::string> shape;
  Param<bool> flag;
  Param<std::vector<double>> list;
  Param<YamlText> table;
  spec.param(gain, "gain", 2.5, "multiplies").range(-10, 10).unit("V").runtime();
  spec.param(n, "n", 3, "count").min(1);
  spec.param(shape, "shape", "sine", "shape").choices({"sine", "step"}).required();
  spec.param(flag, "flag", true, "a flag");
  spec.param(list, "list", {1.0, 2.0}, "numbers").max(5);
  spec.param(table, "table", "{a: 1}", "structured");

  EXPECT_EQ(gain.get(), 2.5);  // the member holds the default from the start
  EXPECT_EQ(n.get(), 3);
  EXPECT_EQ(shape.get(), "sine");
  EXPECT_TRUE(flag.get());
  EXPECT_EQ(list.get(), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(table->text, "{a: 1}");

  ASSERT_EQ(spec.params().size(), 6u);
  const ParamSpec* g = spec.find_param("gain");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->type, ParamType::number);
  EXPECT_EQ(std::get<double>(g->default_value), 2.5);
  EXPECT_EQ(g->min, -10.0);
  EXPECT_EQ(g->max, 10.0);
  EXPECT_EQ(g->unit, "V");
  EXPECT_EQ(g->description, "multiplies");
  EXPECT_TRUE(g->runtime);
  EXPECT_FALSE(g->required);
  EXPECT_EQ(spec.find_param("n")->type, ParamType::integer);
  EXPECT_EQ(spec.find_param("n")->min, 1.0);
  EXPECT_FALSE(spec.find_param("n")->max.has_value());
  EXPECT_FALSE(spec.find_param("n")->runtime);
  EXPECT_EQ(spec.find_param("shape")->choices, (std::vector<std::string>{"sine", "step"}));
  EXPECT_TRUE(spec.find_param("shape")->required);
  EXPECT_EQ(spec.find_param("flag")->type, ParamType::boolean);
  EXPECT_EQ(spec.find_param("list")->type, ParamType::number_list);
  EXPECT_EQ(spec.find_param("list")->max, 5.0);
  EXPECT_EQ(spec.find_param("table")->type, ParamType::yaml);
  EXPECT_EQ(spec.find_param("nope"), nullptr);

  // assign() writes into the member.
  spec.find_param("gain")->assign(ParamValue{-1.5});
  EXPECT_EQ(gain.get(), -1.5);
  spec.find_param("table")->assign(ParamValue{std::string("[1, 2]")});
  EXPECT_EQ(table->text, "[1, 2]");
}

TEST(CoreParams, TypeNames) {
  EXPECT_EQ(param_type_name(ParamType::boolean), "bool");
  EXPECT_EQ(param_type_name(ParamType::integer), "int");
  EXPECT_EQ(param_type_name(ParamType::number), "double");
  EXPECT_EQ(param_type_name(ParamType::string), "string");
  EXPECT_EQ(param_type_name(ParamType::number_list), "double[]");
  EXPECT_EQ(param_type_name(ParamType::string_list), "string[]");
  EXPECT_EQ(param_type_name(ParamType::yaml), "yaml");
}

TEST(CoreParams, WrongTypeIsRefused) {
  EXPECT_EQ(why(spec_of(ParamType::boolean), true), "");
  EXPECT_THAT(why(spec_of(ParamType::boolean), std::int64_t{1}), HasSubstr("expects bool, got 1"));
  EXPECT_THAT(why(spec_of(ParamType::boolean), std::string("yes")), HasSubstr("expects bool"));
  EXPECT_EQ(why(spec_of(ParamType::integer), std::int64_t{4}), "");
  EXPECT_THAT(why(spec_of(ParamType::integer), 2.5), HasSubstr("expects int, got 2.5"));
  EXPECT_THAT(why(spec_of(ParamType::integer), true), HasSubstr("expects int"));
  EXPECT_EQ(why(spec_of(ParamType::number), 2.5), "");
  EXPECT_EQ(why(spec_of(ParamType::number), std::int64_t{2}), "");  // widened
  EXPECT_THAT(why(spec_of(ParamType::number), std::string("2.5")), HasSubstr("expects double, got '2.5'"));
  EXPECT_THAT(why(spec_of(ParamType::number), false), HasSubstr("expects double"));
  EXPECT_THAT(why(spec_of(ParamType::number), std::vector<double>{1}), HasSubstr("expects double"));
  EXPECT_EQ(why(spec_of(ParamType::string), std::string("x")), "");
  EXPECT_THAT(why(spec_of(ParamType::string), 1.0), HasSubstr("expects string"));
  EXPECT_EQ(why(spec_of(ParamType::number_list), (std::vector<double>{1, 2})), "");
  EXPECT_THAT(why(spec_of(ParamType::number_list), std::vector<std::string>{"a"}), HasSubstr("expects double[]"));
  EXPECT_EQ(why(spec_of(ParamType::string_list), std::vector<std::string>{"a"}), "");
  EXPECT_EQ(why(spec_of(ParamType::string_list), std::string("a")), "");
  EXPECT_THAT(why(spec_of(ParamType::string_list), 1.0), HasSubstr("expects string[]"));
  EXPECT_EQ(why(spec_of(ParamType::yaml), std::string("{a: 1}")), "");
  EXPECT_THAT(why(spec_of(ParamType::yaml), 1.0), HasSubstr("expects yaml"));
}

TEST(CoreParams, RangeIsInclusiveAndChecked) {
  const ParamSpec num = ranged(ParamType::number, 0.0, 10.0);
  EXPECT_EQ(why(num, 0.0), "");
  EXPECT_EQ(why(num, 10.0), "");
  EXPECT_EQ(why(num, 5.0), "");
  EXPECT_EQ(why(num, -0.5), "must be at least 0, got -0.5");
  EXPECT_EQ(why(num, 10.25), "must be at most 10, got 10.25");
  EXPECT_EQ(why(num, std::int64_t{11}), "must be at most 10, got 11");  // integers too
  EXPECT_EQ(why(num, std::nextafter(0.0, -1.0)), "must be at least 0, got -5e-324");

  const ParamSpec integer = ranged(ParamType::integer, 1, 5);
  EXPECT_EQ(why(integer, std::int64_t{1}), "");
  EXPECT_EQ(why(integer, std::int64_t{5}), "");
  EXPECT_EQ(why(integer, std::int64_t{0}), "must be at least 1, got 0");
  EXPECT_EQ(why(integer, std::int64_t{6}), "must be at most 5, got 6");

  ParamSpec only_min = spec_of(ParamType::number);
  only_min.min = 1e-9;
  EXPECT_EQ(why(only_min, 1e300), "");
  EXPECT_NE(why(only_min, 0.0), "");

  const ParamSpec list = ranged(ParamType::number_list, -1, 1);
  EXPECT_EQ(why(list, (std::vector<double>{-1, 0, 1})), "");
  EXPECT_EQ(why(list, (std::vector<double>{0, 2})), "element must be at most 1, got 2");
  EXPECT_EQ(why(list, 3.0), "must be at most 1, got 3");  // a single number is a one-element list
  EXPECT_EQ(why(list, std::vector<double>{}), "");
}

TEST(CoreParams, NonFiniteNumbersAreRefused) {
  const ParamSpec num = spec_of(ParamType::number);  // even without a range
  EXPECT_THAT(why(num, std::numeric_limits<double>::quiet_NaN()), HasSubstr("finite"));
  EXPECT_THAT(why(num, std::numeric_limits<double>::infinity()), HasSubstr("finite"));
  EXPECT_THAT(why(num, -std::numeric_limits<double>::infinity()), HasSubstr("finite"));
  EXPECT_THAT(why(spec_of(ParamType::number_list), std::vector<double>{1, std::nan("")}), HasSubstr("finite"));
}

TEST(CoreParams, ChoicesAreEnforced) {
  ParamSpec s = spec_of(ParamType::string);
  s.choices = {"constant", "sine", "step"};
  EXPECT_EQ(why(s, std::string("sine")), "");
  EXPECT_EQ(why(s, std::string("ramp")), "must be one of constant, sine, step, got 'ramp'");
  EXPECT_NE(why(s, std::string("Sine")), "");  // exact match only
  EXPECT_NE(why(s, std::string("")), "");
}

TEST(CoreParams, RequiredParameterMustBeGiven) {
  // replay.recording declares `dir` required: leaving it out is a configuration error at the node.
  const auto errors = build_errors(
      "nodes:\n"
      "  replay:\n"
      "    kind: replay.recording\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_THAT(errors[0].message, HasSubstr("node 'replay' (replay.recording) needs parameter 'dir'"));
  EXPECT_EQ(errors[0].pos.line, 2);
  EXPECT_EQ(errors[0].pos.column, 3);
}

TEST(CoreParams, NormalizationWidensForAssignment) {
  const ParamSpec num = spec_of(ParamType::number);
  const ParamValue widened = normalize_param_value(num, std::int64_t{3});
  ASSERT_TRUE(std::holds_alternative<double>(widened));
  EXPECT_EQ(std::get<double>(widened), 3.0);
  EXPECT_EQ(normalize_param_value(num, 2.5), ParamValue{2.5});

  const ParamSpec list = spec_of(ParamType::number_list);
  EXPECT_EQ(normalize_param_value(list, std::int64_t{2}), ParamValue{std::vector<double>{2.0}});
  EXPECT_EQ(normalize_param_value(list, 0.5), ParamValue{std::vector<double>{0.5}});
  EXPECT_EQ(normalize_param_value(list, (std::vector<double>{1, 2})), (ParamValue{std::vector<double>{1, 2}}));

  const ParamSpec strings = spec_of(ParamType::string_list);
  EXPECT_EQ(normalize_param_value(strings, std::string("a")), ParamValue{std::vector<std::string>{"a"}});

  // Integers stay integers for integer parameters.
  const ParamValue i = normalize_param_value(spec_of(ParamType::integer), std::int64_t{7});
  EXPECT_TRUE(std::holds_alternative<std::int64_t>(i));

  // A normalised value can be assigned to the member; a raw integer could not.
  NodeSpec spec;
  Param<double> gain;
  spec.param(gain, "gain", 1.0, "g");
  const ParamSpec& g = *spec.find_param("gain");
  ASSERT_FALSE(check_param_value(g, std::int64_t{4}).has_value());
  g.assign(normalize_param_value(g, std::int64_t{4}));
  EXPECT_EQ(gain.get(), 4.0);
}

TEST(CoreParams, ValueText) {
  EXPECT_EQ(param_value_text(true), "true");
  EXPECT_EQ(param_value_text(false), "false");
  EXPECT_EQ(param_value_text(std::int64_t{-3}), "-3");
  EXPECT_EQ(param_value_text(1.5), "1.5");
  EXPECT_EQ(param_value_text(0.1), "0.1");
  EXPECT_EQ(param_value_text(std::string("abc")), "'abc'");
  EXPECT_EQ(param_value_text(std::vector<double>{1, 2.5}), "[1, 2.5]");
  EXPECT_EQ(param_value_text(std::vector<double>{}), "[]");
  EXPECT_EQ(param_value_text(std::vector<std::string>{"a", "b"}), "[a, b]");
}

TEST(CoreParams, JsonForm) {
  EXPECT_EQ(param_value_to_json(true), nlohmann::json(true));
  EXPECT_EQ(param_value_to_json(std::int64_t{3}), nlohmann::json(3));
  EXPECT_TRUE(param_value_to_json(std::int64_t{3}).is_number_integer());
  EXPECT_TRUE(param_value_to_json(3.0).is_number_float());
  EXPECT_EQ(param_value_to_json(std::string("x")), nlohmann::json("x"));
  EXPECT_EQ(param_value_to_json(std::vector<double>{1, 2}), nlohmann::json::parse("[1.0, 2.0]"));
  EXPECT_EQ(param_value_to_json(std::vector<std::string>{"a"}), nlohmann::json::parse(R"(["a"])"));

  using J = nlohmann::json;
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::boolean), J(true)), ParamValue{true});
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::boolean), J(1)).has_value());
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::integer), J(5)), ParamValue{std::int64_t{5}});
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::integer), J(5.0)), ParamValue{std::int64_t{5}});
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::integer), J(5.5)).has_value());
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::integer), J(1e300)).has_value());
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::integer), J("5")).has_value());
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::number), J(2)), ParamValue{2.0});
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::number), J("2")).has_value());
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::number), J(nullptr)).has_value());
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::string), J("s")), ParamValue{std::string("s")});
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::string), J(1)).has_value());
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::number_list), J::parse("[1, 2.5]")),
            (ParamValue{std::vector<double>{1, 2.5}}));
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::number_list), J::parse(R"([1, "a"])")).has_value());
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::string_list), J::parse(R"(["a", "b"])")),
            (ParamValue{std::vector<std::string>{"a", "b"}}));
  EXPECT_FALSE(param_value_from_json(spec_of(ParamType::string_list), J::parse("[1]")).has_value());
  EXPECT_EQ(param_value_from_json(spec_of(ParamType::yaml), J("{a: 1}")), ParamValue{std::string("{a: 1}")});
}

TEST(CoreParams, EveryKindsDefaultsFitTheirOwnSchemaAndSurviveJson) {
  // What `tipcast plugins --json` and the server publish must read back as the same value.
  std::size_t checked = 0;
  for (const KindInfo* kind : registry().kinds()) {
    NodeSpec spec;
    auto node = registry().create(*kind, spec);
    for (const ParamSpec& p : spec.params()) {
      SCOPED_TRACE(std::string(kind->descriptor->kind) + "." + p.name);
      if (!p.required) {
        EXPECT_EQ(why(p, p.default_value), "");
      }
      const auto back = param_value_from_json(p, param_value_to_json(p.default_value));
      ASSERT_TRUE(back.has_value());
      EXPECT_EQ(normalize_param_value(p, *back), p.default_value);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20u);
}
