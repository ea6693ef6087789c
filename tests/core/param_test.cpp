// tipcast/sdk/params.hpp: described parameter structs, schema, validation, normalisation,
// text and JSON forms.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core_helpers.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/params.hpp"
#include "tipcast/param_json.hpp"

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

namespace {

/// A plain member struct without a description of its own.
struct Limits {
  double lo = -10, hi = 10;
};

struct DeclaredParams {
  double gain = 2.5;
  std::int64_t n = 3;
  std::string shape = "sine";
  bool flag = true;
  std::vector<double> list{1.0, 2.0};
  YamlText table{"{a: 1}"};
  int modes = 2;
  Limits limits;

  static void describe(FieldList<DeclaredParams>& f) {
    using P = DeclaredParams;
    f.field(&P::gain, "gain", "multiplies").range(-10, 10).unit("V").runtime();
    f.field(&P::n, "n", "count").min(1);
    f.field(&P::shape, "shape", "shape").choices({"sine", "step"}).required();
    f.field(&P::flag, "flag", "a flag");
    f.field(&P::list, "list", "numbers").max(5);
    f.field(&P::table, "table", "structured");
    f.field(&P::modes, "modes", "an int field").range(1, 4);
    f.field(&P::limits, &Limits::hi, "limit_hi", "a field of a member struct").unit("V");
  }
  std::optional<FieldProblem> validate() const {
    if (!(limits.hi > limits.lo)) return FieldProblem{"limit_hi", "must be above -10"};
    return std::nullopt;
  }
};

/// A struct that includes another described one under that one's names.
struct Outer {
  double scale = 1.0;
  DeclaredParams inner;
  Outer() { inner.gain = -3.0; }  // the outer struct's own default for an inner field
  static void describe(FieldList<Outer>& f) {
    f.field(&Outer::scale, "scale", "a field of its own");
    f.fields_of(&Outer::inner);
  }
};

}  // namespace

TEST(CoreParams, DeclarationRecordsSchemaAndDefault) {
  NodeSpec spec;
  DeclaredParams p;
  p.gain = 99;  // spec.params resets the member to the struct's defaults
  spec.params(p, "declared");

  EXPECT_EQ(p.gain, 2.5);
  EXPECT_EQ(p.n, 3);
  EXPECT_EQ(p.shape, "sine");
  EXPECT_TRUE(p.flag);
  EXPECT_EQ(p.list, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(p.table.text, "{a: 1}");

  ASSERT_EQ(spec.params().size(), 8u);
  const ParamSpec* g = spec.find_param("gain");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->type, ParamType::number);
  EXPECT_EQ(std::get<double>(g->default_value), 2.5);
  EXPECT_EQ(g->min, -10.0);
  EXPECT_EQ(g->max, 10.0);
  EXPECT_EQ(g->unit, "V");
  EXPECT_EQ(g->description, "multiplies");
  EXPECT_EQ(g->group, "declared");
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
  EXPECT_EQ(spec.find_param("modes")->type, ParamType::integer);
  EXPECT_EQ(spec.find_param("modes")->default_value, ParamValue{std::int64_t{2}});
  EXPECT_EQ(spec.find_param("limit_hi")->default_value, ParamValue{10.0});
  EXPECT_EQ(spec.find_param("nope"), nullptr);

  // assign() writes into the struct's field, whatever its C++ type.
  spec.find_param("gain")->assign(ParamValue{-1.5});
  EXPECT_EQ(p.gain, -1.5);
  spec.find_param("table")->assign(ParamValue{std::string("[1, 2]")});
  EXPECT_EQ(p.table.text, "[1, 2]");
  spec.find_param("modes")->assign(ParamValue{std::int64_t{4}});
  EXPECT_EQ(p.modes, 4);
  spec.find_param("limit_hi")->assign(ParamValue{7.0});
  EXPECT_EQ(p.limits.hi, 7.0);
}

