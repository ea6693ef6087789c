#include "tipcast/sdk/params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tipcast/message_codec.hpp"
#include "tipcast/param_json.hpp"

namespace tipcast {

namespace {

std::string number_text(double v) { return format_double(v); }

std::optional<std::string> check_range(const ParamSpec& spec, double v) {
  if (!std::isfinite(v)) return "must be a finite number, got " + number_text(v);
  if (spec.min && v < *spec.min) return "must be at least " + number_text(*spec.min) + ", got " + number_text(v);
  if (spec.max && v > *spec.max) return "must be at most " + number_text(*spec.max) + ", got " + number_text(v);
  return std::nullopt;
}

std::string expected(const ParamSpec& spec) {
  return "expects " + std::string(param_type_name(spec.type));
}

}  // namespace

std::string_view param_type_name(ParamType type) {
  switch (type) {
    case ParamType::boolean: return "bool";
    case ParamType::integer: return "int";
    case ParamType::number: return "double";
    case ParamType::string: return "string";
    case ParamType::number_list: return "double[]";
    case ParamType::string_list: return "string[]";
    case ParamType::yaml: return "yaml";
  }
  return "?";
}

std::optional<std::string> check_param_value(const ParamSpec& spec, const ParamValue& value) {
  switch (spec.type) {
    case ParamType::boolean:
      if (!std::holds_alternative<bool>(value)) return expected(spec) + ", got " + param_value_text(value);
      return std::nullopt;
    case ParamType::integer:
      if (!std::holds_alternative<std::int64_t>(value)) return expected(spec) + ", got " + param_value_text(value);
      return check_range(spec, static_cast<double>(std::get<std::int64_t>(value)));
    case ParamType::number:
      if (auto* i = std::get_if<std::int64_t>(&value)) return check_range(spec, static_cast<double>(*i));
      if (auto* d = std::get_if<double>(&value)) return check_range(spec, *d);
      return expected(spec) + ", got " + param_value_text(value);
    case ParamType::string: {
      auto* s = std::get_if<std::string>(&value);
      if (!s) return expected(spec) + ", got " + param_value_text(value);
      if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), *s) == spec.choices.end()) {
        std::string list;
        for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
        return "must be one of " + list + ", got '" + *s + "'";
      }
      return std::nullopt;
    }
    case ParamType::yaml:
      if (!std::holds_alternative<std::string>(value)) return expected(spec);
      return std::nullopt;
    case ParamType::number_list: {
      if (auto* d = std::get_if<double>(&value)) return check_range(spec, *d);
      if (auto* i = std::get_if<std::int64_t>(&value)) return check_range(spec, static_cast<double>(*i));
      auto* l = std::get_if<std::vector<double>>(&value);
      if (!l) return expected(spec) + ", got " + param_value_text(value);
      for (double v : *l) {
        if (auto e = check_range(spec, v)) return "element " + *e;
      }
      return std::nullopt;
    }
    case ParamType::string_list: {
      if (std::holds_alternative<std::string>(value)) return std::nullopt;
      if (!std::holds_alternative<std::vector<std::string>>(value)) return expected(spec) + ", got " + param_value_text(value);
      return std::nullopt;
    }
  }
  return "unknown parameter type";
}

ParamValue normalize_param_value(const ParamSpec& spec, const ParamValue& value) {
  if (spec.type == ParamType::number) {
    if (auto* i = std::get_if<std::int64_t>(&value)) return static_cast<double>(*i);
  }
  if (spec.type == ParamType::number_list) {
    if (auto* i = std::get_if<std::int64_t>(&value)) return std::vector<double>{static_cast<double>(*i)};
    if (auto* d = std::get_if<double>(&value)) return std::vector<double>{*d};
  }
  if (spec.type == ParamType::string_list) {
    if (auto* s = std::get_if<std::string>(&value)) return std::vector<std::string>{*s};
  }
  return value;
}

std::string param_value_text(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number_text(d); }
    std::string operator()(const std::string& s) const { return "'" + s + "'"; }
    std::string operator()(const std::vector<double>& l) const {
      std::string out = "[";
      for (std::size_t i = 0; i < l.size(); ++i) out += (i ? ", " : "") + number_text(l[i]);
      return out + "]";
    }
    std::string operator()(const std::vector<std::string>& l) const {
      std::string out = "[";
      for (std::size_t i = 0; i < l.size(); ++i) out += (i ? ", " : "") + l[i];
      return out + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

nlohmann::json param_value_to_json(const ParamValue& value) {
  return std::visit([](const auto& v) { return nlohmann::json(v); }, value);
}

std::optional<ParamValue> param_value_from_json(const ParamSpec& spec, const nlohmann::json& j) {
  switch (spec.type) {
    case ParamType::boolean:
      if (j.is_boolean()) return j.get<bool>();
      return std::nullopt;
    case ParamType::integer:
      if (j.is_number_integer()) return j.get<std::int64_t>();
      if (j.is_number_float()) {
        const double d = j.get<double>();
        if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9e18) return static_cast<std::int64_t>(d);
      }
      return std::nullopt;
    case ParamType::number:
      if (j.is_number()) return j.get<double>();
      return std::nullopt;
    case ParamType::string:
    case ParamType::yaml:
      if (j.is_string()) return j.get<std::string>();
      return std::nullopt;
    case ParamType::number_list:
      if (j.is_array() && std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_number(); })) {
        return j.get<std::vector<double>>();
      }
      return std::nullopt;
    case ParamType::string_list:
      if (j.is_array() && std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_string(); })) {
        return j.get<std::vector<std::string>>();
      }
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace tipcast
