// Node parameters: one schema entry per parameter, declared next to the member it sets.
//
// A node declares each parameter once, in setup():
//
//   spec.param(gain_, "gain", 1.0, "multiplies the input").range(-1e6, 1e6).runtime();
//
// The runtime checks every value against the schema (type, range, allowed values)
// before the node sees it, writes it into the member, and for runtime-settable
// parameters does the same between two process() calls while a run goes on.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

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

/// A parameter's member in a node: holds the current value.
template <class T>
class Param {
 public:
  const T& get() const { return value_; }
  operator const T&() const { return value_; }  // NOLINT: reads like the value
  const T* operator->() const { return &value_; }
  void set(T value) { value_ = std::move(value); }

 private:
  T value_{};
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

nlohmann::json param_value_to_json(const ParamValue& value);

/// Reads a JSON value as a parameter of the given schema; returns nothing if the JSON
/// type cannot be such a parameter (the range check is separate).
std::optional<ParamValue> param_value_from_json(const ParamSpec& spec, const nlohmann::json& value);

}  // namespace tipcast