TEST(CoreParams, NestedDescriptionsKeepTheirNamesAndTheOuterDefaults) {
  NodeSpec spec;
  Outer o;
  spec.params(o);
  ASSERT_EQ(spec.params().size(), 9u);
  EXPECT_EQ(spec.params()[0].name, "scale");
  EXPECT_EQ(spec.find_param("gain")->default_value, ParamValue{-3.0});  // Outer{}'s, not DeclaredParams{}'s
  EXPECT_EQ(spec.find_param("gain")->min, -10.0);
  spec.find_param("gain")->assign(ParamValue{1.0});
  EXPECT_EQ(o.inner.gain, 1.0);
  EXPECT_EQ(spec.find_param("gain")->group, "params");  // declared without a group name
}

TEST(CoreParams, CheckFieldsAppliesRangesThenTheStructsRule) {
  DeclaredParams p;
  EXPECT_FALSE(check_fields(p).has_value());
  p.gain = 11;  // beyond its range
  auto problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "gain");
  EXPECT_THAT(problem->message, HasSubstr("at most 10"));
  p.gain = 1;
  p.shape = "square";
  ASSERT_TRUE(check_fields(p));
  EXPECT_EQ(check_fields(p)->field, "shape");
  p.shape = "step";
  p.limits.hi = -20;  // in range (none given) but below lo: the struct's own rule
  ASSERT_TRUE(check_fields(p));
  EXPECT_EQ(check_fields(p)->field, "limit_hi");
  EXPECT_THROW(require_valid_fields(p), std::invalid_argument);
  p.limits.hi = 0;
  EXPECT_NO_THROW(require_valid_fields(p));
}

TEST(CoreParams, GroupCheckBuildsACopyFromTheValues) {
  NodeSpec spec;
  DeclaredParams p;
  spec.params(p, "declared");
  std::map<std::string, ParamValue> values;
  for (const auto& s : spec.params()) values[s.name] = s.default_value;
  EXPECT_FALSE(spec.check_groups(values));
  values["limit_hi"] = std::int64_t{-20};  // an integer for a number: normalised first
  const auto problem = spec.check_groups(values);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "limit_hi");
  EXPECT_EQ(p.limits.hi, 10.0);  // the node's struct is not touched
}

TEST(CoreParams, AStructsRuleIsReportedAtTheFieldsLine) {
  const auto errors = build_errors(
      "nodes:\n"
      "  sig: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 100}}\n"
      "  band:\n"
      "    kind: coretest.band\n"
      "    inputs: {in: sig/out}\n"
      "    params:\n"
      "      low: 2\n"
      "      high: 1\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].pos.line, 8);
  EXPECT_THAT(errors[0].message, HasSubstr("parameter 'band.high' must be above low"));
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

  // A normalised value can be assigned to the field; a raw integer could not.
  NodeSpec spec;
  DeclaredParams p;
  spec.params(p);
  const ParamSpec& g = *spec.find_param("gain");
  ASSERT_FALSE(check_param_value(g, std::int64_t{4}).has_value());
  g.assign(normalize_param_value(g, std::int64_t{4}));
  EXPECT_EQ(p.gain, 4.0);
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
      EXPECT_FALSE(p.group.empty()) << "not a field of a described struct";
      if (!p.required) {
        EXPECT_EQ(why(p, p.default_value), "");
      }
      const auto back = param_value_from_json(p, param_value_to_json(p.default_value));
      ASSERT_TRUE(back.has_value());
      EXPECT_EQ(normalize_param_value(p, *back), p.default_value);
      ++checked;
    }
    // Names are unique, and the defaults pass every struct's own rule.
    std::set<std::string> names;
    std::map<std::string, ParamValue> defaults;
    for (const ParamSpec& p : spec.params()) {
      EXPECT_TRUE(names.insert(p.name).second) << kind->descriptor->kind << ": " << p.name << " twice";
      defaults[p.name] = p.default_value;
    }
    const auto problem = spec.check_groups(defaults);
    EXPECT_FALSE(problem) << kind->descriptor->kind << ": " << (problem ? problem->field + " " + problem->message : "");
  }
  EXPECT_GT(checked, 20u);
}
