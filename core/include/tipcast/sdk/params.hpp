// Parameters: plain structs that describe their own fields.
//
// Every parameter of tipcast lives in a plain struct owned by the component that uses it
// (a filter's options, the rig's constants, the voltage schedule). The struct holds the
// defaults as member initialisers and describes each field once, with its name in
// pipelines, unit, range or choices, whether it may change while running, and its text:
//
//   struct GainParams {
//     double gain = 1.0;
//     static void describe(tipcast::FieldList<GainParams>& f) {
//       f.field(&GainParams::gain, "gain", "multiplies the input").range(-1e6, 1e6).runtime();
//     }
//     // optional: a check across fields, in the spirit of ceres' Options::IsValid
//     std::optional<tipcast::FieldProblem> validate() const;
//   };
//
// A node declares the structs it is configured by, in setup(): `spec.params(params_);`.
// The runtime checks every value against the description (type, range, allowed values)
// and the struct's validate(), writes validated values into the node's struct, and for
// runtime-settable fields does the same between two process() calls while a run goes on
// (Node::on_parameter_changed says which). A library user of the same struct gets the
// same defaults and the same checks (check_fields()), so node and library cannot disagree.
// docs/plugin-sdk.md has the whole picture.
#pragma once

#include <concepts>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace tipcast {

enum class ParamType : std::uint8_t {
  boolean,
  integer,
  number,
  string,
  number_list,
  string_list,
  /// Structured configuration (maps and lists) kept as YAML text; the node parses it
  /// with yaml-cpp in configure() and reports problems as ConfigError.
  yaml,
};

std::string_view param_type_name(ParamType type);

/// A parameter value. `yaml` parameters hold their YAML text in the std::string alternative.
using ParamValue =
    std::variant<bool, std::int64_t, double, std::string, std::vector<double>, std::vector<std::string>>;

/// Structured YAML text, the member type of a ParamType::yaml parameter.
struct YamlText {
  std::string text;
};

/// One parameter's schema.
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::number;
  ParamValue default_value;
  std::optional<double> min;        ///< inclusive; numbers, integers and each list element
  std::optional<double> max;        ///< inclusive
  std::vector<std::string> choices; ///< allowed values of a string parameter (empty: any)
  std::string unit;                 ///< SI unit, for documentation ("s", "V", "m")
  std::string description;
  bool runtime = false;             ///< may change while a run goes on
  bool required = false;            ///< must be given (no meaningful default)
  /// A file or directory. A relative one written in the pipeline file is relative to that
  /// file's folder (the node resolves it against ConfigureContext::pipeline_dir()); one
  /// given on the command line (`--set NODE.PARAM`, or an `args.NAME` set by `--set` that
  /// the value starts with) is relative to the current directory, made absolute when the
  /// graph is built.
  bool path = false;
  /// The described struct this parameter is a field of (its group name; "params" when
  /// NodeSpec::params was given none).
  std::string group;
  std::function<void(const ParamValue&)> assign;  ///< writes the validated value into the node
};

/// Returned by NodeSpec::param to refine a schema entry.
class ParamBuilder {
 public:
  explicit ParamBuilder(ParamSpec& spec) : spec_(spec) {}
  ParamBuilder& range(double min, double max) {
    spec_.min = min;
    spec_.max = max;
    return *this;
  }
  ParamBuilder& min(double value) {
    spec_.min = value;
    return *this;
  }
  ParamBuilder& max(double value) {
    spec_.max = value;
    return *this;
  }
  ParamBuilder& choices(std::vector<std::string> values) {
    spec_.choices = std::move(values);
    return *this;
  }
  ParamBuilder& unit(std::string text) {
    spec_.unit = std::move(text);
    return *this;
  }
  ParamBuilder& runtime(bool settable = true) {
    spec_.runtime = settable;
    return *this;
  }
  ParamBuilder& path(bool is_path = true) {
    spec_.path = is_path;
    return *this;
  }
  ParamBuilder& required(bool needed = true) {
    spec_.required = needed;
    return *this;
  }

 private:
  ParamSpec& spec_;
};

/// Checks a value against a schema entry; returns the reason when it does not fit.
/// Integers are accepted for number parameters (and widened).
std::optional<std::string> check_param_value(const ParamSpec& spec, const ParamValue& value);

/// Converts an integer to a double for number parameters and a single number to a
/// one-element list, so that a value that passed check_param_value can be assigned.
ParamValue normalize_param_value(const ParamSpec& spec, const ParamValue& value);

/// Human-readable text of a value ("1.5", "true", "[a, b]").
std::string param_value_text(const ParamValue& value);

/// What a struct's validate() found wrong: the field (its parameter name) and why.
struct FieldProblem {
  std::string field;
  std::string message;
};

