// Reading a described struct (tipcast/sdk/params.hpp) from a YAML mapping: what a preset
// file is made of.
//
//   motor:                  <- a section: a mapping read into a struct
//     ke: 0.482             <- a key: a field's parameter name, the value of its type
//     resistance: 4.36
//
// read_fields() reads one mapping through the struct's own description (FieldList), so a
// preset accepts exactly the names, types and ranges a pipeline does. A key the struct
// does not describe, a value of the wrong type and a value out of range are errors that
// name the file, the line and column, and the key:
//
//   light.yaml:2:3: unknown constant 'kee' in section 'motor'
//   light.yaml:2:8: constant 'ke' expects double, got 'fast'
//   light.yaml:2:8: constant 'ke' must be at most 100, got 200
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

/// Where a mapping comes from, for the errors read_fields() raises.
struct YamlSource {
  std::string file;              ///< the file's path, first in every error
  std::string noun = "key";      ///< what a key is called in errors ("constant")
  std::string scope;             ///< added after an unknown key's name ("in section 'motor'")
};

/// "FILE:LINE:COL: " for a node of `file`.
std::string yaml_location(const std::string& file, const YAML::Mark& mark);

/// One key's value as the field's type (tipcast::yaml_to_param_value, as a pipeline's
/// params are read), range-checked against the field's description. Throws
/// std::runtime_error naming the file, line, column and the key.
ParamValue read_field_value(const ParamSpec& spec, const YAML::Node& value, const YamlSource& source);

/// Reads the mapping `map` into `out` through S's description: every key must name a field
/// (one that `accept` lets through, when given), every value must be of the field's type
/// and within its range. Fields the mapping does not give keep their values in `out`.
/// Returns the names read, in the file's order. Throws std::runtime_error
/// "FILE:LINE:COL: ..." (see the top of this file). S's validate() is not run here: a
/// mapping may give some fields only, and the caller checks the whole struct.
template <DescribedParams S>
std::vector<std::string> read_fields(const YAML::Node& map, const YamlSource& source, S& out,
                                     const std::function<bool(const ParamSpec&)>& accept = {}) {
  if (!map.IsMap()) {
    throw std::runtime_error(yaml_location(source.file, map.Mark()) + "expected a map of " + source.noun + "s" +
                             (source.scope.empty() ? "" : " " + source.scope));
  }
  std::vector<std::string> read;
  for (const auto& entry : map) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string();
    const auto* field = fields_of<S>().find(key);
    if (!field || (accept && !accept(field->spec))) {
      throw std::runtime_error(yaml_location(source.file, entry.first.Mark()) + "unknown " + source.noun + " '" + key + "'" +
                               (source.scope.empty() ? "" : " " + source.scope));
    }
    field->set(out, normalize_param_value(field->spec, read_field_value(field->spec, entry.second, source)));
    read.push_back(key);
  }
  return read;
}

}  // namespace tipcast::models
