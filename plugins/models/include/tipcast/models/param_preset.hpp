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

#include <algorithm>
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

// ---- Preset files --------------------------------------------------------------------
// A preset file (`tipcast identify rig --out FILE`, presets/thesis.yaml) is a map of
// sections; each kind of node reads its own through read_preset_section() and skips the
// others' (`preset: FILE`):
//
//   identified:                the fitted table: read by nobody
//   motor:, vehicle:, beam:,   model.mflm's (model_preset.hpp)
//   payload:
//   modal:                     predict.modal's parameters
//   fusion:                    fusion.ekf's parameters
//   rig:                       rig.mflm's
//
// Any other section name is refused (a misspelt one would otherwise be skipped silently);
// a section the file does not hold leaves the struct as it was. Errors name the file:
//
//   p.yaml: cannot read the preset file
//   p.yaml:3:1: unknown section 'modle' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)
//   p.yaml:4:12: parameter 'damping' must be at least 0, got -1

/// The sections a preset file may hold, in the order above: the one list every reader uses.
inline const std::vector<std::string>& known_preset_sections() {
  static const std::vector<std::string> names = {"identified", "motor", "vehicle", "beam", "payload", "modal", "fusion", "rig"};
  return names;
}

/// Reads the preset file `path`: its root, a map whose every key is one of
/// known_preset_sections(). Throws std::runtime_error "FILE: cannot read the preset file",
/// "FILE:LINE:COL: " and yaml-cpp's message for a syntax error, and "FILE:LINE:COL: " for a
/// root that is not a map or an unknown section.
inline YAML::Node load_preset_root(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot read the preset file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(yaml_location(path, e.mark) + e.msg);
  }
  const auto& known = known_preset_sections();
  std::string listed;  // "identified, motor, ... fusion or rig"
  for (std::size_t i = 0; i < known.size(); ++i) listed += (i == 0 ? "" : i + 1 == known.size() ? " or " : ", ") + known[i];
  if (!root.IsMap()) throw std::runtime_error(yaml_location(path, root.Mark()) + "a preset is a map of sections (" + listed + ")");
  for (const auto& entry : root) {
    const std::string name = entry.first.IsScalar() ? entry.first.Scalar() : std::string();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw std::runtime_error(yaml_location(path, entry.first.Mark()) + "unknown section '" + name + "' (expected " + listed + ")");
    }
  }
  return root;
}

/// Reads section `section` of a preset's root (load_preset_root) into `into` through S's
/// description (read_fields, with `source` and `accept`). Returns the names it gives, in
/// the file's order; none, and `into` untouched, when the file has no such section.
template <DescribedParams S>
std::vector<std::string> read_preset_section(const YAML::Node& root, const std::string& section, S& into, const YamlSource& source,
                                             const std::function<bool(const ParamSpec&)>& accept = {}) {
  std::vector<std::string> given;
  for (const auto& entry : root) {
    if (!entry.first.IsScalar() || entry.first.Scalar() != section) continue;
    for (auto& key : read_fields(entry.second, source, into, accept)) given.push_back(std::move(key));
  }
  return given;
}

/// A node kind's section of the preset file `path`: its keys are the parameter names of S
/// (but `preset` itself), checked as a pipeline's are. `kind` ("predict.modal") is named in
/// an unknown key's error: "unknown parameter 'x' in section 'modal' (predict.modal's parameters)".
template <DescribedParams S>
std::vector<std::string> read_preset_section(const std::string& path, const std::string& section, S& into, const std::string& kind = {}) {
  const YamlSource source{path, "parameter", "in section '" + section + "'" + (kind.empty() ? "" : " (" + kind + "'s parameters)")};
  const auto not_preset = [](const ParamSpec& spec) { return spec.name != "preset"; };
  return read_preset_section(load_preset_root(path), section, into, source, not_preset);
}

}  // namespace tipcast::models
