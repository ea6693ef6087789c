#include "tipcast/describe_json.hpp"
#include "tipcast/param_json.hpp"

#include <string>

namespace tipcast {

namespace {

nlohmann::json optional_number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

}  // namespace

nlohmann::json param_spec_to_json(const ParamSpec& spec) {
  return {{"name", spec.name},
          {"type", std::string(param_type_name(spec.type))},
          {"default", param_value_to_json(spec.default_value)},
          {"min", optional_number(spec.min)},
          {"max", optional_number(spec.max)},
          {"choices", spec.choices},
          {"unit", spec.unit},
          {"runtime", spec.runtime},
          {"required", spec.required},
          {"path", spec.path},
          {"group", spec.group},
          {"description", spec.description}};
}

nlohmann::json node_stats_to_json(const NodeStats& stats) {
  return {{"kind", stats.kind},
          {"in", stats.in},
          {"out", stats.out},
          {"dropped", stats.dropped},
          {"rejected_nonfinite", stats.rejected_nonfinite},
          {"errors", stats.errors},
          {"wakeups", stats.wakeups},
          {"mean_ns", stats.mean_ns},
          {"p99_ns", stats.p99_ns},
          {"warnings", stats.warnings}};
}

}  // namespace tipcast
