// Preset files of the thesis models: YAML files of MflmParams's parts, one section each.
//
//   motor:   {ke: 0.482, ...}       MotorConstants and LoadTorqueParams' constants
//   vehicle: {mass: 1.414333, ...}  VehicleParams
//   beam:    {youngs_modulus: ...}  BeamParams
//   payload: {payload: 0.0}         TipPayload
//   identified:, modal:, fusion:, rig:  other kinds' sections (`tipcast identify rig`), skipped
//
// A key is a constant's parameter name (as in pipelines and `tipcast plugins`), read
// through the part's description (tipcast/models/param_preset.hpp), so the names, types
// and ranges are the parameters' own; a preset holds constants (numbers), not options such
// as dead_zone. presets/thesis.yaml gives every constant its thesis value (the defaults).
// A node's `preset` parameter fills the constants the pipeline did not set.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tipcast/models/mflm_model.hpp"

namespace tipcast::models {

/// One section of a preset file and the constants (parameter names) it holds.
struct PresetSection {
  std::string name;
  std::vector<std::string> constants;
};
/// motor, vehicle, beam, payload.
const std::vector<PresetSection>& preset_sections();
/// A preset file may also hold other kinds' sections (identified, modal, fusion, rig:
/// known_preset_sections(), param_preset.hpp); load_preset_file skips them and refuses any
/// other name.

/// A preset file read.
struct ModelPreset {
  MflmParams values;               ///< the defaults, with the file's constants
  std::vector<std::string> given;  ///< the constants the file sets: by section (motor, vehicle, beam, payload), each in the file's order
  bool gives(std::string_view name) const;
};

/// Reads a preset file (load_preset_root, read_preset_section: param_preset.hpp). An
/// unreadable file, an unknown section or constant, or a value that is not a number in the
/// constant's range throws std::runtime_error "FILE:LINE:COL: ..." naming the key.
ModelPreset load_preset_file(const std::string& path);

/// Every constant of `p` as a preset file (the sections above), which load_preset_file
/// reads back to the same values.
std::string preset_yaml(const MflmParams& p);

/// Finds a preset by name ("thesis" -> thesis.yaml in the preset directories: the
/// source tree's presets/ and <prefix>/share/tipcast/presets beside the binary) or by
/// path (containing '/' or ending in .yaml; relative paths against `base_dir`).
std::string resolve_preset(const std::string& name_or_path, const std::string& base_dir);

}  // namespace tipcast::models