namespace detail {
template <class T>
struct ParamTypeOf;
template <>
struct ParamTypeOf<bool> {
  static constexpr ParamType value = ParamType::boolean;
};
template <>
struct ParamTypeOf<std::int64_t> {
  static constexpr ParamType value = ParamType::integer;
};
template <>
struct ParamTypeOf<int> {
  static constexpr ParamType value = ParamType::integer;
};
template <>
struct ParamTypeOf<double> {
  static constexpr ParamType value = ParamType::number;
};
template <>
struct ParamTypeOf<std::string> {
  static constexpr ParamType value = ParamType::string;
};
template <>
struct ParamTypeOf<std::vector<double>> {
  static constexpr ParamType value = ParamType::number_list;
};
template <>
struct ParamTypeOf<std::vector<std::string>> {
  static constexpr ParamType value = ParamType::string_list;
};
template <>
struct ParamTypeOf<YamlText> {
  static constexpr ParamType value = ParamType::yaml;
};

template <class T>
ParamValue to_param_value(const T& v) {
  if constexpr (std::is_same_v<T, int>) {
    return ParamValue{static_cast<std::int64_t>(v)};
  } else if constexpr (std::is_same_v<T, YamlText>) {
    return ParamValue{v.text};
  } else {
    return ParamValue{v};
  }
}

/// Reads a validated, normalised value (normalize_param_value) as the field's type.
template <class T>
T from_param_value(const ParamValue& v) {
  if constexpr (std::is_same_v<T, int>) {
    return static_cast<int>(std::get<std::int64_t>(v));
  } else if constexpr (std::is_same_v<T, YamlText>) {
    return YamlText{std::get<std::string>(v)};
  } else {
    return std::get<T>(v);
  }
}
}  // namespace detail

/// The description of a parameter struct S: one entry per field, built by S::describe().
template <class S>
class FieldList {
 public:
  struct Field {
    ParamSpec spec;  ///< default_value is the field's value in S{}; no assign
    std::function<ParamValue(const S&)> get;
    std::function<void(S&, const ParamValue&)> set;  ///< takes a checked, normalised value
  };

  /// A field of S.
  template <class T>
  ParamBuilder field(T S::*member, std::string name, std::string description) {
    return add<T>(
        std::move(name), std::move(description), [member](const S& s) -> const T& { return s.*member; },
        [member](S& s) -> T& { return s.*member; });
  }
  /// A field of a plain member struct of S (no description of its own), named for S's users.
  template <class M, class T>
  ParamBuilder field(M S::*outer, T M::*member, std::string name, std::string description) {
    return add<T>(
        std::move(name), std::move(description),
        [outer, member](const S& s) -> const T& { return (s.*outer).*member; },
        [outer, member](S& s) -> T& { return (s.*outer).*member; });
  }
  /// Every field of a member struct that describes itself (M::describe), under its names.
  template <class M>
  void fields_of(M S::*outer);

  const std::deque<Field>& fields() const { return fields_; }
  const Field* find(std::string_view name) const {
    for (const auto& f : fields_) {
      if (f.spec.name == name) return &f;
    }
    return nullptr;
  }

 private:
  template <class T, class Get, class Ref>
  ParamBuilder add(std::string name, std::string description, Get get, Ref ref) {
    static const S defaults{};
    Field f;
    f.spec.name = std::move(name);
    f.spec.type = detail::ParamTypeOf<T>::value;
    f.spec.default_value = detail::to_param_value<T>(get(defaults));
    f.spec.description = std::move(description);
    if constexpr (std::is_same_v<T, int>) {  // an int field holds no more than an int (a range given later narrows it)
      f.spec.min = static_cast<double>(std::numeric_limits<int>::min());
      f.spec.max = static_cast<double>(std::numeric_limits<int>::max());
    }
    f.get = [get](const S& s) { return detail::to_param_value<T>(get(s)); };
    f.set = [ref](S& s, const ParamValue& v) { ref(s) = detail::from_param_value<T>(v); };
    fields_.push_back(std::move(f));
    return ParamBuilder(fields_.back().spec);
  }

  std::deque<Field> fields_;  // a deque: ParamBuilder keeps a reference while it refines
};

/// A struct that describes its fields.
template <class S>
concept DescribedParams = std::default_initializable<S> && std::copyable<S> && requires(FieldList<S>& list) {
  S::describe(list);
};

/// The description of S, built once.
template <DescribedParams S>
const FieldList<S>& fields_of() {
  static const FieldList<S> list = [] {
    FieldList<S> l;
    S::describe(l);
    return l;
  }();
  return list;
}

template <class S>
template <class M>
void FieldList<S>::fields_of(M S::*outer) {
  for (const auto& inner : ::tipcast::fields_of<M>().fields()) {
    Field f;
    f.spec = inner.spec;
    f.spec.default_value = inner.get(S{}.*outer);  // S may give its member other defaults
    auto get = inner.get;
    auto set = inner.set;
    f.get = [outer, get](const S& s) { return get(s.*outer); };
    f.set = [outer, set](S& s, const ParamValue& v) { set(s.*outer, v); };
    fields_.push_back(std::move(f));
  }
}

/// Checks every field of `s` against its description (range, choices) and then S's own
/// validate(), if it has one. What a library user calls before using a struct it filled.
template <DescribedParams S>
std::optional<FieldProblem> check_fields(const S& s) {
  for (const auto& f : fields_of<S>().fields()) {
    if (auto why = check_param_value(f.spec, f.get(s))) return FieldProblem{f.spec.name, *why};
  }
  if constexpr (requires { { s.validate() } -> std::convertible_to<std::optional<FieldProblem>>; }) {
    return s.validate();
  }
  return std::nullopt;
}

/// check_fields, throwing std::invalid_argument "FIELD: why" (for library constructors).
template <DescribedParams S>
void require_valid_fields(const S& s) {
  if (auto p = check_fields(s)) throw std::invalid_argument(p->field + ": " + p->message);
}

}  // namespace tipcast
