#include "tipcast/models/param_preset.hpp"

#include "tipcast/pipeline.hpp"

namespace tipcast::models {

std::string yaml_location(const std::string& file, const YAML::Mark& mark) {
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) + ": ";
}

ParamValue read_field_value(const ParamSpec& spec, const YAML::Node& value, const YamlSource& source) {
  ParamValue v;
  auto why = yaml_to_param_value(spec, value, v);
  if (!why) why = check_param_value(spec, v);
  if (why) throw std::runtime_error(yaml_location(source.file, value.Mark()) + source.noun + " '" + spec.name + "' " + *why);
  return v;
}

}  // namespace tipcast::models
